//! Hardening, round two (issue L): hostile and careless use of the built `ksurv` binary.
//!
//! Every case exits 0 or 2 (never 101 or 134), a refusal prints exactly one `error:` line, and a
//! failed run leaves the files it was asked to write untouched.

mod support;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use support::{ksurv, one_error, refused, root, temp_dir, write};

fn demo_problem() -> String {
    root().join("docs/demo-problem.json").display().to_string()
}

fn demo_k2() -> String {
    root().join("docs/demo-k2.json").display().to_string()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[test]
fn huge_time_limits_and_sample_counts_are_refused() {
    let p = demo_problem();
    for t in ["1e19", "1e20", "inf", "0"] {
        refused(&["plan", &p, "--time-limit", t], &["--time-limit"]);
        refused(
            &["plan", &p, "--method", "exact", "--time-limit", t],
            &["--time-limit"],
        );
    }
    refused(
        &[
            "eval",
            &p,
            &demo_k2(),
            "--method",
            "monte-carlo",
            "--samples",
            "100000000000000",
        ],
        &["--samples", "1000000000"],
    );
    refused(
        &["eval", &p, &demo_k2(), "--time-limit", "1"],
        &["--time-limit", "monte-carlo"],
    );
}

#[test]
fn monte_carlo_stops_at_its_time_limit_with_an_interval() {
    let start = Instant::now();
    let out = ksurv(&[
        "eval",
        &demo_problem(),
        &demo_k2(),
        "--method",
        "monte-carlo",
        "--samples",
        "1000000000",
        "--time-limit",
        "0.5",
    ]);
    assert!(start.elapsed() < Duration::from_secs(60));
    let v = json(&out);
    let drawn = v["method"]["samples"].as_u64().unwrap();
    assert!((1..1_000_000_000).contains(&drawn), "{drawn}");
    assert_eq!(v["method"]["stopped_early"], true);
    assert!(v["confidence_interval"].is_array());
    // The samples drawn are the first ones of the full run: asking for that many gives the
    // same figures.
    let again = json(&ksurv(&[
        "eval",
        &demo_problem(),
        &demo_k2(),
        "--method",
        "monte-carlo",
        "--samples",
        &drawn.to_string(),
    ]));
    assert_eq!(v["distribution"], again["distribution"]);
}

/// Runs `ksurv args` with stdout a pipe closed at once; returns the exit code.
fn closed_stdout(args: &[&str]) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "ksurv {args:?}: {stderr}");
    out.status.code()
}

#[test]
fn a_closed_stdout_is_a_normal_end() {
    let d = temp_dir("pipe");
    let out = d.join("demo").display().to_string();
    assert_eq!(closed_stdout(&["demo", "--out", &out]), Some(0));
    assert!(Path::new(&out).join("demo-k2.png").exists());
    assert_eq!(closed_stdout(&["plan", &demo_problem()]), Some(0));
    assert_eq!(closed_stdout(&["--help"]), Some(0));
}

#[test]
fn dev_zero_and_pipes_are_refused_quickly() {
    let p = demo_problem();
    let start = Instant::now();
    refused(
        &["plan", "/dev/zero"],
        &["/dev/zero", "too large: more than"],
    );
    refused(&["eval", &p, "/dev/zero"], &["/dev/zero", "too large"]);
    refused(
        &[
            "plan",
            "--map",
            "/dev/zero",
            "--start",
            "1,1",
            "--goal",
            "2,2",
        ],
        &["/dev/zero", "too large"],
    );
    let d = temp_dir("zero");
    let yaml = write(&d, "zero.yaml", "image: /dev/zero\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n");
    refused(
        &["plan", "--map", &yaml, "--start", "1,1", "--goal", "2,2"],
        &["/dev/zero", "too large"],
    );
    refused(&["plan", "/"], &["directory"]);
    assert!(start.elapsed() < Duration::from_secs(60));

    // An endless stream on /dev/stdin stops at the limit too.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(["plan", "/dev/stdin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let block = vec![b' '; 1 << 16];
        while stdin.write_all(&block).is_ok() {}
    });
    let out = child.wait_with_output().expect("wait");
    writer.join().unwrap();
    one_error(&out, &["plan", "/dev/stdin"], &["too large"]);

    // A named pipe with no writer would block forever: refused up front.
    let fifo = d.join("fifo");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let f = fifo.display().to_string();
        refused(&["plan", &f], &["not a regular file"]);
        refused(&["eval", &p, &f], &["not a regular file"]);
    }
}

