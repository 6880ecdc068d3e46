//! `ksurv bench paper`: the paper's experiment (section VI, SPEC section 5) in one command.
//!
//! Runs [`ksurv::experiment`] (12 method rows × k = 1..4 × the repetitions, in parallel with
//! rayon; `RAYON_NUM_THREADS` sets the thread count and never changes a `Survive_k`) and writes
//! into `--out`: `table1.md`, `table1.csv`, `figure6.svg`, `figure6.png` and
//! `figure5-k{1,2,4}.png` (ksurv's default plan on repetition 0's environment).

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use ksurv::experiment::{self, Setup, Summary, Trial};
use ksurv::Error;
use ksurv_render::{figure6_svg, render_svg, svg_to_png, Figure6, Panel, RenderOptions, Series};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Which benchmark.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// The paper's section VI: Table I and Figure 6, plus ksurv's default planner.
    Paper,
}

/// Arguments of `ksurv bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Which benchmark.
    #[arg(value_enum)]
    pub which: Which,
    /// Repetitions (random environments) to average.
    #[arg(long, default_value_t = 10)]
    pub reps: usize,
    /// Output directory (created if missing).
    #[arg(long, default_value = "paper-bench")]
    pub out: PathBuf,
    /// Base seed: repetition r uses environment and planner seed S + r.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Candidates w (the paper: 100); smaller values only make quick checks faster.
    #[arg(long, default_value_t = 100, hide = true)]
    pub candidates: usize,
}

fn write(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    std::fs::write(path, bytes).map_err(|e| Error::io(path.display(), e))?;
    Ok(())
}

/// Runs `ksurv bench`.
pub fn run(a: BenchArgs) -> anyhow::Result<ExitCode> {
    let Which::Paper = a.which;
    if a.reps == 0 || a.reps > 10_000 {
        return Err(Error::input(
            "<flags>",
            "--reps",
            format!("must be in 1..=10000, got {}", a.reps),
        )
        .into());
    }
    if a.candidates == 0 || a.candidates > 10_000 {
        return Err(Error::input(
            "<flags>",
            "--candidates",
            format!("must be in 1..=10000, got {}", a.candidates),
        )
        .into());
    }
    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(a.out.display(), e))?;
    let setup = Setup {
        reps: a.reps,
        seed: a.seed,
        candidates: a.candidates,
    };
    let threads = rayon::current_num_threads();
    let total = a.reps * experiment::rows().len() * experiment::KS.len();
    eprintln!(
        "ksurv bench paper: {} repetitions (seeds {}..={}), 12 methods x k = 1..4 = {total} plans, w = {}, T = 3, {threads} threads",
        a.reps,
        a.seed,
        a.seed.wrapping_add(a.reps as u64 - 1),
        a.candidates
    );

    let start = Instant::now();
    let trials = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(total as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} plans  {elapsed_precise} (eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let t = experiment::run(&setup, &|_, _| bar.inc(1));
        bar.finish_and_clear();
        t?
    } else {
        let step = total.div_ceil(10).max(1);
        experiment::run(&setup, &|done, total| {
            if done % step == 0 || done == total {
                eprintln!(
                    "  {done}/{total} plans ({:.1} s)",
                    start.elapsed().as_secs_f64()
                );
            }
        })?
    };
    let wall = start.elapsed().as_secs_f64();
    let summaries = experiment::summarise(&trials);

    let header = format!(
        "# Paper reproduction (section VI, Table I and Figure 6)\n\n\
         `ksurv bench paper --reps {} --seed {}`{}: {} repetitions (environment and planner seed {} + r), n = 5, w = {}, T = 3, \
         fixed 5-disc traps with p = 0.004; {threads} rayon threads, {wall:.1} s wall time in all. \
         Rows marked **bold** are ksurv's default (penalty + first-n, joint local search); the others use the paper's \
         one-path-at-a-time local search.\n",
        a.reps,
        a.seed,
        if a.candidates == 100 { String::new() } else { format!(" (--candidates {})", a.candidates) },
        a.reps,
        a.seed,
        a.candidates
    );
    write(
        &a.out.join("table1.md"),
        experiment::table_md(&summaries, &header).as_bytes(),
    )?;
    write(
        &a.out.join("table1.csv"),
        experiment::table_csv(&summaries).as_bytes(),
    )?;

    let fig = figure6(&summaries, a.reps);
    let svg = figure6_svg(&fig).map_err(|e| anyhow::anyhow!("drawing figure 6: {e}"))?;
    write(&a.out.join("figure6.svg"), svg.as_bytes())?;
    let png = svg_to_png(&svg).map_err(|e| anyhow::anyhow!("rendering figure 6: {e}"))?;
    write(&a.out.join("figure6.png"), &png)?;

    for k in [1usize, 2, 4] {
        figure5(&a.out, &trials, a.seed, k)?;
    }
    eprintln!("wrote table1.md, table1.csv, figure6.svg, figure6.png, figure5-k{{1,2,4}}.png to {} ({wall:.1} s)", a.out.display());
    print!("{}", experiment::table_md(&summaries, ""));
    Ok(ExitCode::SUCCESS)
}

/// Figure 6 data: one panel per k, one series per row (ours in its own group).
fn figure6(summaries: &[Summary], reps: usize) -> Figure6 {
    let rows = experiment::rows();
    let panels = experiment::KS
        .iter()
        .map(|&k| Panel {
            k,
            series: summaries
                .iter()
                .filter(|x| x.k == k)
                .map(|x| {
                    let r = rows[x.row];
                    Series {
                        name: r.name(),
                        group: if r.ours {
                            "ksurv default".into()
                        } else {
                            r.selector.name().into()
                        },
                        dashed: matches!(
                            r.generator,
                            ksurv::plan::generate::Generator::Penalty { .. }
                        ),
                        values: x.survive,
                    }
                })
                .collect(),
        })
        .collect();
    Figure6 {
        title: Some(format!(
            "Mean Survive_k after each phase, {reps} repetitions (n = 5, w = 100, T = 3)"
        )),
        panels,
    }
}

/// `figure5-k{k}.png`: ksurv's default plan for repetition 0.
fn figure5(out: &Path, trials: &[Trial], seed: u64, k: usize) -> anyhow::Result<()> {
    let ours = experiment::rows()
        .iter()
        .position(|r| r.ours)
        .expect("ours");
    let t = trials
        .iter()
        .find(|t| t.rep == 0 && t.row == ours && t.k == k)
        .ok_or_else(|| anyhow::anyhow!("no default plan for k = {k}"))?;
    let problem = ksurv::paper::environment(seed, experiment::N, k);
    let mut routes: Vec<&Vec<u32>> = t.paths.iter().collect();
    routes.sort();
    routes.dedup();
    let opts = RenderOptions {
        traps_seed: Some(1),
        title: Some(format!(
            "Figure 5, ksurv default, seed {seed} ({} distinct routes)",
            routes.len()
        )),
        survivability: Some(t.survive[2]),
        k: Some(k),
        ..Default::default()
    };
    let svg = render_svg(&problem, Some(&t.paths), &opts);
    let png = svg_to_png(&svg).map_err(|e| anyhow::anyhow!("rendering figure 5: {e}"))?;
    write(&out.join(format!("figure5-k{k}.png")), &png)
}
