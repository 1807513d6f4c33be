//! What the server takes from whom, checked before any handler runs: requests addressed to the
//! server itself (its `Host`, against DNS rebinding) and not sent by another site's page (its
//! `Origin`), JSON bodies sent as JSON (a form or `text/plain` post is what a cross-site page
//! can send without asking), and bodies that arrive within [`BODY_TIMEOUT`]. Every refusal,
//! the router's own included (405), is the API's `{"error": ...}`.
use std::net::IpAddr;
use std::time::Duration;

use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{header, Method, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::Router;
use futures_util::StreamExt;

use super::error::ApiError;
use super::MAX_BODY_BYTES;

/// Time a request's body may take to arrive once its head has.
pub const BODY_TIMEOUT: Duration = Duration::from_secs(20);

/// The address the server answers to: its port, on any IP address or `localhost`.
#[derive(Clone, Copy, Debug)]
pub struct Address {
    pub port: u16,
}

impl Address {
    /// Whether `authority` (a `Host` header's value, or an origin without its scheme) names this
    /// server: an IP address or `localhost` (a DNS name could be an attacker's, rebound to this
    /// machine), with the server's port.
    pub fn is_own(&self, authority: &str) -> bool {
        let (host, port) = match authority.rsplit_once(':') {
            Some((host, port)) if !port.contains(']') => (host, port.parse::<u16>().ok()),
            _ => (authority, Some(80)),
        };
        let host = host.trim_start_matches('[').trim_end_matches(']');
        let named = host.eq_ignore_ascii_case("localhost") || host.parse::<IpAddr>().is_ok();
        named && port == Some(self.port)
    }
}

/// `router` behind the checks of this module, for the server at `address`.
pub fn protect(router: Router, address: Address) -> Router {
    router
        .layer(middleware::from_fn(json_refusals))
        .layer(middleware::from_fn_with_state(address, check))
}

async fn check(State(address): State<Address>, request: Request, next: Next) -> Response {
    match checked(address, request).await {
        Ok(request) => next.run(request).await,
        Err(refusal) => refusal.into_response(),
    }
}

/// `request` with its body read, or why it is refused.
async fn checked(address: Address, request: Request) -> Result<Request, ApiError> {
    let forbidden = |why: String| ApiError::Refused(StatusCode::FORBIDDEN, why);
    let header_text = |name| {
        request
            .headers()
            .get(name)
            .map(|v| v.to_str().unwrap_or_default().to_string())
    };
    let [host, origin, content_type, length] = [
        header::HOST,
        header::ORIGIN,
        header::CONTENT_TYPE,
        header::CONTENT_LENGTH,
    ]
    .map(header_text);
    let host = host.unwrap_or_default();
    if !address.is_own(&host) {
        return Err(forbidden(format!(
            "the request is addressed to {host:?}, not to this server: open it at http://127.0.0.1:{}/ (or by its IP address)",
            address.port
        )));
    }
    if let Some(origin) = origin {
        let own = origin
            .strip_prefix("http://")
            .is_some_and(|authority| address.is_own(authority));
        if !own {
            return Err(forbidden(format!(
                "the request comes from the page of another site ({origin:?}); only this server's own page may use its API"
            )));
        }
    }
    if request.method() != Method::POST {
        return Ok(request);
    }
    let content_type = content_type.unwrap_or_default();
    let essence = content_type.split(';').next().unwrap_or_default().trim();
    if !essence.eq_ignore_ascii_case("application/json") {
        return Err(ApiError::Refused(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!("the request body must be sent as application/json, not {content_type:?}"),
        ));
    }
    if length
        .and_then(|n| n.parse::<usize>().ok())
        .is_some_and(|n| n > MAX_BODY_BYTES)
    {
        return Err(ApiError::BodyTooLarge);
    }
    let (parts, body) = request.into_parts();
    let bytes = tokio::time::timeout(BODY_TIMEOUT, read_body(body))
        .await
        .map_err(|_| {
            ApiError::Refused(
                StatusCode::REQUEST_TIMEOUT,
                format!(
                    "the request's body did not arrive within {} s",
                    BODY_TIMEOUT.as_secs()
                ),
            )
        })??;
    Ok(Request::from_parts(parts, Body::from(bytes)))
}

/// The whole of a request's body, at most [`MAX_BODY_BYTES`].
async fn read_body(body: Body) -> Result<Vec<u8>, ApiError> {
    let mut stream = body.into_data_stream();
    let mut bytes = Vec::new();
    while let Some(chunk) = stream.next().await {
        let chunk = chunk.map_err(|e| {
            ApiError::BadRequest(format!("the request's body could not be read: {e}"))
        })?;
        if bytes.len() + chunk.len() > MAX_BODY_BYTES {
            return Err(ApiError::BodyTooLarge);
        }
        bytes.extend_from_slice(&chunk);
    }
    Ok(bytes)
}

/// Gives a refusal without a body of its own (the router's 405, an extractor's plain-text
/// rejection) the API's `{"error": ...}` form.
async fn json_refusals(request: Request, next: Next) -> Response {
    let (method, path) = (request.method().clone(), request.uri().path().to_string());
    let response = next.run(request).await;
    let status = response.status();
    let is_json = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(b"application/json"));
    if !(status.is_client_error() || status.is_server_error()) || is_json {
        return response;
    }
    let message = match status {
        StatusCode::METHOD_NOT_ALLOWED => format!("{method} is not allowed on {path}"),
        _ => format!(
            "{method} {path}: {}",
            status.canonical_reason().unwrap_or("refused")
        ),
    };
    ApiError::Refused(status, message).into_response()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_addresses_of_this_server_are_its_own() {
        let address = Address { port: 8080 };
        for own in [
            "127.0.0.1:8080",
            "localhost:8080",
            "[::1]:8080",
            "192.168.1.5:8080",
        ] {
            assert!(address.is_own(own), "{own}");
        }
        for foreign in [
            "evil.example:8080",
            "127.0.0.1:8081",
            "localhost",
            "127.0.0.1.evil.example:8080",
            "",
            "[::1]",
        ] {
            assert!(!address.is_own(foreign), "{foreign}");
        }
        assert!(Address { port: 80 }.is_own("localhost"));
    }
}
