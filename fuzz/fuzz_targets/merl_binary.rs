//! MERL `.binary` parser: any bytes give a table or an error, never a panic or a huge allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(t) = brdfkit::measured::MerlTable::from_bytes(data, "fuzz.binary") {
        assert_eq!(t.stored_values().len(), brdfkit::measured::merl::BINS);
    }
});
