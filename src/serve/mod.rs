//! `softfold serve`: one page (embedded in the binary) and the JSON API it calls, documented in
//! docs/serve.md. Designs and folds run on blocking threads, one at a time (two cores), and stop
//! when their page goes away.
mod api;
mod chains_result;
mod design_job;
mod error;
pub mod guard;
mod job;
mod legend;
pub mod listen;
mod pictures;
mod preview;
mod report;
mod simulate_job;
mod target_input;
mod warnings;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use axum::extract::DefaultBodyLimit;
use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::{get, post};
use axum::Router;

/// Largest request body, bytes: an upload at its limit in base64 (4/3 larger), and room for the
/// rest of the request.
const MAX_BODY_BYTES: usize = target_input::MAX_UPLOAD_BYTES / 3 * 4 + (64 << 10);

#[derive(Clone)]
pub struct AppState {
    /// Set while a design or fold runs.
    busy: Arc<AtomicBool>,
    /// The designs' worker threads.
    pool: Arc<rayon::ThreadPool>,
}

impl AppState {
    pub fn new(pool: rayon::ThreadPool) -> Self {
        Self {
            busy: Arc::default(),
            pool: Arc::new(pool),
        }
    }
}

pub fn router(state: AppState) -> Router {
    Router::new()
        .route(
            "/",
            get(asset(
                "text/html; charset=utf-8",
                include_str!("assets/index.html"),
            )),
        )
        .route(
            "/app.js",
            get(asset(
                "text/javascript; charset=utf-8",
                include_str!("assets/app.js"),
            )),
        )
        .route(
            "/app.css",
            get(asset(
                "text/css; charset=utf-8",
                include_str!("assets/app.css"),
            )),
        )
        .route(
            "/favicon.svg",
            get(asset("image/svg+xml", include_str!("assets/favicon.svg"))),
        )
        .route("/api/targets", get(api::targets))
        .route("/api/defaults", get(api::defaults))
        .route("/api/limits", get(api::limits))
        .route("/api/previews", post(api::preview))
        .route("/api/designs", post(api::start_design))
        .route("/api/simulations", post(api::simulate))
        .fallback(api::not_found)
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .with_state(state)
}

/// A handler answering with one embedded file.
fn asset(
    content_type: &'static str,
    body: &'static str,
) -> impl Fn() -> std::future::Ready<axum::response::Response> + Clone {
    move || std::future::ready(([(header::CONTENT_TYPE, content_type)], body).into_response())
}
