//! The API's errors: each is one line for the page, sent as `{"error": "..."}` with its status.
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;

use super::target_input::MAX_UPLOAD_BYTES;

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
            ApiError::TooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::Busy => StatusCode::CONFLICT,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = serde_json::json!({ "error": self.to_string() });
        (self.status(), Json(body)).into_response()
    }
}
