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
    /// Place defences (hazards) that minimise the team's best Survive_k.
    Defend(Box<cmd::defend::DefendArgs>),
    /// Plan in the browser: a local page and JSON API (opens with PROBLEM or the demo).
    Serve(cmd::serve::ServeArgs),
}

fn run() -> anyhow::Result<ExitCode> {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                // `ksurv` or `ksurv bench` alone: the help, but no command ran.
                let _ = e.print();
                return Ok(ExitCode::from(2));
            }
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                // Help on a closed stdout (`ksurv --help | head -1`) is still a success.
                let _ = e.print();
                return Ok(ExitCode::SUCCESS);
            }
            // One line, as for every other invalid input: clap's first line already starts with
            // `error:`; usage and hints are dropped (`--help` shows them).
            // A first line ending in `:` ("the following required arguments were not
            // provided:") continues on the indented lines below it: they join it.
            let text = e.render().to_string();
            let mut lines = text.lines();
            let mut first = lines
                .next()
                .unwrap_or("error: invalid arguments")
                .to_string();
            if first.ends_with(':') {
                let more: Vec<&str> = lines
                    .take_while(|l| l.starts_with("  "))
                    .map(str::trim)
                    .collect();
                first = format!("{first} {}", more.join(", "));
            }
            cmd::output::stderr(&if first.starts_with("error:") {
                first
            } else {
                format!("error: {first}")
            });
            return Ok(ExitCode::from(2));
        }
    };
    let name = |p: &std::path::Path| p.display().to_string();
    match cli.command {
        Command::Eval(a) => {
            let file = name(&a.paths);
            limits(cmd::eval::run(a), &file, "paths")
        }
        Command::Plan(a) => {
            let file = a.problem.as_deref().map_or("<flags>".into(), name);
            limits(cmd::plan::run(*a), &file, "robots")
        }
        Command::Render(a) => {
            let file = a
                .plan
                .as_deref()
                .unwrap_or(&a.problem)
                .display()
                .to_string();
            limits(cmd::render::run(a), &file, "paths")
        }
        Command::Demo(a) => cmd::demo::run(a),
        Command::Serve(a) => cmd::serve::run(a),
        Command::Defend(a) => cmd::defend::run(*a),
        Command::Bench(a) => cmd::bench::run(a),
    }
}

/// A limit error (`ksurv::Error::Limit`, which carries only its message) as an input error of
/// `file` and `field`, so that its line names them like every other.
fn limits(r: anyhow::Result<ExitCode>, file: &str, field: &str) -> anyhow::Result<ExitCode> {
    r.map_err(|e| match e.downcast_ref::<ksurv::Error>() {
        Some(ksurv::Error::Limit(m)) => ksurv::Error::input(file, field, m).into(),
        _ => e,
    })
}

/// The library's words for a method, and the CLI flag that selects it.
const HINTS: [(&str, &str); 3] = [
    ("use the monte-carlo method", "use --method monte-carlo"),
    ("use the exact method", "use --method exact"),
    (
        "plan it with the heuristic",
        "plan it without --method exact",
    ),
];

fn main() -> ExitCode {
    // SIGINT, SIGTERM, SIGHUP: clear the progress spinner's line, remove the temporary files of
    // writes in progress (the file being replaced stays as it was), then exit with 130. If the
    // handler cannot be installed, the signals keep their default action and the next write
    // sweeps what they leave.
    let _ = ctrlc::set_handler(|| {
        cmd::progress::clear_all();
        cmd::output::remove_temporaries();
        std::process::exit(130);
    });
    match run() {
        Ok(code) => code,
        Err(e) => {
            let input = e
                .chain()
                .any(|c| c.downcast_ref::<ksurv::Error>().is_some());
            // Join the chain, skipping causes that a message already quotes (ksurv's I/O errors
            // show their source).
            let mut msg = String::new();
            for c in e.chain() {
                let part = c.to_string();
                if !msg.contains(&part) {
                    if !msg.is_empty() {
                        msg.push_str(": ");
                    }
                    msg.push_str(&part);
                }
            }
            // ksurv's own errors are escaped where they are made; this also covers the others
            // (clap's, the OS's), so that no error line can drive a terminal.
            // The library names its methods in words; the CLI's hints name the flags, here
            // and nowhere else.
            let msg = HINTS
                .iter()
                .fold(msg, |m, (words, flag)| m.replace(words, flag));
            let line: String = msg
                .replace('\n', " ")
                .chars()
                .map(|c| {
                    if c.is_control() {
                        c.escape_unicode().to_string()
                    } else {
                        c.to_string()
                    }
                })
                .collect();
            cmd::output::stderr(&format!("error: {line}"));
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}
