//! The `ksurv` command-line tool: a thin layer over the `ksurv` library.
//!
//! `main` maps errors to exit codes: 2 with one `error:` line for invalid input (any
//! `ksurv::Error`), 1 for internal failures.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Plan paths for expendable robots that maximise k-survivability.
#[derive(Parser)]
#[command(name = "ksurv", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Compute the survivor distribution and Survive_k of given paths.
    Eval(cmd::eval::EvalArgs),
    /// Plan paths maximising Survive_k (heuristic, or --method exact).
    Plan(Box<cmd::plan::PlanArgs>),
    /// Draw a problem and optionally a plan as SVG/PNG.
    Render(cmd::render::RenderArgs),
    /// Reproduce the paper's experiment (section VI): `ksurv bench paper`.
    Bench(cmd::bench::BenchArgs),
    /// The main job with no files: plan 5 robots on the paper's environment for k = 1 and 2.
    Demo(cmd::demo::DemoArgs),
}

fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Eval(a) => cmd::eval::run(a),
        Command::Plan(a) => cmd::plan::run(*a),
        Command::Render(a) => cmd::render::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Bench(a) => cmd::bench::run(a),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(e) => {
            let input = e
                .chain()
                .any(|c| c.downcast_ref::<ksurv::Error>().is_some());
            let msg = e.chain().map(|c| c.to_string()).collect::<Vec<_>>();
            eprintln!("error: {}", msg.join(": ").replace('\n', " "));
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}
