//! End-to-end tests of the built `ksurv` binary: `ksurv eval` on the test vectors in
//! `data/vectors`, the documented error behaviour (exit 2, one `error:` line naming the file), and reproducible
//! Monte Carlo output.

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository's `data/` folder (maps and test vectors).
fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

/// A fresh, empty temporary directory for one test.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn ksurv(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ksurv"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("run ksurv")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p.display().to_string()
}

fn eval_ok(args: &[&str]) -> Value {
    let out = ksurv(args, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "ksurv {args:?} failed ({:?}): {stderr}",
        out.status
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("ksurv {args:?}: stdout is not JSON ({e})"))
}

#[test]
fn eval_matches_the_test_vectors() {
    let dir = temp_dir("vectors");
    let mut files: Vec<PathBuf> = std::fs::read_dir(data().join("vectors/eval"))
        .expect("data/vectors/eval")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 30,
        "expected the test vectors, found {}",
        files.len()
    );
    let mut worst = 0.0f64;
    for f in &files {
        let case: Value = serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        let problem = write(&dir, "problem.json", &case["problem"].to_string());
        let paths = write(&dir, "paths.json", &case["paths"].to_string());
        let want = &case["expected"];
        let n = want["n"].as_u64().unwrap() as usize;
        let mut methods = vec!["exact"];
        if n <= 5 {
            methods.push("inclusion-exclusion");
        }
        for method in methods {
            let got = eval_ok(&["eval", &problem, &paths, "--method", method]);
            let label = format!("{} --method {method}", f.display());
            assert_eq!(got["k"], want["k"], "{label}");
            assert_eq!(got["n"], want["n"], "{label}");
            assert_eq!(got["optimal"], json!(false), "{label}");
            assert!(
                got.get("method").is_none() && got.get("phases").is_none(),
                "{label}: eval prints no method or phases"
            );
            let (d, wd) = (
                got["distribution"].as_array().unwrap(),
                want["distribution"].as_array().unwrap(),
            );
            assert_eq!(d.len(), wd.len(), "{label}");
            for (a, b) in d.iter().zip(wd) {
                let e = (a.as_f64().unwrap() - b.as_f64().unwrap()).abs();
                worst = worst.max(e);
                assert!(e <= 1e-9, "{label}: distribution {d:?}, want {wd:?}");
            }
            let e = (got["survivability"].as_f64().unwrap()
                - want["survivability"].as_f64().unwrap())
            .abs();
            worst = worst.max(e);
            assert!(
                e <= 1e-9,
                "{label}: survivability {}, want {}",
                got["survivability"],
                want["survivability"]
            );
            let reported = got["paths"].as_array().unwrap();
            assert_eq!(reported.len(), n, "{label}");
            for (i, p) in reported.iter().enumerate() {
                assert_eq!(p["robot"], json!(i), "{label}");
                let s = p["survival"].as_f64().unwrap();
                assert!((0.0..=1.0).contains(&s), "{label}: survival {s}");
                assert_eq!(
                    p["vertices"].as_array().unwrap().len(),
                    p["coords"].as_array().unwrap().len(),
                    "{label}"
                );
            }
        }
    }
    println!("{} vectors, worst error {worst:e}", files.len());
    std::fs::remove_dir_all(&dir).ok();
}

/// A valid 3x3 problem: free ring around a blocked centre, two robots from [0,0] to [2,2].
fn good_problem() -> Value {
    json!({
        "map": {"grid": ["...", ".@.", "..."]},
        "traps": {"model": "disc", "radius": 1, "p": 0.1},
        "robots": {"count": 2, "start": [0, 0], "goal": [2, 2]},
        "k": 1
    })
}

fn good_paths() -> Value {
    json!({"paths": [[[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]], [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2]]]})
}

/// Runs `args` and checks the documented invalid-input behaviour: exit status 2, nothing on stdout,
/// exactly one stderr line, starting with `error:`, containing every string of `needles`.
fn expect_input_error(case: &str, args: &[&str], needles: &[&str]) {
    let out = ksurv(args, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{case}: exit status {:?}, stderr: {stderr}",
        out.status
    );
    assert!(
        out.stdout.is_empty(),
        "{case}: stdout should be empty, got {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{case}: want exactly one stderr line, got {stderr:?}"
    );
    assert!(stderr.ends_with('\n'), "{case}: {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{case}: {stderr:?}");
    for n in needles {
        assert!(
            lines[0].contains(n),
            "{case}: {:?} does not mention {n:?}",
            lines[0]
        );
    }
}

