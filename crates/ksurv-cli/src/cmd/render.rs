//! `ksurv render PROBLEM [PLAN]`: draws the map, obstacles, a sampled trap realisation, starts,
//! goals and (optionally) the paths of a plan or paths file.

use super::{common, output, pictures};
use clap::Args;
use ksurv::eval::report::{evaluate_report, EvalRequest};
use ksurv::eval::Method;
use ksurv::Error;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `ksurv render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Problem file (JSON).
    pub problem: PathBuf,
    /// Plan or paths file to draw (optional).
    pub plan: Option<PathBuf>,
    #[command(flatten)]
    pub pictures: pictures::PictureArgs,
    /// Overrides the problem's k (for the title).
    #[arg(long, short = 'k')]
    pub k: Option<usize>,
}

/// Runs `ksurv render`.
pub fn run(a: RenderArgs) -> anyhow::Result<ExitCode> {
    if a.pictures.svg.is_none() && a.pictures.png.is_none() && a.pictures.geojson.is_none() {
        return Err(Error::input("<flags>", "--svg/--png", "give at least one output file").into());
    }
    if a.k.is_some() && a.plan.is_none() {
        return Err(Error::input(
            "<flags>",
            "-k",
            "applies with a plan or paths file only (it sets the k of the title's Survive_k)",
        )
        .into());
    }
    let problem = common::load_problem(&a.problem, a.k)?;
    let (paths, report) = match &a.plan {
        Some(p) => {
            output::input("plan file", p);
            let paths = problem.read_paths(p)?;
            let exact = EvalRequest {
                method: Method::Exact,
                time_limit: None,
                give_up: None,
            };
            let report = evaluate_report(&problem, &paths, problem.k, &exact)?;
            (Some(paths), Some(report))
        }
        None => (None, None),
    };
    output::check(&a.pictures.outputs())?;
    pictures::write_all(&a.pictures, &problem, paths.as_deref(), report.as_ref())?;
    Ok(ExitCode::SUCCESS)
}
