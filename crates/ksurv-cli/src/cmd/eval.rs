//! `ksurv eval PROBLEM PATHS`: the survivor distribution and `Survive_k` of given paths.

use super::{common, output};
use clap::{Args, ValueEnum};
use ksurv::eval::report::{evaluate_report, EvalRequest};
use ksurv::eval::{monte_carlo, Method};
use ksurv::report::{MethodReport, Phase};
use ksurv::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Milliseconds since `t`, to the microsecond (as the planner's phases).
pub(super) fn ms_since(t: Instant) -> f64 {
    (t.elapsed().as_secs_f64() * 1e6).round() / 1e3
}

/// Monte Carlo samples without `--samples`.
const DEFAULT_SAMPLES: u64 = 100_000;

/// Evaluation methods.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum EvalMethod {
    /// Exact: the subset transform, the window sweep or the lattice, whichever fits; Monte Carlo
    /// (flagged `exact: false`) past their limits.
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
    /// Monte Carlo sample count (at most 1e9) [default: 100000]; with --method monte-carlo
    /// only.
    #[arg(long)]
    pub samples: Option<u64>,
    /// Stop after this many seconds, counted after loading. Monte Carlo reports the samples
    /// drawn so far (`method.samples`); the default method evaluates exactly when that fits
    /// the limit and otherwise draws its Monte Carlo fallback until it. Not for
    /// inclusion-exclusion.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Monte Carlo seed [default: 1]; with --method monte-carlo only.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Overrides the problem's k.
    #[arg(long, short = 'k')]
    pub k: Option<usize>,
    /// Write the output here instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `ksurv eval`.
pub fn run(a: EvalArgs) -> anyhow::Result<ExitCode> {
    let time_limit = common::time_limit(a.time_limit)?;
    if !matches!(a.method, EvalMethod::MonteCarlo) {
        // The default method's Monte Carlo fallback has fixed settings, so that its figure does
        // not depend on flags meant for another method.
        let fallback = format!(
            "applies to --method monte-carlo only (the default method's Monte Carlo fallback \
             draws {} samples with seed {})",
            ksurv::eval::FALLBACK_SAMPLES,
            ksurv::eval::FALLBACK_SEED
        );
        for (flag, given) in [
            ("--samples", a.samples.is_some()),
            ("--seed", a.seed.is_some()),
        ] {
            if given {
                return Err(Error::input("<flags>", flag, &fallback).into());
            }
        }
    }
    let samples = a.samples.unwrap_or(DEFAULT_SAMPLES);
    let max = monte_carlo::MAX_SAMPLES;
    if samples == 0 || samples > max {
        let why = if samples == 0 {
            "must be at least 1".to_string()
        } else {
            format!("{samples} is over the limit of {max}")
        };
        return Err(Error::input("<flags>", "--samples", why).into());
    }
    let seed = a.seed.unwrap_or(1);
    if time_limit.is_some() && matches!(a.method, EvalMethod::InclusionExclusion) {
        return Err(Error::input(
            "<flags>",
            "--time-limit",
            "applies to the default method and --method monte-carlo, not inclusion-exclusion",
        )
        .into());
    }
    let started = Instant::now();
    let problem = common::load_problem(&a.problem, a.k)?;
    output::input("paths file", &a.paths);
    let paths = problem.read_paths(&a.paths)?;
    output::check(&common::out_flag(&a.out))?;
    let load_ms = ms_since(started);
    let method = match a.method {
        EvalMethod::Exact => Method::Exact,
        EvalMethod::InclusionExclusion => Method::InclusionExclusion,
        EvalMethod::MonteCarlo => Method::MonteCarlo { samples, seed },
    };
    let req = EvalRequest {
        method,
        time_limit,
        give_up: None,
    };
    let evaluating = Instant::now();
    let mut report = evaluate_report(&problem, &paths, problem.k, &req)?;
    if time_limit.is_some() {
        // Under a time limit the output says where the time went: loading comes before it.
        report.phases = Some(vec![
            Phase {
                name: "load".into(),
                ms: load_ms,
                survivability: None,
            },
            Phase {
                name: "evaluation".into(),
                ms: ms_since(evaluating),
                survivability: Some(report.survivability),
            },
        ]);
    }
    if let Some(MethodReport::MonteCarlo(m)) = &report.method {
        if m.stopped_early {
            output::note!(
                "note: monte-carlo stopped at the time limit of {} s after {} of {} samples",
                m.time_limit,
                m.samples,
                m.samples_requested
            );
        }
    }
    common::write_json(common::opt_path(&a.out), &report)?;
    Ok(ExitCode::SUCCESS)
}
