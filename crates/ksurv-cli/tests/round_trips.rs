//! Anything ksurv writes, ksurv reads: a plan file goes back into `eval` and `render`, whatever
//! its size, and the shards of `bench paper` go back into `bench merge` whatever their size.
//!
//! The small cases run in CI. The large ones are ignored (a release build runs them in a few
//! seconds to a minute each: `cargo test --release -p ksurv-cli --test round_trips --
//! --include-ignored --nocapture`): the 10 000-robot plan of the demo (72 MB, over the 64 MiB
//! JSON limit) read back by `eval`, and a shard file of 94 MB (over 64 MiB, each line under it)
//! merged.

mod support;

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use support::{ksurv, root};

/// A temporary folder, removed when dropped (also when a test panics).
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        let d = std::env::temp_dir().join(format!("ksurv-trip-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).display().to_string()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `ksurv args`, which must succeed.
fn ok(args: &[&str]) -> Output {
    let out = ksurv(args);
    assert!(
        out.status.success(),
        "ksurv {args:?}: {:?} {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn json(path: &str) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// `plan --out` then `eval` of the plan file (`--robots N` in `extra` sets the team of both):
/// the same paths, so the same figures.
fn plan_and_eval(d: &TempDir, extra: &[&str]) -> (serde_json::Value, serde_json::Value) {
    let (plan, back) = (d.path("plan.json"), d.path("back.json"));
    let mut problem = root().join("docs/demo-problem.json").display().to_string();
    let mut args = vec!["plan", "docs/demo-problem.json", "--out", &plan];
    args.extend_from_slice(extra);
    ok(&args);
    if let Some(i) = extra.iter().position(|a| *a == "--robots") {
        // `eval` takes the team from the problem: write the planned one.
        let mut p = json(&problem);
        p["robots"]["count"] = extra[i + 1].parse::<u64>().unwrap().into();
        problem = d.path("problem.json");
        std::fs::write(&problem, p.to_string()).unwrap();
    }
    ok(&["eval", &problem, &plan, "--out", &back]);
    (json(&plan), json(&back))
}

fn same_paths(a: &serde_json::Value, b: &serde_json::Value) {
    assert_eq!(a["paths"], b["paths"]);
    assert_eq!(a["survivability"], b["survivability"]);
    assert_eq!(a["distribution"], b["distribution"]);
}

#[test]
fn a_plan_reads_back_into_eval_and_render() {
    let d = TempDir::new("demo");
    let (plan, back) = plan_and_eval(&d, &[]);
    same_paths(&plan, &back);
    ok(&[
        "render",
        "docs/demo-problem.json",
        &d.path("plan.json"),
        "--svg",
        &d.path("plan.svg"),
    ]);
    let svg = std::fs::read_to_string(d.path("plan.svg")).unwrap();
    assert_eq!(svg.matches("class=\"route\"").count(), 5);
}

/// A plan piped into `eval` (`/dev/stdin`) streams through the reader's buffer; a file of the
/// same plan is read whole. Both give the same report.
#[test]
fn a_piped_plan_streams_to_the_same_report() {
    use std::io::Write;
    let plan = std::fs::read(root().join("docs/demo-k1.json")).unwrap();
    let from_file = ok(&["eval", "docs/demo-problem.json", "docs/demo-k1.json"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(["eval", "docs/demo-problem.json", "/dev/stdin"])
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(&plan));
    let piped = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(
        piped.status.success(),
        "{}",
        String::from_utf8_lossy(&piped.stderr)
    );
    assert_eq!(piped.stdout, from_file.stdout);
}

/// The 10 000-robot plan of the demo is about 72 MB, over the 64 MiB JSON limit of problem
/// files: `eval` reads it back (only its vertex ids are kept).
#[test]
#[ignore = "large: a 72 MB plan (release build: about 20 s)"]
fn a_plan_over_64_mib_reads_back() {
    let d = TempDir::new("team");
    let (plan, back) = plan_and_eval(&d, &["--robots", "10000", "--time-limit", "5"]);
    let size = std::fs::metadata(d.path("plan.json")).unwrap().len();
    assert!(size > 1 << 26, "the plan is {size} bytes");
    same_paths(&plan, &back);
}

/// A shard file past 64 MiB (here its lines padded with JSON whitespace to 30 MiB each) is
/// merged: lines are read one at a time, each at most 64 MiB.
#[test]
#[ignore = "large: a 94 MB shard (release build: about 15 s)"]
fn a_shard_over_64_mib_reads_back() {
    let d = TempDir::new("shard");
    let shard = d.path("s.jsonl");
    ok(&[
        "bench", "paper", "--reps", "1", "--shard", "0/1", "--jsonl", &shard,
    ]);
    ok(&["bench", "merge", &shard, "--out", &d.path("small")]);
    let text = std::fs::read_to_string(&shard).unwrap();
    let padded: Vec<String> = text
        .lines()
        .map(|l| {
            format!(
                "{}{}}}",
                &l[..l.len() - 1],
                " ".repeat((30 << 20) - l.len())
            )
        })
        .collect();
    let big = d.path("big.jsonl");
    std::fs::write(&big, padded.join("\n") + "\n").unwrap();
    assert!(std::fs::metadata(&big).unwrap().len() > 1 << 26);
    ok(&["bench", "merge", &big, "--out", &d.path("big")]);
    for f in ["table1.csv", "table1.md"] {
        assert_eq!(
            std::fs::read(d.0.join("small").join(f)).unwrap(),
            std::fs::read(d.0.join("big").join(f)).unwrap(),
            "{f}"
        );
    }
}
