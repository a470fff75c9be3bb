//! The material description in TOML: parse, and build whatever parses; a built material is
//! evaluated once. Nothing may panic, and a value must be finite.
#![no_main]
use brdfkit::material::MaterialDesc;
use brdfkit::{TransportMode, Vec3};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(desc) = MaterialDesc::from_toml_str(text)
        && let Ok(bsdf) = desc.build()
    {
        let f = bsdf.f(Vec3::new(0.3, 0.1, 0.9).normalize(), Vec3::new(-0.2, 0.4, 0.8).normalize(), TransportMode::Radiance);
        assert!(f.is_finite());
    }
});
