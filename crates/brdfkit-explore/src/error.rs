//! Errors of the API: a status and a one-line message, sent as `{"error": "..."}` (with the
//! offending field's `path` when the material description names one). Every rejection of a
//! request, including axum's own (oversized bodies, unknown routes, wrong methods), goes through
//! here, so that a client always gets JSON and a 4xx for a bad request.

use axum::extract::{FromRequest, Request};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use brdfkit::material::DescError;
use serde::de::DeserializeOwned;

/// An API error: the status and a message naming what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ApiError {
    pub status: StatusCode,
    pub message: String,
    /// The path of the offending field of a material description, when there is one.
    pub path: Option<String>,
}

impl ApiError {
    pub fn new(status: StatusCode, message: impl Into<String>) -> ApiError {
        ApiError { status, message: message.into(), path: None }
    }
    /// 400: the request is malformed or a value is out of range.
    pub fn bad_request(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::BAD_REQUEST, message)
    }
    /// 403: a path that would leave the data folder.
    pub fn forbidden(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::FORBIDDEN, message)
    }
    /// 404.
    pub fn not_found(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::NOT_FOUND, message)
    }
    /// 413: a body or a grid larger than the limits.
    pub fn too_large(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, message)
    }
    /// A material description that does not parse or build: 400 with the field's path.
    pub fn from_desc(prefix: &str, e: DescError) -> ApiError {
        let path = if e.path.is_empty() || e.path == "." { None } else { Some(format!("{prefix}{}", e.path)) };
        let message = match &path {
            Some(p) => format!("{p}: {}", e.message),
            None if prefix.is_empty() => e.message.clone(),
            None => format!("{}: {}", prefix.trim_end_matches('.'), e.message),
        };
        ApiError { status: StatusCode::BAD_REQUEST, message: one_line(&message), path }
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.status.as_u16(), self.message)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut body = serde_json::json!({ "error": self.message });
        if let Some(p) = self.path {
            body["path"] = serde_json::Value::String(p);
        }
        (self.status, axum::Json(body)).into_response()
    }
}

/// One line (serde's messages may span lines), control characters escaped, cut when long.
pub use brdfkit::text::one_line;

/// A JSON body, read within the body limit and parsed by serde_json; every failure is an
/// `ApiError` (413 for an oversized body, 400 naming the problem for anything else, whatever
/// the content type says).
pub struct ApiJson<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequest<S> for ApiJson<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let bytes = axum::body::Bytes::from_request(req, state).await.map_err(|e| {
            let status = e.status();
            if status == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::too_large(format!("request body is larger than the limit of {} bytes", crate::MAX_BODY_BYTES))
            } else {
                ApiError::new(status, format!("cannot read the request body: {}", one_line(&e.body_text())))
            }
        })?;
        if bytes.is_empty() {
            return Err(ApiError::bad_request("the request body is empty: send a JSON object"));
        }
        let de = &mut serde_json::Deserializer::from_slice(&bytes);
        serde_path_to_error::deserialize(de).map(ApiJson).map_err(|e| {
            let path = e.path().to_string();
            let inner = one_line(&e.into_inner().to_string());
            if path.is_empty() || path == "." {
                ApiError::bad_request(format!("invalid request body: {inner}"))
            } else {
                ApiError::bad_request(format!("invalid request body: {path}: {inner}"))
            }
        })
    }
}
