//! Export of a material from the page.
//!
//! JSON (the material description, validated) is always available. Mitsuba 3 and pbrt-v4
//! exports belong to the fitter's `brdfkit export` (crate brdfkit-fit, issue 9), which is not
//! part of this build yet.
//!
//! HOOK (issue 9): when brdfkit-fit's export lands, add `brdfkit-fit` as a dependency, return
//! `available: true` for "mitsuba" and "pbrt-v4" in `FORMATS`, and call its exporter from
//! `export` below. The page builds its export buttons from `GET /api/info`'s `exports`: the
//! Mitsuba and pbrt buttons stay disabled (with this reason as their tooltip) until then, and
//! `POST /api/export` answers 422 for them.

use crate::error::ApiError;
use axum::http::StatusCode;
use brdfkit::material::MaterialDesc;

/// An export format: name, whether this build has it, and why not.
pub struct Format {
    pub name: &'static str,
    pub label: &'static str,
    pub available: bool,
    pub reason: &'static str,
}

const NOT_YET: &str = "needs brdfkit export from brdfkit-fit (issue 9), not in this build yet";

pub const FORMATS: &[Format] = &[
    Format { name: "json", label: "JSON", available: true, reason: "" },
    Format { name: "mitsuba", label: "Mitsuba 3", available: false, reason: NOT_YET },
    Format { name: "pbrt-v4", label: "pbrt-v4", available: false, reason: NOT_YET },
];

/// The exported file: (content type, file name, bytes).
pub fn export(desc: &MaterialDesc, format: &str) -> Result<(&'static str, String, Vec<u8>), ApiError> {
    let f = FORMATS.iter().find(|f| f.name == format).ok_or_else(|| {
        let names: Vec<&str> = FORMATS.iter().map(|f| f.name).collect();
        ApiError::bad_request(format!("format: must be one of {}, got '{format}'", names.join(", ")))
    })?;
    if !f.available {
        return Err(ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            format!("export to {} is not available: {}", f.label, f.reason),
        ));
    }
    let text = serde_json::to_string_pretty(&desc.to_value()).unwrap_or_default() + "\n";
    Ok(("application/json", format!("{}.json", desc.type_name()), text.into_bytes()))
}
