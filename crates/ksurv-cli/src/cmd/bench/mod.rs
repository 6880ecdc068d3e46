//! `ksurv bench paper`: the paper's experiment (section VI) in one command, and
//! `ksurv bench merge`: the same outputs from the JSON Lines of a split run.
//!
//! Runs [`ksurv::experiment`] (12 method rows × k = 1..4 × the repetitions, in parallel with
//! rayon; `RAYON_NUM_THREADS` sets the thread count and never changes a `Survive_k`) and writes
//! into `--out`: `table1.md`, `table1.csv`, `figure6.svg`, `figure6.png` and
//! `figure5-k{1,2,4}.png` (ksurv's default plan on repetition 0's environment).
//!
//! The work is cut into units (one repetition × one generation key, see
//! [`ksurv::experiment::Unit`]). `--shard I/N` runs the units `u` with `u mod N == I` and only
//! writes their results to `--jsonl FILE` (one line per unit, [`jsonl`]); `ksurv bench merge`
//! reads such files back. An unsplit run is "all units, then [`report::write`]", and so is a
//! merge, so both write the same tables (timings aside). `docs/cluster.md` shows Slurm and GNU
//! parallel recipes.

mod jsonl;
mod merge;
mod report;
mod table;

use crate::cmd::output::note;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use ksurv::experiment::{self, Setup, Unit};
use ksurv::Error;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `ksurv bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Which benchmark.
    #[command(subcommand)]
    pub which: Which,
}

/// Which benchmark.
#[derive(Subcommand, Debug)]
pub enum Which {
    /// The paper's section VI: Table I, Figure 6 and Figure 5, plus ksurv's default planner.
    Paper(PaperArgs),
    /// Writes the outputs of `bench paper --out` from the `--jsonl` files of its shards.
    Merge(merge::MergeArgs),
}

/// Arguments of `ksurv bench paper`.
#[derive(Args, Debug)]
pub struct PaperArgs {
    /// Repetitions (random environments) to average.
    #[arg(long, default_value_t = 10)]
    pub reps: usize,
    /// Output directory, created if missing (default: paper-bench); not with --shard.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Base seed: repetition r uses environment and planner seed S + r.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Candidates w (the paper: 100); smaller values only make quick checks faster.
    #[arg(long, default_value_t = 100, hide = true)]
    pub candidates: usize,
    /// Run only the units u with u mod N == I (0 <= I < N; 3 units per repetition) and write
    /// them to --jsonl (required) instead of tables; `ksurv bench merge` joins the shards.
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Also write one JSON line per finished unit to FILE (truncated first).
    #[arg(long, value_name = "FILE")]
    pub jsonl: Option<PathBuf>,
}

/// `I/N` of `--shard`: `N >= 1`, `I < N`.
pub(crate) fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected I/N (for example 0/4), got `{s}`"))?;
    let num = |x: &str| x.trim().parse::<usize>().ok();
    match (num(i), num(n)) {
        (Some(i), Some(n)) if n >= 1 && i < n => Ok((i, n)),
        (Some(_), Some(0)) => Err(format!("N must be at least 1, got `{s}`")),
        (Some(_), Some(_)) => Err(format!("I must be in 0..N, got `{s}`")),
        _ => Err(format!(
            "expected I/N with whole numbers (for example 0/4), got `{s}`"
        )),
    }
}

fn flag_error(flag: &str, message: impl std::fmt::Display) -> anyhow::Error {
    Error::input("<flags>", flag, message).into()
}

/// Runs `ksurv bench`.
pub fn run(a: BenchArgs) -> anyhow::Result<ExitCode> {
    match a.which {
        Which::Paper(p) => paper(p),
        Which::Merge(m) => merge::run(m),
    }
}

fn paper(a: PaperArgs) -> anyhow::Result<ExitCode> {
    if a.reps == 0 || a.reps > 10_000 {
        return Err(flag_error(
            "--reps",
            format!("must be in 1..=10000, got {}", a.reps),
        ));
    }
    if a.candidates == 0 || a.candidates > 10_000 {
        return Err(flag_error(
            "--candidates",
            format!("must be in 1..=10000, got {}", a.candidates),
        ));
    }
    let shard = match &a.shard {
        None => None,
        Some(s) => Some(parse_shard(s).map_err(|m| flag_error("--shard", m))?),
    };
    if shard.is_some() && a.jsonl.is_none() {
        return Err(flag_error(
            "--shard",
            "a shard writes its results only to --jsonl FILE; give one",
        ));
    }
    if shard.is_some() && a.out.is_some() {
        return Err(flag_error(
            "--out",
            "a shard writes no tables; join the shards' --jsonl files with `ksurv bench merge FILES... --out DIR`",
        ));
    }
    let out = a.out.unwrap_or_else(|| PathBuf::from("paper-bench"));
    let setup = Setup {
        reps: a.reps,
        seed: a.seed,
        candidates: a.candidates,
    };
    let (si, sn) = shard.unwrap_or((0, 1));
    let units = experiment::unit_count(a.reps);
    let mine = (si..units).step_by(sn).count();
    let total: usize = (si..units)
        .step_by(sn)
        .map(|u| experiment::unit_plans(u).len())
        .sum();
    if shard.is_none() {
        std::fs::create_dir_all(&out).map_err(|e| Error::io(out.display(), e))?;
    }
    let mut outputs: Vec<(&str, PathBuf)> = Vec::new();
    if shard.is_none() {
        outputs.extend(report::files(&out).into_iter().map(|f| ("--out", f)));
    }
    if let Some(p) = &a.jsonl {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir.display(), e))?;
        }
        outputs.push(("--jsonl", p.clone()));
    }
    crate::cmd::output::check(
        &outputs
            .iter()
            .map(|(f, p)| (*f, p.as_path()))
            .collect::<Vec<_>>(),
    )?;
    let writer = match &a.jsonl {
        Some(p) => Some(jsonl::Writer::create(p, setup, (si, sn))?),
        None => None,
    };
    let threads = rayon::current_num_threads();
    note!(
        "ksurv bench paper: {} repetitions (seeds {}..={}), 12 methods x k = 1..4, w = {}, T = 3, {threads} threads{}",
        a.reps,
        a.seed,
        a.seed.wrapping_add(a.reps as u64 - 1),
        a.candidates,
        match shard {
            Some(_) => format!("; shard {si}/{sn}: {mine} of {units} units, {total} plans"),
            None => format!("; {units} units, {total} plans"),
        }
    );
    if mine == 0 {
        note!("  shard {si}/{sn} has no units ({units} in all): writing an empty file");
    }

    let start = Instant::now();
    let select = |u: usize| u % sn == si;
    let on_unit = |u: &Unit| writer.as_ref().map_or(Ok(()), |w| w.write(u));
    let done = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(total as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} plans  {elapsed_precise} (eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let t = experiment::run_units(&setup, &select, &|_, _| bar.inc(1), &on_unit);
        bar.finish_and_clear();
        t?
    } else {
        let step = total.div_ceil(10).max(1);
        experiment::run_units(
            &setup,
            &select,
            &|done, total| {
                if done % step == 0 || done == total {
                    note!(
                        "  {done}/{total} plans ({:.1} s)",
                        start.elapsed().as_secs_f64()
                    );
                }
            },
            &on_unit,
        )?
    };
    let wall = start.elapsed().as_secs_f64();
    if let Some(p) = &a.jsonl {
        note!(
            "wrote {} units to {} ({wall:.1} s)",
            done.len(),
            p.display()
        );
    }
    if shard.is_some() {
        return Ok(ExitCode::SUCCESS);
    }
    report::write(
        &out,
        &setup,
        &done,
        &format!("{threads} rayon threads, {wall:.1} s wall time in all"),
    )?;
    Ok(ExitCode::SUCCESS)
}
