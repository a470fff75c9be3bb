//! Raw sample files for `tabulate --samples` (CSV or the binary record format).
#![no_main]
use brdfkit::measured::tabulate::{SampleTabulator, TabulateOptions, read_samples_from};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut tab = SampleTabulator::new(TabulateOptions { run_records: 1 << 16, ..Default::default() }, "fuzz");
    let mut cursor = std::io::Cursor::new(data);
    let _ = read_samples_from(&mut cursor, data.len() as u64, std::path::Path::new("fuzz"), &mut tab, &mut |_| {});
});
