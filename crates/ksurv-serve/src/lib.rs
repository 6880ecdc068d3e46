//! `ksurv serve`: a page to plan in the browser and a JSON API over the ksurv library, on one
//! local HTTP server.
//!
//! The API answers what the command line prints, bit for bit (timings aside): a plan is
//! [`ksurv::plan::plan_report`]'s report, an evaluation [`ksurv::eval::evaluate`]'s, a picture
//! `ksurv-render`'s. What the server adds is what a server owes its host:
//!
//! * it binds to `127.0.0.1` unless told otherwise;
//! * problems read no files on disk: maps come inline or uploaded (held in memory under a
//!   total cap, least recently used evicted), unless [`Config::allow_files`] opens one folder,
//!   read-only;
//! * at most 256 connections are open at once, and a request's headers must come within 10 s;
//! * bodies are capped ([`MAX_BODY_BYTES`], 413 past it), every request has a timeout, and at
//!   most [`Config::slots`] plans run at once with a short queue behind them (503 with
//!   `Retry-After` past it); a plan whose client goes away is cancelled;
//! * bad input is a 400 with the CLI's `FILE: FIELD: what is wrong` line, and the server lives
//!   on.
//!
//! The crate is separate from the library so that the library keeps no server dependencies.

mod api;
mod assets;
mod conn;
mod error;
mod limits;
mod options;
mod scene;
mod store;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

pub use error::ServeError;

/// Largest request body, in bytes: the library's limit for a JSON file (64 MiB).
pub const MAX_BODY_BYTES: usize = ksurv::problem::MAX_JSON_BYTES as usize;

/// How the server runs.
#[derive(Debug, Clone)]
pub struct Config {
    /// The problem the page opens with: its JSON and the name shown for it.
    pub initial: Initial,
    /// A folder that problems may read files from (read-only, nothing outside it).
    pub allow_files: Option<PathBuf>,
    /// Plans that run at once (default: the number of cores).
    pub slots: usize,
    /// Plans that may wait for a slot; past them the server answers 503.
    pub queue: usize,
    /// Longest a request may take, and longest a plan may run without its own time limit.
    pub request_timeout: Duration,
    /// Total bytes of uploaded files held in memory.
    pub upload_cap: usize,
}

/// The problem the page opens with.
#[derive(Debug, Clone)]
pub struct Initial {
    /// Shown on the page (`demo`, or the file's name).
    pub name: String,
    /// The problem's JSON, its file names pointing into the server's store.
    pub problem: serde_json::Value,
}

impl Config {
    /// The defaults: the demo problem, no files, one plan per core and a queue of eight,
    /// two-minute requests and 256 MiB of uploads.
    pub fn new(initial: Initial) -> Config {
        Config {
            initial,
            allow_files: None,
            slots: std::thread::available_parallelism().map_or(2, |n| n.get()),
            queue: 8,
            request_timeout: Duration::from_secs(120),
            upload_cap: 256 << 20,
        }
    }
}

/// The demo problem (the paper's environment, seed 1, 5 robots, k = 1), as `ksurv demo`
/// writes it.
pub fn demo_problem() -> Initial {
    Initial {
        name: "demo".into(),
        problem: serde_json::json!({
            "map": {"grid": ksurv::paper::rows(1)},
            "traps": {"model": "disc", "radius": ksurv::paper::RADIUS, "p": ksurv::paper::P},
            "robots": {"count": 5, "start": [0, 0], "goal": [49, 49]},
            "k": 1
        }),
    }
}

/// Reads a problem file for [`Config::initial`]: the files it names are read now (the
/// operator named them) and held in the server's store under their names, so that the page
/// can send the problem back without the server reading the disk again.
pub fn initial_from_file(
    path: &std::path::Path,
) -> Result<(Initial, store::Preloaded), ServeError> {
    store::preload(path)
}

/// A server bound to its address, ready to run.
pub struct Server {
    listener: tokio::net::TcpListener,
    state: Arc<api::AppState>,
}

impl Server {
    /// Binds `addr` (port 0: an ephemeral port) with `config` and the files `preloaded` from the
    /// initial problem.
    pub async fn bind(
        addr: SocketAddr,
        config: Config,
        preloaded: store::Preloaded,
    ) -> Result<Server, ServeError> {
        let state = Arc::new(api::AppState::new(config, preloaded)?);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .map_err(|e| ServeError::Bind(addr, e))?;
        Ok(Server { listener, state })
    }

    /// The address bound.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// Serves until `shutdown` completes.
    pub async fn run(
        self,
        shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        conn::serve(self.listener, api::router(self.state), shutdown).await
    }
}

pub use store::Preloaded;
