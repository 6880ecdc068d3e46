//! `--time-limit` on the inputs that once outran it, scaled down for CI: variable discs on a
//! big grid, a densified OSM map, a large team, a ROS map, wide discs, Monte Carlo and the
//! default `eval` on many paths, many start/goal pairs. Each run must end with exit 0 and a
//! plan `ksurv eval` reads back with the same figures, with a `load` phase and a
//! `stopped_early` that agrees with the phases' own timings. No test reads the clock: the wall
//! times are in BENCHMARKS.md ("Time limits on large inputs"), with `scripts/time_cases.py`
//! for the full-size inputs (the `#[ignore]` test below runs them without timing them).

mod support;
use serde_json::{json, Value};
use std::path::Path;
use support::{ksurv, ok, ok_with_stderr, refused, root, temp_dir, write};

/// An open `w` × `h` MovingAI map.
fn open_map(dir: &Path, name: &str, w: usize, h: usize) -> String {
    let row = ".".repeat(w);
    let body: Vec<&str> = (0..h).map(|_| row.as_str()).collect();
    let text = format!(
        "type octile\nheight {h}\nwidth {w}\nmap\n{}\n",
        body.join("\n")
    );
    write(dir, name, text)
}

/// Checks what every timed plan must show, and returns its total phase time in ms: a `load`
/// phase first, the time limit in `method`, and `stopped_early` true whenever the phases after
/// loading took the whole limit (a plan that ends early with time to spare may say false).
fn honest(v: &Value, limit: f64, what: &str) -> f64 {
    let phases = v["phases"].as_array().expect("phases");
    assert_eq!(phases[0]["name"], json!("load"), "{what}: {phases:?}");
    assert_eq!(v["method"]["time_limit"], json!(limit), "{what}");
    let spent: f64 = phases[1..].iter().map(|p| p["ms"].as_f64().unwrap()).sum();
    let stopped = v["method"]["stopped_early"]
        .as_bool()
        .unwrap_or_else(|| panic!("{what}: no stopped_early in {}", v["method"]));
    if !stopped {
        assert!(
            spent < limit * 1e3,
            "{what}: {spent} ms of phases after a limit of {limit} s, yet not stopped early"
        );
    }
    spent
}