/// Writes `problem` (as given, which may be invalid JSON) and `paths` and expects an error.
fn bad_problem(dir: &Path, case: &str, problem: &str, needles: &[&str]) {
    let p = write(dir, &format!("{case}.json"), problem);
    let q = write(dir, "paths.json", &good_paths().to_string());
    let mut all = vec![p.as_str()];
    all.extend_from_slice(needles);
    expect_input_error(case, &["eval", &p, &q], &all);
}

fn with(mut v: Value, pointer: &str, new: Value) -> String {
    *v.pointer_mut(pointer)
        .unwrap_or_else(|| panic!("no {pointer}")) = new;
    v.to_string()
}

#[test]
fn the_good_problem_is_accepted() {
    // The error cases below are each one change away from this problem.
    let dir = temp_dir("good");
    let p = write(&dir, "p.json", &good_problem().to_string());
    let q = write(&dir, "q.json", &good_paths().to_string());
    let got = eval_ok(&["eval", &p, &q]);
    assert_eq!(got["n"], json!(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn invalid_problems_exit_2_with_one_error_line() {
    let dir = temp_dir("bad-problem");
    let g = good_problem();
    let mut extra = g.clone();
    extra["colour"] = json!("red");
    bad_problem(
        &dir,
        "unknown-field",
        &extra.to_string(),
        &["colour", "unknown field"],
    );
    let mut nested = g.clone();
    nested["traps"]["radius_m"] = json!(1);
    bad_problem(
        &dir,
        "unknown-nested-field",
        &nested.to_string(),
        &["traps.radius_m", "unknown field"],
    );
    bad_problem(
        &dir,
        "probability",
        &with(g.clone(), "/traps/p", json!(1.5)),
        &["traps.p", "1.5", "[0, 1]"],
    );
    let shapes = json!({"model": "variable", "traps": [
        {"shapes": [{"vertices": [0], "p": 0.25}]},
        {"shapes": [{"vertices": [0], "p": 0.6}, {"vertices": [[1, 0]], "p": 0.5}]}]});
    bad_problem(
        &dir,
        "shapes-over-1",
        &with(g.clone(), "/traps", shapes),
        &["traps.traps[1].shapes", "over 1"],
    );
    bad_problem(
        &dir,
        "k-0",
        &with(g.clone(), "/k", json!(0)),
        &["k", "k = 0", "1..2"],
    );
    bad_problem(
        &dir,
        "k-over-n",
        &with(g.clone(), "/k", json!(3)),
        &["k", "k = 3", "1..2"],
    );
    bad_problem(
        &dir,
        "start-blocked",
        &with(g.clone(), "/robots/start", json!([1, 1])),
        &["robots.start", "blocked"],
    );
    let robots = json!([{"start": [0, 0], "goal": [2, 2]}, {"start": [1, 1], "goal": [2, 2]}]);
    bad_problem(
        &dir,
        "start-blocked-list",
        &with(g.clone(), "/robots", robots),
        &["robots[1].start", "blocked"],
    );
    let split = with(
        with(g.clone(), "/map/grid", json!([".@.", ".@.", ".@."]))
            .parse()
            .unwrap(),
        "/robots/goal",
        json!([2, 2]),
    );
    bad_problem(
        &dir,
        "unreachable-goal",
        &split,
        &["robots[0].goal", "unreachable"],
    );
    bad_problem(
        &dir,
        "invalid-json",
        r#"{"map": {"grid": ["..."]}, "k": "#,
        &["line 1"],
    );
    bad_problem(
        &dir,
        "not-an-object",
        "[1, 2, 3]",
        &["must be a JSON object"],
    );
    let missing = dir.join("no-such-problem.json").display().to_string();
    let q = write(&dir, "paths.json", &good_paths().to_string());
    expect_input_error("missing-problem", &["eval", &missing, &q], &[&missing]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn k_flag_is_checked() {
    let dir = temp_dir("k-flag");
    let p = write(&dir, "p.json", &good_problem().to_string());
    let q = write(&dir, "q.json", &good_paths().to_string());
    expect_input_error("--k 0", &["eval", &p, &q, "--k", "0"], &["--k", "k = 0"]);
    expect_input_error("--k 3", &["eval", &p, &q, "--k", "3"], &["--k", "k = 3"]);
    assert_eq!(eval_ok(&["eval", &p, &q, "--k", "2"])["k"], json!(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn invalid_paths_exit_2_naming_the_paths_file() {
    let dir = temp_dir("bad-paths");
    let p = write(&dir, "problem.json", &good_problem().to_string());
    let check = |case: &str, text: &str, needles: &[&str]| {
        let q = write(&dir, &format!("{case}.json"), text);
        let mut all = vec![q.as_str()];
        all.extend_from_slice(needles);
        expect_input_error(case, &["eval", &p, &q], &all);
    };
    let jump = json!({"paths": [[[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]], [[0, 0], [0, 1], [1, 2], [2, 2]]]});
    check(
        "non-adjacent",
        &jump.to_string(),
        &["paths[1]", "not adjacent"],
    );
    let one = json!({"paths": [[[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]]]});
    check(
        "count-mismatch",
        &one.to_string(),
        &["paths", "1 paths", "2 robots"],
    );
    let three = json!({"paths": [[0, 1, 2, 4, 7], [0, 1, 2, 4, 7], [0, 1, 2, 4, 7]]});
    check(
        "count-mismatch-3",
        &three.to_string(),
        &["paths", "3 paths", "2 robots"],
    );
    check(
        "invalid-json",
        r#"{"paths": [[0, 1, 2, 4, 7], [0, 3, 5, 6, 7]"#,
        &["line 1"],
    );
    check(
        "unknown-field",
        r#"{"paths": [], "extra": 1}"#,
        &["extra", "unknown field"],
    );
    check(
        "wrong-goal",
        r#"{"paths": [[0, 1, 2, 4, 7], [0, 3, 5, 6]]}"#,
        &["paths[1]", "goal"],
    );
    let missing = dir.join("no-such-paths.json").display().to_string();
    expect_input_error("missing-paths", &["eval", &p, &missing], &[&missing]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn invalid_movingai_maps_exit_2_naming_the_map_file() {
    let dir = temp_dir("bad-map");
    let check = |case: &str, map: &str, needles: &[&str]| {
        let m = write(&dir, &format!("{case}.map"), map);
        let problem = json!({
            "map": {"movingai": format!("{case}.map")},
            "traps": {"model": "disc", "radius": 1, "p": 0.1},
            "robots": [{"start": 0, "goal": 1}],
            "k": 1
        });
        let p = write(&dir, &format!("{case}.json"), &problem.to_string());
        let q = write(&dir, "paths.json", r#"{"paths": [[0, 1]]}"#);
        let mut all = vec![m.as_str()];
        all.extend_from_slice(needles);
        let start = std::time::Instant::now();
        expect_input_error(case, &["eval", &p, &q], &all);
        assert!(
            start.elapsed().as_secs() < 10,
            "{case}: refusing took {:?}",
            start.elapsed()
        );
    };
    // The good file first, so that each failure below is the header's fault.
    let m = write(
        &dir,
        "good.map",
        "type octile\nheight 2\nwidth 3\nmap\n...\n...\n",
    );
    let problem = json!({"map": {"movingai": "good.map"}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
        "robots": [{"start": 0, "goal": 1}], "k": 1});
    let p = write(&dir, "good.json", &problem.to_string());
    let q = write(&dir, "paths.json", r#"{"paths": [[0, 1]]}"#);
    assert_eq!(eval_ok(&["eval", &p, &q])["n"], json!(1), "{m}");

    check(
        "too-few-rows",
        "type octile\nheight 3\nwidth 3\nmap\n...\n...",
        &["height 3"],
    );
    check(
        "too-many-rows",
        "type octile\nheight 2\nwidth 3\nmap\n...\n...\n...\n",
        &["height 2"],
    );
    check(
        "wrong-width",
        "type octile\nheight 2\nwidth 4\nmap\n...\n...\n",
        &["width 4"],
    );
    check(
        "huge-height",
        "type octile\nheight 2000000000\nwidth 3\nmap\n...\n...\n",
        &["too large"],
    );
    check(
        "huge-both",
        "type octile\nheight 2000000000\nwidth 2000000000\nmap\n...\n",
        &["too large"],
    );
    check(
        "no-map-line",
        "type octile\nheight 2\nwidth 3\n...\n...\n",
        &[],
    );
    let missing_map = dir.join("no-such.map").display().to_string();
    let problem = json!({"map": {"movingai": "no-such.map"}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
        "robots": [{"start": 0, "goal": 1}], "k": 1});
    let p = write(&dir, "missing-map.json", &problem.to_string());
    expect_input_error("missing-map", &["eval", &p, &q], &[&missing_map]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn monte_carlo_is_reproducible_and_thread_independent() {
    let dir = temp_dir("mc");
    // 20000 samples are two chunks of the sampler, which may run on different threads.
    let problem = json!({
        "map": {"grid": ["......", "......", "......"]},
        "traps": {"model": "disc", "radius": 1, "p": 0.05},
        "robots": {"count": 3, "start": [0, 0], "goal": [5, 2]},
        "k": 2
    });
    let paths = json!({"paths": [
        [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0], [5, 1], [5, 2]],
        [[0, 0], [0, 1], [1, 1], [2, 1], [3, 1], [4, 1], [5, 1], [5, 2]],
        [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [3, 2], [4, 2], [5, 2]]]});
    let p = write(&dir, "p.json", &problem.to_string());
    let q = write(&dir, "q.json", &paths.to_string());
    let args = [
        "eval",
        p.as_str(),
        q.as_str(),
        "--method",
        "monte-carlo",
        "--samples",
        "20000",
        "--seed",
        "3",
    ];
    let runs: Vec<Output> = [
        [("RAYON_NUM_THREADS", "2")],
        [("RAYON_NUM_THREADS", "2")],
        [("RAYON_NUM_THREADS", "1")],
    ]
    .iter()
    .map(|env| ksurv(&args, env))
    .collect();
    for r in &runs {
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    assert_eq!(runs[0].stdout, runs[1].stdout, "two runs differ");
    assert_eq!(
        runs[0].stdout, runs[2].stdout,
        "1 thread and 2 threads differ"
    );
    let mc: Value = serde_json::from_slice(&runs[0].stdout).unwrap();
    let ci = mc["confidence_interval"]
        .as_array()
        .expect("confidence_interval");
    let (lo, hi, s) = (
        ci[0].as_f64().unwrap(),
        ci[1].as_f64().unwrap(),
        mc["survivability"].as_f64().unwrap(),
    );
    assert!(
        lo <= s && s <= hi && hi - lo < 0.05,
        "interval [{lo}, {hi}] around {s}"
    );
    // Another seed gives another sample; the exact value is inside a few standard errors.
    let other = eval_ok(&[
        "eval",
        &p,
        &q,
        "--method",
        "monte-carlo",
        "--samples",
        "20000",
        "--seed",
        "4",
    ]);
    assert_ne!(
        other["distribution"], mc["distribution"],
        "the seed changes the sample"
    );
    let exact = eval_ok(&["eval", &p, &q]);
    assert!(
        exact.get("confidence_interval").is_none(),
        "only Monte Carlo reports an interval"
    );
    let e = exact["survivability"].as_f64().unwrap();
    let se = (e * (1.0 - e) / 20000.0).sqrt();
    assert!((s - e).abs() <= 4.5 * se, "Monte Carlo {s} vs exact {e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Errors cannot drive a terminal and stay short: control characters from the file are escaped,
/// a quoted value is cut to 40 characters, a long key is cut in the field path, and an unknown
/// key is named once.
#[test]
fn error_lines_are_safe_and_short() {
    let dir = temp_dir("safe-errors");
    let g = good_problem();
    let run = |case: &str, problem: &Value| {
        let p = write(&dir, &format!("{case}.json"), &problem.to_string());
        let q = write(&dir, "paths.json", &good_paths().to_string());
        let out = ksurv(&["eval", &p, &q], &[]);
        assert_eq!(out.status.code(), Some(2), "{case}");
        let err = String::from_utf8(out.stderr).expect("UTF-8");
        assert_eq!(err.lines().count(), 1, "{case}: {err:?}");
        assert!(
            !err.trim_end().chars().any(char::is_control),
            "{case}: control characters in {err:?}"
        );
        err
    };
    let err = run(
        "escape",
        &serde_json::from_str(&with(
            g.clone(),
            "/traps/model",
            json!("\u{1b}[2J\u{7}title"),
        ))
        .unwrap(),
    );
    assert!(
        err.contains("unknown model `\\u{1b}[2J\\u{7}title`"),
        "{err}"
    );
    let err = run(
        "long-model",
        &serde_json::from_str(&with(g.clone(), "/traps/model", json!("d".repeat(100_000))))
            .unwrap(),
    );
    assert!(err.contains(&format!("`{}...`", "d".repeat(40))), "{err}");
    assert!(err.len() < 400, "{} bytes", err.len());
    let mut long_key = g.clone();
    long_key["k".repeat(100_000)] = json!(1);
    let err = run("long-key", &long_key);
    assert!(err.len() < 400, "{} bytes", err.len());
    assert_eq!(err.matches("kkkkkkkkkk").count(), 12, "named once: {err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A flag is applied or refused: Monte Carlo's `--samples` and `--seed` with another method,
/// `--node-limit` without the complete search, `--penalty-factor` with another generator.
#[test]
fn flags_for_another_method_are_refused() {
    let dir = temp_dir("refused-flags");
    let p = write(&dir, "p.json", &good_problem().to_string());
    let q = write(&dir, "q.json", &good_paths().to_string());
    for (flag, value) in [("--samples", "5"), ("--seed", "5")] {
        for method in [
            &[][..],
            &["--method", "exact"],
            &["--method", "inclusion-exclusion"],
        ] {
            let mut args = vec!["eval", p.as_str(), q.as_str(), flag, value];
            args.extend_from_slice(method);
            expect_input_error(flag, &args, &["<flags>", flag, "--method monte-carlo only"]);
        }
    }
    expect_input_error(
        "node-limit",
        &["plan", &p, "--node-limit", "5"],
        &["<flags>: --node-limit: applies to --method exact only"],
    );
    expect_input_error(
        "penalty-factor",
        &[
            "plan",
            &p,
            "--generate",
            "random-tree",
            "--penalty-factor",
            "3",
        ],
        &["<flags>: --penalty-factor: applies to --generate penalty only, not random-tree"],
    );
    // A time limit below the clock's resolution is refused; a tiny one stops Monte Carlo after
    // its first chunk.
    expect_input_error(
        "tiny-time-limit",
        &["plan", &p, "--time-limit", "1e-300"],
        &["<flags>: --time-limit: 1e-300 is below the clock's resolution of 1e-9 seconds"],
    );
    let mc = eval_ok(&[
        "eval",
        &p,
        &q,
        "--method",
        "monte-carlo",
        "--time-limit",
        "1e-9",
    ]);
    assert_eq!(mc["method"]["samples"], json!(16384), "{}", mc["method"]);
    assert_eq!(mc["method"]["stopped_early"], json!(true));
    // Applied where they belong.
    let mc = eval_ok(&[
        "eval",
        &p,
        &q,
        "--method",
        "monte-carlo",
        "--samples",
        "500",
        "--seed",
        "5",
    ]);
    assert_eq!(mc["exact"], json!(false));
    let out = ksurv(&["plan", &p, "--penalty-factor", "3"], &[]);
    assert!(out.status.success());
    let plan: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(plan["method"]["penalty_factor"], json!(3.0));
    std::fs::remove_dir_all(&dir).ok();
}

/// Nothing left behind: a write sweeps the temporary files of dead ksurv processes from its
/// folder (kill -9 runs no handler) and keeps those of running ones; SIGTERM mid-plan ends the
/// process with 130 and leaves no temporary file.
#[test]
fn temporary_files_are_swept_and_removed_on_signals() {
    let dir = temp_dir("temporaries");
    let p = write(&dir, "p.json", &good_problem().to_string());
    // A process that has exited: its pid names no running process.
    let mut child = Command::new("true").spawn().expect("true");
    let dead = child.id();
    child.wait().unwrap();
    let stale = dir.join(format!(".plan.json.ksurv-{dead}-0.tmp"));
    let live = dir.join(format!(".plan.json.ksurv-{}-0.tmp", std::process::id()));
    std::fs::write(&stale, "left by kill -9").unwrap();
    std::fs::write(&live, "being written").unwrap();
    // Both last written an hour ago (a dead process's file is swept only after 10 minutes).
    let hour_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
    let fresh = dir.join(format!(".p.json.ksurv-{dead}-1.tmp"));
    std::fs::write(&fresh, "a writer on another machine, just now").unwrap();
    for f in [&stale, &live] {
        std::fs::File::options()
            .write(true)
            .open(f)
            .unwrap()
            .set_modified(hour_ago)
            .unwrap();
    }
    let out_file = dir.join("plan.json");
    let out = ksurv(&["plan", &p, "--out", out_file.to_str().unwrap()], &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!stale.exists(), "the dead process's temporary file stays");
    assert!(
        live.exists(),
        "a running process's temporary file was removed"
    );
    assert!(fresh.exists(), "a fresh temporary file was removed");
    std::fs::remove_file(&live).unwrap();
    std::fs::remove_file(&fresh).unwrap();

    let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/demo-problem.json");
    let target = dir.join("long.json");
    let child = Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(["plan", demo, "--time-limit", "30", "--out"])
        .arg(&target)
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("run ksurv");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // SAFETY: kill(2) on the child's pid, which has not been waited for.
    let sent = unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    assert_eq!(sent, 0);
    let status = child.wait_with_output().unwrap().status;
    assert_eq!(status.code(), Some(130), "{status:?}");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .filter(|n| n.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    assert!(!target.exists());
    std::fs::remove_dir_all(&dir).ok();
}
