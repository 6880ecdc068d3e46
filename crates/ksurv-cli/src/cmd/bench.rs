//! `ksurv bench paper`: the paper's experiment (section VI). Being written for issue E.

use clap::Args;
use std::process::ExitCode;

/// Arguments of `ksurv bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Which benchmark (only `paper`).
    pub which: String,
}

/// Runs `ksurv bench`.
pub fn run(a: BenchArgs) -> anyhow::Result<ExitCode> {
    Err(ksurv::Error::input(
        "<flags>",
        "bench",
        format!(
            "`{}`: the paper experiment is being built (issue E)",
            a.which
        ),
    )
    .into())
}
