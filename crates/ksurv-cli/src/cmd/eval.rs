//! `ksurv eval PROBLEM PATHS`: the survivor distribution and `Survive_k` of given paths.

use super::common;
use clap::{Args, ValueEnum};
use ksurv::eval::{evaluate, Method};
use ksurv::report::Report;
use std::path::PathBuf;
use std::process::ExitCode;

/// Evaluation methods.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum EvalMethod {
    /// Exact (signatures, zeta/Möbius or DP).
    Exact,
    /// The paper's inclusion–exclusion formula (refuses past 2^24 terms).
    InclusionExclusion,
    /// Seeded Monte Carlo sampling with a 95% Wilson interval.
    MonteCarlo,
}

/// Arguments of `ksurv eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// Problem file (JSON).
    pub problem: PathBuf,
    /// Paths file (JSON), or a plan file.
    pub paths: PathBuf,
    /// Evaluation method.
    #[arg(long, value_enum, default_value = "exact")]
    pub method: EvalMethod,
    /// Monte Carlo sample count.
    #[arg(long, default_value_t = 100_000)]
    pub samples: u64,
    /// Monte Carlo seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Overrides the problem's k.
    #[arg(long, short = 'k')]
    pub k: Option<usize>,
    /// Write the output here instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `ksurv eval`.
pub fn run(a: EvalArgs) -> anyhow::Result<ExitCode> {
    let problem = common::load_problem(&a.problem, a.k)?;
    let paths = problem.read_paths(&a.paths)?;
    let method = match a.method {
        EvalMethod::Exact => Method::Exact,
        EvalMethod::InclusionExclusion => Method::InclusionExclusion,
        EvalMethod::MonteCarlo => Method::MonteCarlo {
            samples: a.samples,
            seed: a.seed,
        },
    };
    let ev = evaluate(
        &problem.traps,
        &problem.map.graph,
        &paths,
        problem.k,
        method,
    )?;
    let report = Report::new(&problem, problem.k, &paths, &ev);
    common::write_output(common::opt_path(&a.out), &report.to_json())?;
    Ok(ExitCode::SUCCESS)
}