#[test]
fn failed_runs_leave_outputs_intact() {
    let d = temp_dir("outputs");
    let problem = write(&d, "p.json", std::fs::read(demo_problem()).unwrap());
    let before = std::fs::read(&problem).unwrap();
    for flag in ["--out", "--svg", "--png"] {
        refused(
            &["plan", &problem, flag, &problem],
            &["is the problem file"],
        );
        assert_eq!(std::fs::read(&problem).unwrap(), before);
    }
    let keep = write(&d, "keep.json", "precious");
    refused(
        &[
            "plan",
            &problem,
            "--out",
            &keep,
            "--svg",
            "/nonexistent/x.svg",
        ],
        &["/nonexistent", "--svg"],
    );
    assert_eq!(std::fs::read(&keep).unwrap(), b"precious");
    refused(
        &["plan", &problem, "--out", &keep, "--svg", &keep],
        &["also given to --out"],
    );
    // The map file a problem refers to is an input too.
    let map = write(&d, "m.map", "type octile\nheight 1\nwidth 3\nmap\n...\n");
    let mp = write(
        &d,
        "mp.json",
        r#"{"map": {"movingai": "m.map"}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
            "robots": [{"start": [0, 0], "goal": [2, 0]}], "k": 1}"#,
    );
    refused(&["plan", &mp, "--png", &map], &["is the map file"]);
    let paths = write(&d, "paths.json", r#"{"paths": [[[0, 0], [1, 0], [2, 0]]]}"#);
    refused(
        &["eval", &mp, &paths, "--out", &paths],
        &["is the paths file"],
    );
    refused(
        &["render", &mp, &paths, "--svg", &paths],
        &["is the plan file"],
    );
    // A successful run replaces the file whole and leaves no temporary file behind.
    let out = ksurv(&["eval", &mp, &paths, "--out", &keep]);
    assert!(out.status.success());
    assert!(std::fs::read_to_string(&keep)
        .unwrap()
        .contains("survivability"));
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn duplicate_keys_and_bad_robot_fields_are_refused() {
    let d = temp_dir("strict");
    let dup = write(
        &d,
        "dup.json",
        r#"{"map": {"grid": ["..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1, "p": 0.9},
            "robots": [{"start": [0, 0], "goal": [2, 0]}], "k": 1}"#,
    );
    refused(&["plan", &dup], &["dup.json", "duplicate key `p`"]);
    let problem = write(
        &d,
        "p.json",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 0.5, "p": 0.1},
            "robots": [{"start": [0, 0], "goal": [2, 0]}, {"start": [0, 1], "goal": [2, 1]}], "k": 1}"#,
    );
    let paths = write(&d, "dup-paths.json", r#"{"paths": [], "paths": []}"#);
    refused(&["eval", &problem, &paths], &["duplicate key `paths`"]);

    let plan = json(&ksurv(&["plan", &problem]));
    let mut swapped = plan.clone();
    swapped["paths"].as_array_mut().unwrap().swap(0, 1);
    let file = write(&d, "swapped.json", swapped.to_string());
    let ev = json(&ksurv(&["eval", &problem, &file]));
    assert_eq!(ev["paths"][0]["vertices"], plan["paths"][0]["vertices"]);
    for (at, robot, needle) in [
        (0, "99", "paths[0].robot"),
        (0, "-5", "0..2"),
        (1, "0", "robot 0 has two paths"),
    ] {
        let mut bad = plan.clone();
        bad["paths"][at]["robot"] = serde_json::from_str(robot).unwrap();
        let file = write(&d, "bad.json", bad.to_string());
        refused(&["eval", &problem, &file], &["bad.json", needle]);
    }
}

#[test]
fn overflowing_lengths_and_limits_name_their_field() {
    let d = temp_dir("limits");
    let inf = write(
        &d,
        "inf.json",
        r#"{"map": {"graph": {"vertices": [[0, 0], [1, 0], [2, 0]], "edges": [[0, 1, 1e308], [1, 2, 1e308]]}},
            "traps": {"model": "fixed", "traps": []}, "robots": [{"start": 0, "goal": 2}], "k": 1}"#,
    );
    refused(&["plan", &inf], &["map.graph.edges[1]", "overflow"]);
    let many = write(
        &d,
        "many.json",
        r#"{"map": {"graph": {"vertices": [[0, 0], [1, 0]], "edges": [[0, 1]]}},
            "traps": {"model": "fixed", "traps": [{"vertices": [1], "p": 0.5}]},
            "robots": {"count": 25, "start": 0, "goal": 1}, "k": 1}"#,
    );
    let paths = write(
        &d,
        "paths.json",
        format!(
            r#"{{"paths": {}}}"#,
            serde_json::json!(vec![vec![0, 1]; 25])
        ),
    );
    refused(
        &["eval", &many, &paths, "--method", "inclusion-exclusion"],
        &["paths.json: paths: ", "inclusion-exclusion"],
    );
}

