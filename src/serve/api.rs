//! The handlers of the JSON API (docs/serve.md).
use std::convert::Infallible;
use std::panic::{catch_unwind, AssertUnwindSafe};

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::http::{StatusCode, Uri};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::Json;
use futures_util::stream::{self, Stream};
use serde::de::DeserializeOwned;
use softfold::design::{CancelFlag, DesignConfig};
use softfold::shape::builtin_listing;
use tokio::sync::mpsc;

use super::design_job::{DesignEvent, DesignJob, DesignRequest};
use super::error::ApiError;
use super::job::{CancelOnDrop, Slot};
use super::preview::{Preview, PreviewRequest};
use super::simulate_job::FoldJob;
use super::AppState;

/// `GET /api/targets`: the built-in targets, as `softfold targets` lists them, those of several
/// shapes (`EPFL`) last.
pub async fn targets() -> Json<serde_json::Value> {
    let list: Vec<_> = builtin_listing()
        .into_iter()
        .map(|(name, description)| serde_json::json!({ "name": name, "description": description }))
        .collect();
    Json(list.into())
}

/// `GET /api/defaults`: the default design parameters.
pub async fn defaults() -> Json<DesignConfig> {
    Json(DesignConfig::default())
}

/// `GET /api/limits`: the ranges the API accepts for the fields the page offers, so that the
/// page checks them as the API does.
pub async fn limits() -> Json<serde_json::Value> {
    use softfold::design::chains::MAX_CHAINS;
    use softfold::design::{MAX_GENERATIONS, MAX_POPULATION, MIN_CELLS, MIN_POPULATION};
    use softfold::sim::cell::calibrated_softness_range;
    use softfold::sim::{SoftnessPreset, MAX_CELLS, MAX_MAGNET_FORCE_N};
    let range = |min, max| serde_json::json!({ "min": min, "max": max });
    let (stiffest, softest) = calibrated_softness_range();
    let presets: Vec<_> = SoftnessPreset::ALL
        .iter()
        .map(|p| serde_json::json!({ "name": p.name(), "softness_m_per_n": p.paper_softness_m_per_n() }))
        .collect();
    Json(serde_json::json!({
        "design": {
            "max_cells": range(MIN_CELLS as f64, MAX_CELLS as f64),
            "population": range(MIN_POPULATION as f64, MAX_POPULATION as f64),
            "generations": range(0.0, MAX_GENERATIONS as f64),
            "chains": range(1.0, MAX_CHAINS as f64),
            // A seed is any u64; the page's numbers are exact up to 2^53 - 1.
            "seed": range(0.0, 9_007_199_254_740_991.0),
        },
        "sequence": {
            "cells": range(1.0, MAX_CELLS as f64),
            "softness_m_per_n": range(stiffest, softest),
            "presets": presets,
            "magnet_force_n": range(0.0, MAX_MAGNET_FORCE_N),
        },
    }))
}

/// `POST /api/previews`: the target as the design will see it (docs/serve.md).
pub async fn preview(body: Result<Bytes, BytesRejection>) -> Result<Json<Preview>, ApiError> {
    let request: PreviewRequest = parse_json(body)?;
    blocking(move || request.preview()).await?.map(Json)
}

pub async fn not_found(uri: Uri) -> ApiError {
    ApiError::NotFound(uri.path().to_string())
}

/// `POST /api/designs`: checks the request, then streams the design's progress and result as
/// server-sent events; the design stops when the stream is dropped (the page went away).
pub async fn start_design(
    State(state): State<AppState>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let request: DesignRequest = parse_json(body)?;
    let slot = Slot::acquire(&state.busy)?;
    // Rasterizing an uploaded target takes a while: off the server's threads, and within the
    // slot, which the rasterizing holds even if the page goes away meanwhile.
    let (job, slot) = blocking(move || (request.prepare(), slot)).await?;
    let job = job?;
    let cancel = CancelFlag::default();
    let (sender, receiver) = mpsc::unbounded_channel();
    let flag = cancel.clone();
    tokio::task::spawn_blocking(move || {
        // Held until the design returns, however the page fares meanwhile.
        let _slot = slot;
        let send = |event| {
            // A closed channel means the page is gone: the cancel flag stops the design.
            let _ = sender.send(event);
        };
        // A panic is a bug, but the page is told, as of any other failure.
        let ran = catch_unwind(AssertUnwindSafe(|| {
            DesignJob::run(job, &state.pool, &flag, &send)
        }));
        if let Err(panic) = ran {
            send(DesignEvent::Error(internal_error(panic.as_ref())));
        }
    });
    let events = event_stream(receiver, CancelOnDrop(cancel));
    Ok(Sse::new(events)
        .keep_alive(KeepAlive::default())
        .into_response())
}

