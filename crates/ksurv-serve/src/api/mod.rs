//! The router: the page, its assets and the JSON API, with the limits as layers (body size,
//! request timeout) and shared state behind an `Arc`.

mod compute;
mod plan;
mod upload;

use crate::error::ApiError;
use crate::limits::{Cancel, Slots};
use crate::store::Store;
use crate::{assets, Config, Preloaded};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use ksurv::problem::Within;
use ksurv::Problem;
use serde_json::{json, Value};
use std::sync::Arc;
use std::time::Instant;
use tower_http::timeout::TimeoutLayer;

/// What every handler shares.
pub struct AppState {
    pub config: Config,
    pub store: Store,
    pub slots: Slots,
}

impl AppState {
    pub fn new(config: Config, preloaded: Preloaded) -> Result<AppState, crate::ServeError> {
        let folder = config.allow_files.as_deref().map(Within::new).transpose()?;
        let store = Store::new(config.upload_cap, folder);
        for (name, bytes) in assets::example_files() {
            store.pin(name, bytes);
        }
        for (name, bytes) in preloaded.0 {
            store.pin(name, bytes);
        }
        let slots = Slots::new(config.slots.max(1), config.queue);
        Ok(AppState {
            config,
            store,
            slots,
        })
    }

    /// Runs `work` on a blocking thread once a slot is free. The slot is held until the work
    /// ends, even when the request is gone; `cancel` tells the work to stop early.
    pub async fn blocking<T: Send + 'static>(
        self: &Arc<Self>,
        cancel: Cancel,
        work: impl FnOnce(&Cancel) -> Result<T, ApiError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let slot = self.slots.acquire().await?;
        let job = tokio::task::spawn_blocking(move || {
            let _slot = slot;
            if cancel.cancelled() {
                return Err(ApiError::status(StatusCode::REQUEST_TIMEOUT, "cancelled"));
            }
            work(&cancel)
        });
        job.await.map_err(|e| {
            ApiError::status(
                StatusCode::INTERNAL_SERVER_ERROR,
                format!("internal error: the computation failed ({e})"),
            )
        })?
    }

    /// Refuses a time limit past the request timeout (the request would time out first).
    pub fn check_time_limit(&self, t: Option<std::time::Duration>) -> Result<(), ApiError> {
        let limit = self.config.request_timeout;
        if t.is_some_and(|t| t > limit) {
            return Err(ApiError::field(
                "options",
                "time_limit",
                format!(
                    "is over the server's limit of {} seconds a request",
                    limit.as_secs_f64()
                ),
            ));
        }
        Ok(())
    }

    /// Runs `work` on the body's problem (its k overridden by `k`) on a blocking thread once a
    /// slot is free; the work is told to stop if the request ends first.
    pub async fn with_problem<T: Send + 'static>(
        self: &Arc<Self>,
        body: Value,
        k: Option<usize>,
        work: impl FnOnce(&Problem, &Value) -> Result<T, ApiError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let cancel = self.cancel();
        let guard = cancel.guard();
        let state = self.clone();
        let out = self
            .blocking(cancel, move |_| work(&state.problem(&body, k)?, &body))
            .await;
        guard.disarm();
        out
    }

    /// A cancel token whose deadline is the request timeout from now.
    pub fn cancel(&self) -> Cancel {
        Cancel::new(Instant::now() + self.config.request_timeout)
    }

    /// The problem of a request body, read through the server's store; with `k` overriding
    /// its k when given (checked against its robots).
    pub fn problem(&self, body: &Value, k: Option<usize>) -> Result<Problem, ApiError> {
        let mut value = body
            .get("problem")
            .cloned()
            .ok_or_else(|| ApiError::field("request", "problem", "is required"))?;
        if let (Some(_), Some(top)) = (k, value.as_object_mut()) {
            // A valid placeholder: the given k is checked below, against the robots' count.
            top.insert("k".into(), 1.into());
        }
        let mut p = Problem::from_json_with(&value, &self.store, "problem")?;
        if let Some(k) = k {
            if k < 1 || k > p.n() {
                return Err(ApiError::field(
                    "options",
                    "k",
                    format!("k = {k} is outside 1..{}", p.n()),
                ));
            }
            p.k = k;
        }
        Ok(p)
    }
}

/// The router over `state`.
pub fn router(state: Arc<AppState>) -> Router {
    let timeout = state.config.request_timeout;
    Router::new()
        .route("/", get(assets::index))
        .route("/assets/{file}", get(assets::asset))
        .route("/api/health", get(health))
        .route("/api/initial", get(initial))
        .route("/api/examples", get(examples))
        .route("/api/scene", post(compute::scene))
        .route("/api/plan", post(plan::plan))
        .route("/api/plan/stream", post(plan::stream))
        .route("/api/eval", post(compute::eval))
        .route("/api/sample", post(compute::sample))
        .route("/api/render", post(compute::render))
        .route("/api/geojson", post(compute::geojson))
        .route("/api/upload", post(upload::upload))
        .fallback(not_found)
        .layer(DefaultBodyLimit::max(crate::MAX_BODY_BYTES))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            timeout,
        ))
        .with_state(state)
}

async fn not_found() -> ApiError {
    ApiError::status(StatusCode::NOT_FOUND, "request: no such page or API route")
}

/// A JSON body, refused with the CLI's kind of message: 413 past the size limit, 400 when it
/// is not JSON or not an object.
pub fn json_body(body: Result<Bytes, BytesRejection>) -> Result<Value, ApiError> {
    let bytes = body.map_err(|e| {
        let status = e.status();
        if status == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::status(
                status,
                format!(
                    "request: too large: more than {} bytes",
                    crate::MAX_BODY_BYTES
                ),
            )
        } else {
            ApiError::status(status, format!("request: {}", e.body_text()))
        }
    })?;
    let v: Value = serde_json::from_slice(&bytes)
        .map_err(|e| ApiError::bad(format!("request: invalid JSON: {e}")))?;
    if !v.is_object() {
        return Err(ApiError::bad("request: must be a JSON object"));
    }
    Ok(v)
}

/// A body of JSON text.
pub fn json_text(text: String) -> Response {
    ([(header::CONTENT_TYPE, "application/json")], text).into_response()
}

async fn health(State(s): State<Arc<AppState>>) -> Response {
    let (running, queued, slots, queue) = s.slots.status();
    axum::Json(json!({
        "status": "ok",
        "version": env!("CARGO_PKG_VERSION"),
        "plans": {"running": running, "queued": queued, "slots": slots, "queue": queue},
        "uploads": {"bytes": s.store.upload_bytes(), "cap": s.config.upload_cap},
    }))
    .into_response()
}

async fn initial(State(s): State<Arc<AppState>>) -> Response {
    axum::Json(json!({"name": s.config.initial.name, "problem": s.config.initial.problem}))
        .into_response()
}

async fn examples() -> Response {
    let list: Vec<Value> = assets::examples()
        .into_iter()
        .map(|(name, problem)| json!({"name": name, "problem": problem}))
        .collect();
    axum::Json(json!({ "examples": list })).into_response()
}
