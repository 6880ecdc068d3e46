//! `ksurv eval PROBLEM PATHS`: the survivor distribution and `Survive_k` of given paths.

use super::{common, output};
use clap::{Args, ValueEnum};
use ksurv::eval::{evaluate, forbids, monte_carlo, Evaluation, Evaluator, Method};
use ksurv::report::Report;
use ksurv::Error;
use std::path::PathBuf;
use std::process::ExitCode;

/// Monte Carlo samples without `--samples`.
const DEFAULT_SAMPLES: u64 = 100_000;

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
    /// Monte Carlo sample count (at most 1e9) [default: 100000]; with --method monte-carlo
    /// only.
    #[arg(long)]
    pub samples: Option<u64>,
    /// Monte Carlo: stop drawing samples after this many seconds and report those drawn so far
    /// (their count is in the output's `method.samples`).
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
    if time_limit.is_some() && !matches!(a.method, EvalMethod::MonteCarlo) {
        return Err(Error::input(
            "<flags>",
            "--time-limit",
            "applies to --method monte-carlo only",
        )
        .into());
    }
    let problem = common::load_problem(&a.problem, a.k)?;
    output::input("paths file", &a.paths);
    let paths = problem.read_paths(&a.paths)?;
    output::check(&common::out_flag(&a.out))?;
    if matches!(a.method, EvalMethod::InclusionExclusion) {
        // Refuse before computing anything per path.
        ksurv::eval::inclusion_exclusion::check(paths.len())?;
    }
    let (g, traps, k) = (&problem.map.graph, &problem.traps, problem.k);
    let mut stopped = None;
    let ev = match (a.method, time_limit) {
        (EvalMethod::MonteCarlo, Some(t)) => {
            let fs = forbids(traps, g, &paths);
            let deadline = std::time::Instant::now() + t;
            let est = monte_carlo::estimate_until(traps, &fs, samples, seed, Some(deadline))?;
            stopped = Some((est.samples, t));
            Evaluation {
                survival: fs.iter().map(|f| traps.survival(f)).collect(),
                confidence_interval: Some(est.wilson(k)),
                distribution: est.distribution(),
                evaluator: Evaluator::MonteCarlo,
            }
        }
        (method, _) => {
            let method = match method {
                EvalMethod::Exact => Method::Exact,
                EvalMethod::InclusionExclusion => Method::InclusionExclusion,
                EvalMethod::MonteCarlo => Method::MonteCarlo { samples, seed },
            };
            evaluate(traps, g, &paths, k, method)?
        }
    };
    let mut report = Report::new(&problem, k, &paths, &ev);
    if let Some((drawn, t)) = stopped {
        report.method = Some(ksurv::report::MethodReport::MonteCarlo(
            ksurv::report::MonteCarloMethod {
                name: "monte-carlo".into(),
                samples: drawn,
                samples_requested: samples,
                seed,
                stopped_early: drawn < samples,
                time_limit: t.as_secs_f64(),
            },
        ));
        if drawn < samples {
            output::note!(
                "note: monte-carlo stopped at the time limit of {} s after {drawn} of {} samples",
                t.as_secs_f64(),
                samples
            );
        }
    }
    common::write_output(common::opt_path(&a.out), &report.to_json())?;
    Ok(ExitCode::SUCCESS)
}