/// The design's events until it ends; dropping the stream cancels the design.
fn event_stream(
    receiver: mpsc::UnboundedReceiver<DesignEvent>,
    cancel: CancelOnDrop,
) -> impl Stream<Item = Result<Event, Infallible>> {
    stream::unfold((receiver, cancel), |(mut receiver, cancel)| async move {
        let event = receiver.recv().await?;
        Some((Ok(sse_event(event)), (receiver, cancel)))
    })
}

fn sse_event(event: DesignEvent) -> Event {
    let (name, data) = match event {
        DesignEvent::Progress(progress) => ("progress", serde_json::json!(progress)),
        DesignEvent::Result(result) => ("result", *result),
        DesignEvent::Error(error) => ("error", serde_json::json!({ "error": error })),
    };
    Event::default().event(name).data(data.to_string())
}

/// `POST /api/simulations`: folds a SEQ.json (or design.json) and answers with the
/// measurements, a picture and the fold's frames.
pub async fn simulate(
    State(state): State<AppState>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<serde_json::Value>, ApiError> {
    let value: serde_json::Value = parse_json(body)?;
    let job = FoldJob::parse(&value.to_string())?;
    let slot = Slot::acquire(&state.busy)?;
    let cancel = CancelFlag::default();
    // Dropped with this handler's future when the client disconnects, which stops the fold (and
    // then nobody is waiting for its answer).
    let _cancel_on_drop = CancelOnDrop(cancel.clone());
    let result = blocking(move || {
        let _slot = slot;
        job.run(&cancel)
    })
    .await?;
    result.map(Json)
}

/// Runs `job` on a blocking thread; a panic in it is an internal error, not a dead server.
async fn blocking<T: Send + 'static>(
    job: impl FnOnce() -> T + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(job).await.map_err(|e| {
        ApiError::Internal(match e.try_into_panic() {
            Ok(panic) => internal_error(panic.as_ref()),
            Err(e) => format!("the job failed: {e}"),
        })
    })
}

/// The page's words for a panic: a bug, and what it said.
fn internal_error(panic: &(dyn std::any::Any + Send)) -> String {
    let message = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_default();
    format!(
        "internal error (a bug in softfold {}): {message}",
        env!("CARGO_PKG_VERSION")
    )
}

/// A JSON request body: UTF-8, no key twice, the endpoint's fields; otherwise 400 (413 past the
/// body limit).
fn parse_json<T: DeserializeOwned>(body: Result<Bytes, BytesRejection>) -> Result<T, ApiError> {
    let bytes = body.map_err(|rejection| match rejection.status() {
        StatusCode::PAYLOAD_TOO_LARGE => ApiError::BodyTooLarge,
        _ => ApiError::BadRequest(rejection.body_text()),
    })?;
    let bad = |e: String| ApiError::BadRequest(format!("not a valid request: {e}"));
    let text = softfold::input::utf8_text(&bytes).map_err(|e| bad(e.to_string()))?;
    softfold::input::check_unique_keys(text).map_err(|e| bad(e.to_string()))?;
    // The error names the field it is about (`parameters.max_cells: invalid type: null ...`).
    let mut json = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut json).map_err(|e| {
        match e.path().to_string().as_str() {
            "." => bad(e.inner().to_string()),
            path => bad(format!("{path}: {}", e.inner())),
        }
    })?;
    json.end().map_err(|e| bad(e.to_string()))?;
    Ok(value)
}