#[test]
fn messages_name_what_is_missing_and_quote_little() {
    refused(&["eval", &demo_problem()], &["<PATHS>"]);
    for args in [&[][..], &["bench"][..]] {
        let out = ksurv(args);
        assert_eq!(out.status.code(), Some(2), "ksurv {args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("Usage"));
    }
    let d = temp_dir("quote");
    let secret = format!("secret\u{1}{}\n", "x".repeat(200));
    let map = write(&d, "private.map", &secret);
    let line = refused(
        &["plan", "--map", &map, "--start", "1,1", "--goal", "2,2"],
        &["secret?xxx"],
    );
    assert!(!line.contains(&"x".repeat(60)), "{line}");
    let yaml = write(&d, "private.yaml", &secret);
    let line = refused(
        &["plan", "--map", &yaml, "--start", "1,1", "--goal", "2,2"],
        &["private.yaml"],
    );
    assert!(!line.contains(&"x".repeat(60)), "{line}");
}

/// Section 5: render and the inclusion–exclusion refusal are linear in n (300 000 robots on one
/// tiny grid, sharing three routes).
#[test]
fn many_robots_on_few_routes_render_and_refuse_quickly() {
    let d = temp_dir("linear");
    let n = 300_000usize;
    let problem = write(
        &d,
        "problem.json",
        format!(
            r#"{{"map": {{"grid": ["...", "...", "..."]}},
                "traps": {{"model": "disc", "p": 0.1, "radius": 1.0}},
                "robots": {{"count": {n}, "start": [0, 0], "goal": [2, 2]}}, "k": 1}}"#
        ),
    );
    let routes: [&[u32]; 3] = [&[0, 1, 2, 5, 8], &[0, 3, 6, 7, 8], &[0, 1, 4, 7, 8]];
    let paths: Vec<serde_json::Value> = (0..n)
        .map(|i| serde_json::json!({"robot": i, "vertices": routes[i % 3]}))
        .collect();
    let plan = write(
        &d,
        "plan.json",
        serde_json::json!({"k": 1, "n": n, "survivability": 0.5, "paths": paths}).to_string(),
    );
    let svg = d.join("many.svg").display().to_string();

    let t = Instant::now();
    let out = ksurv(&["render", &problem, &plan, "--svg", &svg]);
    let took = t.elapsed();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(took < Duration::from_secs(20), "render took {took:?}");
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.contains(&format!("n = {n}")));
    assert!(text.contains("×100000"), "identical routes are counted");
    // At most MAX_LANES (8) drawn copies of each route, not one per robot.
    assert!(text.matches("class=\"route\"").count() <= 3 * 8);

    let t = Instant::now();
    refused(
        &["eval", &problem, &plan, "--method", "inclusion-exclusion"],
        &["plan.json: paths: ", "inclusion-exclusion"],
    );
    let took = t.elapsed();
    assert!(took < Duration::from_secs(20), "refusal took {took:?}");
}

/// Section 3: the cell limit (2^22) is checked on the header, before any cell or pixel is
/// decoded, for MovingAI maps and ROS images alike.
#[test]
fn grids_past_the_cell_limit_are_refused_at_the_header() {
    let d = temp_dir("cells");
    write(
        &d,
        "wide.map",
        "type octile\nheight 2048\nwidth 2049\nmap\n....\n",
    );
    let p = write(
        &d,
        "p.json",
        r#"{"map": {"movingai": "wide.map"}, "traps": {"model": "fixed", "traps": []},
            "robots": {"count": 1, "start": [0, 0], "goal": [0, 0]}, "k": 1}"#,
    );
    refused(
        &["plan", &p],
        &["wide.map: header: 2049x2048 cells exceed the limit of 4194304"],
    );
    // A 16-bit 8000 × 8000 PGM: refused before its raster is read.
    write(&d, "big.pgm", b"P5 8000 8000 65535\n\x00\x00");
    write(
        &d,
        "big.yaml",
        "image: big.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let p = write(
        &d,
        "q.json",
        r#"{"map": {"ros": "big.yaml"}, "traps": {"model": "fixed", "traps": []},
            "robots": {"count": 1, "start": [0, 0], "goal": [0, 0]}, "k": 1}"#,
    );
    refused(
        &["plan", &p],
        &["big.pgm: header: 8000x8000 cells exceed the limit of 4194304"],
    );
}
