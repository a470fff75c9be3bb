//! Cornell / pbrt-v2 `.brdf` text parser, and lookups on whatever it accepts.
#![no_main]
use brdfkit::Vec3;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(s) = brdfkit::measured::IrregularSamples::parse_cornell(text, "fuzz.brdf") {
        let v = s.lookup(Vec3::new(0.3, 0.1, 0.9).normalize(), Vec3::new(-0.2, 0.4, 0.8).normalize());
        assert!(v.is_finite() && v.min_component() >= 0.0);
    }
});
