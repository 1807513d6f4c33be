//! The API's errors: each is one line for the page, sent as `{"error": "..."}` with its status.
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;

use super::target_input::MAX_UPLOAD_BYTES;
use super::MAX_BODY_BYTES;

#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The request is not the JSON the endpoint takes.
    #[error("{0}")]
    BadRequest(String),
    /// Well-formed, but the library refuses it (a shape it cannot use, invalid parameters).
    #[error("{0}")]
    Unprocessable(String),
    #[error("the upload is larger than the {} MiB a target file may have", MAX_UPLOAD_BYTES >> 20)]
    TooLarge,
    /// The request's body is over the limit, whatever it holds.
    #[error(
        "the request is larger than the {:.1} MiB a request may have (room for an upload of {} MiB in base64)",
        MAX_BODY_BYTES as f64 / f64::from(1 << 20),
        MAX_UPLOAD_BYTES >> 20
    )]
    BodyTooLarge,
    /// A refusal of the HTTP layer ([`super::guard`]): a foreign `Host` or `Origin`, a body
    /// not sent as JSON or too slow, a method an endpoint does not take.
    #[error("{1}")]
    Refused(StatusCode, String),
    #[error("a design or fold is already running, and the server runs one at a time: wait for it or cancel it")]
    Busy,
    #[error("no such page or API endpoint: {0}")]
    NotFound(String),
    #[error("{0}")]
    Internal(String),
}

impl ApiError {
    pub fn status(&self) -> StatusCode {
        match self {
            ApiError::BadRequest(_) => StatusCode::BAD_REQUEST,
            ApiError::Unprocessable(_) => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::TooLarge | ApiError::BodyTooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::Refused(status, _) => *status,
            ApiError::Busy => StatusCode::CONFLICT,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        // What the message quotes of the request (a name, a key) is cut short, on one line.
        let body = serde_json::json!({ "error": softfold::input::one_line(&self.to_string()) });
        (self.status(), Json(body)).into_response()
    }
}
