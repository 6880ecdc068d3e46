//! The server's errors: [`ApiError`], a request's (a status and the CLI's one-line message,
//! sent as `{"error": ...}`), and [`ServeError`], starting the server's.

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use std::net::SocketAddr;

/// A request that failed: its status and message.
#[derive(Debug)]
pub struct ApiError {
    pub status: StatusCode,
    pub message: String,
    /// Seconds to wait before retrying (503).
    pub retry_after: Option<u32>,
}

impl ApiError {
    /// 400 with the message of a library error (`FILE: FIELD: what is wrong`).
    pub fn bad(message: impl std::fmt::Display) -> ApiError {
        ApiError::status(StatusCode::BAD_REQUEST, message)
    }

    /// An error of field `field` of the request part `part` (`options`, `paths`, ...).
    pub fn field(
        part: &str,
        field: impl std::fmt::Display,
        message: impl std::fmt::Display,
    ) -> ApiError {
        ApiError::bad(ksurv::Error::input(part, field, message))
    }

    pub fn status(status: StatusCode, message: impl std::fmt::Display) -> ApiError {
        ApiError {
            status,
            message: message.to_string(),
            retry_after: None,
        }
    }

    /// 503: every plan slot and queue place is taken.
    pub fn busy(running: usize, queued: usize) -> ApiError {
        ApiError {
            status: StatusCode::SERVICE_UNAVAILABLE,
            message: format!(
                "server busy: {running} plan(s) running and {queued} waiting; retry shortly"
            ),
            retry_after: Some(1),
        }
    }

    /// A library error: 400 for bad input and limits, 500 otherwise.
    pub fn library(e: ksurv::Error) -> ApiError {
        match e {
            ksurv::Error::Input { .. } => ApiError::bad(e),
            ksurv::Error::Limit(m) => ApiError::bad(format!("request: {m}")),
            ksurv::Error::Io { .. } => ApiError::status(StatusCode::BAD_REQUEST, e),
        }
    }
}

impl From<ksurv::Error> for ApiError {
    fn from(e: ksurv::Error) -> ApiError {
        ApiError::library(e)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = serde_json::json!({ "error": one_line(&self.message) });
        let mut r = (self.status, axum::Json(body)).into_response();
        if let Some(s) = self.retry_after {
            r.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        r
    }
}

/// The message on one line, without control characters.
pub fn one_line(m: &str) -> String {
    m.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The initial problem or a setting is invalid.
    #[error(transparent)]
    Input(#[from] ksurv::Error),
    /// The address could not be bound.
    #[error("cannot bind {0}: {1}")]
    Bind(SocketAddr, #[source] std::io::Error),
}
