//! `ksurv serve [PROBLEM]`: the page and the JSON API on a local HTTP server (the
//! `ksurv-serve` crate), opening with PROBLEM or the demo problem.

use super::output::{self, say};
use clap::Args;
use ksurv::Error;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `ksurv serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// Problem file the page opens with (the files it names are read once, now) [default: the
    /// demo problem].
    pub problem: Option<PathBuf>,
    /// Address to listen on; port 0 picks a free port. Anything but a loopback address is
    /// reachable from other machines and prints a warning.
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,
    /// A folder that problems sent to the server may read files from (read-only; no path may
    /// leave it). Without it, problems read no files on disk.
    #[arg(long)]
    pub allow_files: Option<PathBuf>,
    /// Plans (and other computations) that run at once [default: the number of cores].
    #[arg(long)]
    pub slots: Option<usize>,
    /// Requests that may wait for a slot; past them the server answers 503 with Retry-After.
    #[arg(long, default_value_t = 8)]
    pub queue: usize,
    /// Longest a request may take, in seconds (a plan without its own time limit is stopped
    /// there).
    #[arg(long, default_value_t = 120.0)]
    pub request_timeout: f64,
    /// Total megabytes of uploaded files held in memory (least recently used evicted).
    #[arg(long, default_value_t = 256)]
    pub upload_mb: usize,
}

/// Runs `ksurv serve` until Ctrl-C.
pub fn run(a: ServeArgs) -> anyhow::Result<ExitCode> {
    let timeout = ksurv::plan::time_limit(a.request_timeout, "<flags>", "--request-timeout")?;
    if a.slots == Some(0) {
        return Err(Error::input("<flags>", "--slots", "must be at least 1").into());
    }
    let upload_cap = a
        .upload_mb
        .checked_mul(1 << 20)
        .ok_or_else(|| Error::input("<flags>", "--upload-mb", "is too large"))?;
    let (initial, preloaded) = match &a.problem {
        Some(p) => {
            output::input("problem file", p);
            ksurv_serve::initial_from_file(p)?
        }
        None => (ksurv_serve::demo_problem(), Default::default()),
    };
    let mut config = ksurv_serve::Config::new(initial);
    config.allow_files = a.allow_files.clone();
    if let Some(s) = a.slots {
        config.slots = s;
    }
    config.queue = a.queue;
    config.request_timeout = timeout;
    config.upload_cap = upload_cap;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        // Plans recurse deeper than a default thread's 2 MiB allows on large maps.
        .thread_stack_size(16 << 20)
        .build()
        .map_err(|e| anyhow::anyhow!("starting the server's runtime: {e}"))?;
    runtime.block_on(async move {
        let server = ksurv_serve::Server::bind(a.bind, config, preloaded).await?;
        let addr = server.local_addr()?;
        if !addr.ip().is_loopback() {
            output::note!(
                "warning: listening on {addr}: other machines can reach this server; bind 127.0.0.1 to keep it local"
            );
        }
        say!("ksurv serve: http://{addr}/  (Ctrl-C stops it)")?;
        server
            .run(async {
                let _ = tokio::signal::ctrl_c().await;
            })
            .await?;
        Ok(ExitCode::SUCCESS)
    })
}
