//! `POST /api/plan` and `/api/plan/stream`: `ksurv plan`'s JSON for a problem and options,
//! plain or as server-sent events with progress first.

use super::{json_body, json_text, AppState};
use crate::error::{one_line, ApiError};
use crate::limits::{Cancel, Guard};
use crate::options;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use futures_util::Stream;
use ksurv::progress::Update;
use serde_json::json;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;

/// Progress events go out at most this often (stage changes always).
const EVERY: Duration = Duration::from_millis(100);

/// Reads the request and returns the work that plans it.
fn prepare(
    s: &Arc<AppState>,
    body: Result<Bytes, BytesRejection>,
) -> Result<impl FnOnce(&Cancel) -> Result<String, ApiError> + Send + 'static, ApiError> {
    let body = json_body(body)?;
    if let Some(k) = body.as_object().and_then(|o| {
        o.keys()
            .find(|k| !matches!(k.as_str(), "problem" | "options"))
    }) {
        return Err(ApiError::field(
            "request",
            k,
            "unknown field (expected problem, options)",
        ));
    }
    let opts = options::plan(&options::object(body.get("options"))?)?;
    s.check_time_limit(opts.heuristic.time_limit)?;
    let limit = s.config.request_timeout;
    let state = s.clone();
    Ok(move |cancel: &Cancel| {
        let problem = state.problem(&body, opts.k)?;
        let out =
            ksurv::plan::plan_report(&problem, problem.k, opts.planner, &opts.heuristic, cancel)?;
        if cancel.expired() && opts.heuristic.time_limit.is_none() {
            return Err(ApiError::status(
                axum::http::StatusCode::REQUEST_TIMEOUT,
                format!(
                    "options: time_limit: the plan ran past the server's limit of {} seconds; give a time limit",
                    limit.as_secs_f64()
                ),
            ));
        }
        Ok(out.report.to_json())
    })
}

/// `POST /api/plan`.
pub async fn plan(
    State(s): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let work = prepare(&s, body)?;
    let cancel = s.cancel();
    let guard = cancel.guard();
    let text = s.blocking(cancel, work).await?;
    guard.disarm();
    Ok(json_text(text))
}

/// `POST /api/plan/stream`: `progress` events, then one `result` (the plan JSON) or `error`.
pub async fn stream(
    State(s): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let work = prepare(&s, body)?;
    let (tx, rx) = mpsc::channel::<Event>(32);
    let started = Instant::now();
    let last: Mutex<Option<(Instant, &'static str)>> = Mutex::new(None);
    let progress_tx = tx.clone();
    let sink = move |u: &Update| {
        let now = Instant::now();
        let mut l = last
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let stage = u.stage.name();
        if l.is_some_and(|(t, s)| s == stage && now.duration_since(t) < EVERY) {
            return;
        }
        *l = Some((now, stage));
        let data = json!({
            "stage": stage,
            "fraction": u.fraction,
            "best": u.best,
            "bound": u.bound,
            "elapsed_ms": started.elapsed().as_secs_f64() * 1e3,
        });
        // A full channel drops the event: progress is advisory.
        let _ = progress_tx.try_send(Event::default().event("progress").data(data.to_string()));
    };
    let cancel = s.cancel().with_sink(Arc::new(sink));
    let guard = cancel.guard();
    let state = s.clone();
    tokio::spawn(async move {
        let event = match state.blocking(cancel, work).await {
            Ok(text) => Event::default().event("result").data(text),
            Err(e) => Event::default().event("error").data(
                json!({"error": one_line(&e.message), "status": e.status.as_u16()}).to_string(),
            ),
        };
        let _ = tx.send(event).await;
    });
    let events = Guarded { rx, _guard: guard };
    Ok(Sse::new(events)
        .keep_alive(KeepAlive::new().interval(Duration::from_secs(5)))
        .into_response())
}

/// The event stream, holding the guard that cancels the plan when the client goes away (the
/// stream is dropped).
struct Guarded {
    rx: mpsc::Receiver<Event>,
    _guard: Guard,
}

impl Stream for Guarded {
    type Item = Result<Event, std::convert::Infallible>;

    fn poll_next(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Self::Item>> {
        self.rx.poll_recv(cx).map(|e| e.map(Ok))
    }
}