/// Plans `problem` with the flags `extra` under `--time-limit limit` and checks it; a plan of
/// the file alone is evaluated again from its output file, which must give the same figures.
fn timed_plan(problem: &str, extra: &[&str], limit: f64, what: &str) -> Value {
    let dir = temp_dir(&format!("time-{}", what.replace(' ', "-")));
    let out = dir.join("plan.json").display().to_string();
    let l = limit.to_string();
    let mut args = vec!["plan", problem, "--time-limit", &l, "--out", &out];
    args.extend_from_slice(extra);
    let run = ksurv(&args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{what}: {:?} {stderr}", run.status);
    assert!(!stderr.contains("error"), "{what}: {stderr}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    honest(&v, limit, what);
    let n = v["n"].as_u64().unwrap() as usize;
    assert_eq!(v["paths"].as_array().unwrap().len(), n, "{what}");
    // `eval` takes no problem flags: a plan of the file alone is evaluated again.
    if extra.is_empty() {
        let again = ok(&["eval", problem, &out]);
        assert_eq!(again["distribution"], v["distribution"], "{what}");
        assert_eq!(again["survivability"], v["survivability"], "{what}");
    }
    let _ = std::fs::remove_dir_all(dir);
    v
}

fn problem(dir: &Path, name: &str, v: Value) -> String {
    write(dir, name, serde_json::to_vec(&v).unwrap())
}

#[test]
fn variable_discs_on_a_big_grid() {
    let dir = temp_dir("time-vdisc");
    open_map(&dir, "open.map", 300, 300);
    let p = problem(
        &dir,
        "p.json",
        json!({"map": {"movingai": "open.map"},
               "traps": {"model": "variable-disc", "mean_radius": 3, "p": 0.0005},
               "robots": {"count": 5, "start": [0, 0], "goal": [299, 299]}, "k": 1}),
    );
    timed_plan(&p, &[], 0.5, "variable discs");
}

#[test]
fn a_densified_osm_map() {
    let p = root()
        .join("docs/examples/monaco.json")
        .display()
        .to_string();
    timed_plan(&p, &["--spacing", "2"], 0.5, "monaco spacing 2");
}

#[test]
fn a_large_team() {
    timed_plan(
        "docs/demo-problem.json",
        &["--robots", "20000"],
        0.5,
        "20000 robots",
    );
}

#[test]
fn a_ros_map_and_wide_discs() {
    let dir = temp_dir("time-ros");
    let n = 400;
    let mut pgm = format!("P5 {n} {n} 255\n").into_bytes();
    pgm.extend((0..n * n).map(|i| if i % 97 == 50 { 0u8 } else { 254 }));
    write(&dir, "m.pgm", pgm);
    write(
        &dir,
        "m.yaml",
        "image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let top = (n as f64 - 0.5) * 0.05;
    let p = problem(
        &dir,
        "ros.json",
        json!({"map": {"ros": "m.yaml"}, "traps": {"model": "disc", "radius": 0.25, "p": 0.004},
               "robots": {"count": 5, "start": [0.025, top], "goal": [top, 0.025]}, "k": 1}),
    );
    timed_plan(&p, &[], 0.3, "ros map");
    open_map(&dir, "open.map", 300, 300);
    let p = problem(
        &dir,
        "wide.json",
        json!({"map": {"movingai": "open.map"}, "traps": {"model": "disc", "radius": 40, "p": 1e-5},
               "robots": {"count": 5, "start": [0, 0], "goal": [299, 299]}, "k": 1}),
    );
    timed_plan(&p, &[], 0.3, "radius 40");
}

#[test]
fn many_start_goal_pairs() {
    let demo: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("docs/demo-problem.json")).unwrap(),
    )
    .unwrap();
    let free: Vec<[usize; 2]> = demo["map"]["grid"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .flat_map(|(y, row)| {
            row.as_str()
                .unwrap()
                .chars()
                .enumerate()
                .filter(|c| c.1 == '.')
                .map(move |(x, _)| [x, y])
                .collect::<Vec<_>>()
        })
        .collect();
    let robots: Vec<Value> = (0..24)
        .map(|i| json!({"start": free[i * 37 % free.len()], "goal": free[(i * 211 + 1500) % free.len()]}))
        .collect();
    let mut p = demo.clone();
    p["robots"] = json!(robots);
    let dir = temp_dir("time-pairs");
    let file = problem(&dir, "pairs.json", p);
    let v = timed_plan(&file, &[], 0.5, "24 pairs");
    let xy = |c: &Value| [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()];
    for (i, r) in robots.iter().enumerate() {
        let c = v["paths"][i]["coords"].as_array().unwrap();
        assert_eq!(xy(&c[0]), xy(&r["start"]), "robot {i}");
        assert_eq!(xy(&c[c.len() - 1]), xy(&r["goal"]), "robot {i}");
    }
}

/// A problem of `count` robots on straight rows of an open `size`² grid, and their paths.
fn rows(dir: &Path, size: usize, count: usize, radius: f64) -> (String, String) {
    open_map(dir, "rows.map", size, size);
    let ys: Vec<usize> = (0..count).map(|i| i * size / count).collect();
    let robots: Vec<Value> = ys
        .iter()
        .map(|&y| json!({"start": [0, y], "goal": [size - 1, y]}))
        .collect();
    let p = problem(
        dir,
        "rows.json",
        json!({"map": {"movingai": "rows.map"}, "traps": {"model": "disc", "radius": radius, "p": 1e-4},
               "robots": robots, "k": count / 2}),
    );
    let paths: Vec<Vec<usize>> = ys
        .iter()
        .map(|&y| (0..size).map(|x| y * size + x).collect())
        .collect();
    let paths = write(
        dir,
        "rows-paths.json",
        serde_json::to_vec(&json!({ "paths": paths })).unwrap(),
    );
    (p, paths)
}

#[test]
fn monte_carlo_and_the_default_eval_on_many_paths() {
    let dir = temp_dir("time-eval");
    let (p, paths) = rows(&dir, 256, 256, 10.0);
    let (mc, _) = ok_with_stderr(&[
        "eval",
        &p,
        &paths,
        "--method",
        "monte-carlo",
        "--samples",
        "1000000000",
        "--time-limit",
        "0.2",
    ]);
    honest(&mc, 0.2, "monte-carlo");
    let m = &mc["method"];
    assert_eq!(m["stopped_early"], json!(true), "{m}");
    assert!(m["samples"].as_u64().unwrap() < 1_000_000_000, "{m}");
    assert_eq!(mc["exact"], json!(false));
    // The default method: no exact evaluator fits 256 rows 21 apart, so its Monte Carlo
    // fallback draws until the limit and says so.
    let (auto, _) = ok_with_stderr(&["eval", &p, &paths, "--time-limit", "0.2"]);
    honest(&auto, 0.2, "default eval");
    assert_eq!(auto["evaluator"], json!("monte-carlo"));
    assert_eq!(auto["method"]["name"], json!("monte-carlo"));
    assert_eq!(
        auto["method"]["samples_requested"],
        json!(ksurv::eval::FALLBACK_SAMPLES)
    );
    let phases = auto["phases"].as_array().unwrap();
    assert_eq!(phases[1]["name"], json!("evaluation"));
    // A small evaluation fits: exact, and the method block says which limit it met.
    let demo = ok(&[
        "eval",
        "docs/demo-problem.json",
        "docs/demo-k2.json",
        "--time-limit",
        "5",
    ]);
    assert_eq!(demo["exact"], json!(true));
    assert_eq!(
        demo["method"],
        json!({"name": "exact", "stopped_early": false, "time_limit": 5.0})
    );
    let plain = ok(&["eval", "docs/demo-problem.json", "docs/demo-k2.json"]);
    assert_eq!(plain["distribution"], demo["distribution"]);
    assert!(plain.get("phases").is_none() && plain.get("method").is_none());
    refused(
        &[
            "eval",
            "docs/demo-problem.json",
            "docs/demo-k2.json",
            "--method",
            "inclusion-exclusion",
            "--time-limit",
            "1",
        ],
        &["--time-limit", "inclusion-exclusion"],
    );
}

/// Plans without a time limit have a `load` phase too, and otherwise the phases they had.
#[test]
fn plans_report_their_loading() {
    let v = ok(&["plan", "docs/demo-problem.json", "--candidates", "10"]);
    let names: Vec<&str> = v["phases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "load",
            "generation",
            "selection",
            "replacement",
            "improvement"
        ]
    );
    assert!(v["method"].get("stopped_early").is_none());
}

/// The full-size cases of BENCHMARKS.md: each must end with exit 0 and an honest report (the
/// benchmark times them). Needs python3; takes a few minutes.
#[test]
#[ignore]
fn full_size_cases() {
    let dir = temp_dir("time-full");
    let out = std::process::Command::new("python3")
        .arg(root().join("scripts/time_cases.py"))
        .arg(&dir)
        .arg(env!("CARGO_BIN_EXE_ksurv"))
        .output()
        .expect("python3");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for line in String::from_utf8(out.stdout).unwrap().lines() {
        let mut f = line.split('\t');
        let (name, limit, cmd) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap());
        let args: Vec<&str> = cmd
            .split(' ')
            .skip(1)
            .filter(|a| *a != "/dev/null")
            .collect();
        let args: Vec<&str> = args.into_iter().filter(|a| *a != "--out").collect();
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_ksurv"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .expect("ksurv");
        assert!(
            run.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let v: Value = serde_json::from_slice(&run.stdout).expect("JSON");
        honest(&v, limit.parse().unwrap(), name);
    }
}
