//! CSV of (theta_i, phi_i, theta_o, phi_o, r, g, b) samples, and lookups on what it accepts.
#![no_main]
use brdfkit::Vec3;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(s) = brdfkit::measured::IrregularSamples::parse_angle_csv(text, "fuzz.csv") {
        let v = s.lookup(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.6, 0.0, 0.8));
        assert!(v.is_finite() && v.min_component() >= 0.0);
    }
});
