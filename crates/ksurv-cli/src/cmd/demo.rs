//! `ksurv demo`: the main job with no files needed. Plans 5 robots on the paper's environment
//! (seed 1) for k = 1 and k = 2 and writes `demo-problem.json` and `demo-k{1,2}.{json,svg,png}`.

use super::output::{self, say};
use super::{common, pictures, plan};
use clap::Args;
use ksurv::plan::heuristic::HeuristicOptions;
use ksurv::Error;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `ksurv demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "ksurv-demo")]
    pub out: PathBuf,
}

/// Runs `ksurv demo`.
pub fn run(a: DemoArgs) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(a.out.display(), e))?;
    let files: Vec<PathBuf> = std::iter::once("demo-problem.json".to_string())
        .chain((1..=2).flat_map(|k| ["json", "svg", "png"].map(|e| format!("demo-k{k}.{e}"))))
        .map(|f| a.out.join(f))
        .collect();
    output::check(
        &files
            .iter()
            .map(|f| ("--out", f.as_path()))
            .collect::<Vec<_>>(),
    )?;
    say!("ksurv demo: 5 robots cross the paper's 50x50 environment (seed 1, 80 obstacles, 5-disc traps, p = 0.004)")?;
    let problem_file = a.out.join("demo-problem.json");
    let problem_json = serde_json::json!({
        "map": {"grid": ksurv::paper::rows(1)},
        "traps": {"model": "disc", "radius": ksurv::paper::RADIUS, "p": ksurv::paper::P},
        "robots": {"count": 5, "start": [0, 0], "goal": [49, 49]},
        "k": 1
    });
    let text = serde_json::to_string_pretty(&problem_json)? + "\n";
    output::write(&problem_file, text.as_bytes())?;
    say!(
        "problem file: {} (use it with ksurv plan / eval / render)",
        problem_file.display()
    )?;
    for k in [1usize, 2] {
        let problem = ksurv::paper::environment(1, 5, k);
        let opts = HeuristicOptions::default();
        let report = plan::plan_report(&problem, k, &opts, &ksurv::progress::Silent)?;
        let stem = a.out.join(format!("demo-k{k}"));
        let json = stem.with_extension("json");
        common::write_json(Some(&json), &report)?;
        let pics = pictures::PictureArgs {
            svg: Some(stem.with_extension("svg")),
            png: Some(stem.with_extension("png")),
            geojson: None,
            traps_seed: 1,
        };
        let paths: Vec<Vec<u32>> = report.paths.iter().map(|p| p.vertices.clone()).collect();
        pictures::write_all(&pics, &problem, Some(&paths), Some(&report))?;
        let mut routes: Vec<&Vec<u32>> = paths.iter().collect();
        routes.sort();
        routes.dedup();
        let total: f64 = report
            .phases
            .as_ref()
            .map_or(0.0, |ph| ph.iter().map(|p| p.ms).sum());
        say!(
            "k = {k}: Survive_{k} = {:.4}  ({} distinct routes, lengths {}; planned in {:.0} ms)  -> {}.{{json,svg,png}}",
            report.survivability,
            routes.len(),
            report.paths.iter().map(|p| format!("{:.0}", p.length)).collect::<Vec<_>>().join("/"),
            total,
            stem.display()
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
