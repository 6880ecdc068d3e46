//! The outputs of `bench paper --out` and `bench merge --out`, from the units of a whole run.

use crate::cmd::output::note;
use ksurv::experiment::{self, Setup, Summary, Trial, Unit};
use ksurv::Error;
use ksurv_render::{figure6_svg, render_svg, svg_to_png, Figure6, Panel, RenderOptions, Series};
use std::path::Path;

fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    crate::cmd::output::write(path, bytes)
}

/// The files [`write()`] writes into `out`.
pub fn files(out: &Path) -> Vec<std::path::PathBuf> {
    ["table1.md", "table1.csv", "figure6.svg", "figure6.png"]
        .iter()
        .map(|f| f.to_string())
        .chain([1, 2, 4].map(|k| format!("figure5-k{k}.png")))
        .map(|f| out.join(f))
        .collect()
}

/// Writes `table1.md`, `table1.csv`, `figure6.svg`, `figure6.png` and `figure5-k{1,2,4}.png`
/// into `out` (created if missing) from every unit of the run `setup`, and prints the table.
/// `timing` says how the units were run (threads and wall time, or the shards merged); it is
/// the only line of `table1.md`, besides the ms columns, that depends on how the run was split.
pub fn write(out: &Path, setup: &Setup, units: &[Unit], timing: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out.display(), e))?;
    crate::cmd::output::check(
        &files(out)
            .iter()
            .map(|f| ("--out", f.as_path()))
            .collect::<Vec<_>>(),
    )?;
    let trials: Vec<Trial> = units
        .iter()
        .flat_map(|u| u.trials.iter().cloned())
        .collect();
    let summaries = experiment::summarise(&trials);

    let header = format!(
        "# Paper reproduction (section VI, Table I and Figure 6)\n\n\
         `ksurv bench paper --reps {} --seed {}`{}: {} repetitions (environment and planner seed {} + r), n = 5, w = {}, T = 3, \
         fixed 5-disc traps with p = 0.004. \
         Rows marked **bold** are ksurv's default (penalty + first-n, joint local search); the others use the paper's \
         one-path-at-a-time local search.\n\nTiming: {timing}.\n",
        setup.reps,
        setup.seed,
        if setup.candidates == 100 { String::new() } else { format!(" (--candidates {})", setup.candidates) },
        setup.reps,
        setup.seed,
        setup.candidates
    );
    write_file(
        &out.join("table1.md"),
        super::table::table_md(&summaries, &header).as_bytes(),
    )?;
    write_file(
        &out.join("table1.csv"),
        super::table::table_csv(&summaries).as_bytes(),
    )?;

    let fig = figure6(&summaries, setup.reps);
    let svg = figure6_svg(&fig).map_err(|e| anyhow::anyhow!("drawing figure 6: {e}"))?;
    write_file(&out.join("figure6.svg"), svg.as_bytes())?;
    let png = svg_to_png(&svg).map_err(|e| anyhow::anyhow!("rendering figure 6: {e}"))?;
    write_file(&out.join("figure6.png"), &png)?;

    for k in [1usize, 2, 4] {
        figure5(out, &trials, setup.seed, k)?;
    }
    note!(
        "wrote table1.md, table1.csv, figure6.svg, figure6.png, figure5-k{{1,2,4}}.png to {}",
        out.display()
    );
    crate::cmd::output::stdout(&super::table::table_md(&summaries, ""))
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
    write_file(&out.join(format!("figure5-k{k}.png")), &png)
}
