//! Export of a material from the page: the description as JSON (validated), or through the
//! fitter's exporter (`brdfkit export`, crate brdfkit-fit) as a Mitsuba 3 `<bsdf>` element or
//! pbrt-v4 `Material` statements. A material those renderers cannot express (a measured table,
//! a model they lack) is a 422 with the exporter's message naming what is missing.

use crate::error::ApiError;
use axum::http::StatusCode;
use brdfkit::material::MaterialDesc;
use brdfkit_fit::export::Target;

/// An export format: name, whether this build has it, and why not.
pub struct Format {
    pub name: &'static str,
    pub label: &'static str,
    pub available: bool,
    pub reason: &'static str,
}

pub const FORMATS: &[Format] = &[
    Format { name: "json", label: "JSON", available: true, reason: "" },
    Format { name: "mitsuba", label: "Mitsuba 3", available: true, reason: "" },
    Format { name: "pbrt-v4", label: "pbrt-v4", available: true, reason: "" },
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
    let value = desc.to_value();
    let (target, mime, ext) = match f.name {
        "mitsuba" => (Target::Mitsuba, "application/xml", "xml"),
        "pbrt-v4" => (Target::PbrtV4, "text/plain; charset=utf-8", "pbrt"),
        _ => {
            let text = serde_json::to_string_pretty(&value).unwrap_or_default() + "\n";
            return Ok(("application/json", format!("{}.json", desc.type_name()), text.into_bytes()));
        }
    };
    let text = brdfkit_fit::export::export(&value, None, target)
        .map_err(|e| ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, format!("export to {}: {e}", f.label)))?;
    Ok((mime, format!("{}.{ext}", desc.type_name()), text.into_bytes()))
}
