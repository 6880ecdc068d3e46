//! Determinism of the built `ksurv` binary: the same inputs and seed give
//! byte-identical output across runs and across thread counts (`RAYON_NUM_THREADS` 1 and 2),
//! for `ksurv plan` (heuristic and exact), `ksurv eval --method monte-carlo`, and the `--svg` /
//! `--png` pictures.
//!
//! The one exception is each phase's `ms` value in a plan: those are wall-clock timings and
//! differ between any two runs. They are removed before comparing, and nothing else is.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The maps shipped in the repository's `data/` folder.
fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-det-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Runs `ksurv args` with `RAYON_NUM_THREADS = threads` and returns stdout; fails on a
/// non-zero exit.
fn run(args: &[&str], threads: usize) -> Vec<u8> {
    let out = Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .expect("run ksurv");
    assert!(
        out.status.success(),
        "ksurv {args:?} (threads {threads}) failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Removes every phase's `ms` (wall-clock time) from a plan, keeping everything else.
fn without_timings(stdout: &[u8]) -> Value {
    let mut v: Value = serde_json::from_slice(stdout).expect("plan JSON");
    let phases = v["phases"].as_array_mut().expect("a plan has phases");
    assert!(!phases.is_empty());
    for p in phases {
        let o = p.as_object_mut().unwrap();
        assert!(o.remove("ms").is_some(), "phase without ms: {o:?}");
    }
    v
}

/// A small problem: 3 robots on the 32x32 maze, disc traps.
fn maze_problem(dir: &Path) -> String {
    let map = data().join("movingai/maze-32-32-2.map");
    let text = format!(
        r#"{{"map": {{"movingai": {:?}}}, "traps": {{"model": "disc", "radius": 2, "p": 0.01}},
            "robots": {{"count": 3, "start": [1, 1], "goal": [29, 29]}}, "k": 2}}"#,
        map.display().to_string()
    );
    let p = dir.join("maze.json");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// Runs twice with one thread and once with two; all three outputs must agree after `norm`.
fn same_everywhere<T: PartialEq + std::fmt::Debug>(args: &[&str], norm: impl Fn(&[u8]) -> T) -> T {
    let a = norm(&run(args, 1));
    let b = norm(&run(args, 1));
    let c = norm(&run(args, 2));
    assert_eq!(a, b, "ksurv {args:?}: two runs differ");
    assert_eq!(a, c, "ksurv {args:?}: 1 and 2 threads differ");
    a
}

#[test]
fn heuristic_plan_is_deterministic() {
    let dir = temp_dir("plan");
    let problem = maze_problem(&dir);
    for generate in ["penalty", "random-tree", "k-shortest"] {
        let plan = same_everywhere(
            &[
                "plan",
                &problem,
                "--candidates",
                "20",
                "--generate",
                generate,
                "--select",
                "remote-clique",
                "--seed",
                "7",
            ],
            without_timings,
        );
        assert_eq!(plan["n"], 3, "{generate}");
    }
}

#[test]
fn exact_plan_is_deterministic() {
    let dir = temp_dir("exact");
    let text = r#"{"map": {"grid": ["....", ".@@.", "...."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
                   "robots": {"count": 2, "start": [0, 1], "goal": [3, 1]}, "k": 1}"#;
    let problem = dir.join("small.json");
    std::fs::write(&problem, text).unwrap();
    let problem = problem.display().to_string();
    let plan = same_everywhere(
        &["plan", &problem, "--method", "exact", "--candidates", "20"],
        without_timings,
    );
    assert_eq!(plan["optimal"], true);
}

#[test]
fn monte_carlo_eval_is_byte_identical() {
    let dir = temp_dir("mc");
    let problem = maze_problem(&dir);
    // The plan's paths, as a paths file (a plan file is accepted as one).
    let plan = dir.join("plan.json");
    std::fs::write(&plan, run(&["plan", &problem, "--candidates", "20"], 1)).unwrap();
    let plan = plan.display().to_string();
    let args = [
        "eval",
        &problem,
        &plan,
        "--method",
        "monte-carlo",
        "--samples",
        "20000",
        "--seed",
        "3",
    ];
    let out = same_everywhere(&args, |b| b.to_vec());
    let v: Value = serde_json::from_slice(&out).unwrap();
    assert!(v["confidence_interval"].is_array());
    // A different seed gives a different estimate: the seed is really used.
    let mut other = args;
    other[8] = "4";
    assert_ne!(
        run(&other, 1),
        out,
        "seeds 3 and 4 gave the same Monte Carlo output"
    );
}

#[test]
fn pictures_are_byte_identical() {
    let dir = temp_dir("png");
    let problem = maze_problem(&dir);
    let mut files: Vec<Vec<Vec<u8>>> = Vec::new();
    for (i, threads) in [1, 1, 2].into_iter().enumerate() {
        let png = dir.join(format!("plan{i}.png")).display().to_string();
        let svg = dir.join(format!("plan{i}.svg")).display().to_string();
        run(
            &[
                "plan",
                &problem,
                "--candidates",
                "20",
                "--png",
                &png,
                "--svg",
                &svg,
            ],
            threads,
        );
        let (p, s) = (std::fs::read(&png).unwrap(), std::fs::read(&svg).unwrap());
        assert!(p.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
        files.push(vec![p, s]);
    }
    assert!(files[0] == files[1], "two runs wrote different pictures");
    assert!(
        files[0] == files[2],
        "1 and 2 threads wrote different pictures"
    );
}
