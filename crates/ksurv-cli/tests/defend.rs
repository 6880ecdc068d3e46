//! `ksurv defend`: the attacker it reports is `ksurv plan` on the defended problem it writes,
//! tiny instances are proven optimal, and bad input gets one error line and exit 2.

mod support;

use serde_json::{json, Value};
use support::{ksurv, ok, refused, temp_dir, untimed, write};

/// A small grid problem with a defence block.
fn grid_problem(defence: Value) -> Value {
    json!({
        "map": {"grid": ["..............", "...@@....@....", "......@.......", "..@.......@@..", ".......@......", "..............", "....@@........", ".............."]},
        "traps": {"model": "disc", "radius": 1.5, "p": 0.02},
        "robots": {"count": 3, "start": [0, 0], "goal": [13, 7]},
        "k": 2,
        "defence": defence
    })
}

fn step_hazard() -> Value {
    json!({"p": 0.5, "lethality": {"profile": "step", "radius": 1.5}})
}

/// The report without wall-clock timings.
#[test]
fn the_attacker_is_ksurv_plan_on_the_defended_problem() {
    let dir = temp_dir("defend-plan");
    for (i, (lethality, k)) in [
        (json!({"profile": "step", "radius": 1.5}), 2),
        (json!({"profile": "linear", "radius": 2.5}), 1),
    ]
    .into_iter()
    .enumerate()
    {
        let mut p = grid_problem(
            json!({"budget": 3, "sites": "all", "hazard": {"p": 0.5, "lethality": lethality}}),
        );
        p["k"] = json!(k);
        let file = write(&dir, &format!("p{i}.json"), p.to_string());
        let defended = dir.join(format!("d{i}.json")).display().to_string();
        let svg = dir.join(format!("d{i}.svg")).display().to_string();
        let out = ok(&[
            "defend",
            &file,
            "--seed",
            "3",
            "--node-limit",
            "20000",
            "--out-problem",
            &defended,
            "--svg",
            &svg,
        ]);
        assert_eq!(out["budget"], 3);
        assert_eq!(out["sites"].as_array().unwrap().len(), 3);
        let d: Value = serde_json::from_str(&std::fs::read_to_string(&defended).unwrap()).unwrap();
        assert!(d.get("defence").is_none());
        let traps = d["traps"].as_array().unwrap();
        assert_eq!(traps.len(), 2);
        let at: Vec<Value> = traps[1]["hazards"]
            .as_array()
            .unwrap()
            .iter()
            .map(|h| h["at"].clone())
            .collect();
        assert_eq!(Value::Array(at), out["sites"]);
        // Re-check: `ksurv plan` with the reported flags gives the reported attacker.
        let flags: Vec<String> = out["method"]["attacker_plan"]
            .as_str()
            .unwrap()
            .split_whitespace()
            .map(String::from)
            .collect();
        let mut args = vec!["plan".to_string(), defended.clone()];
        args.extend(flags);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let plan = ok(&args);
        assert_eq!(untimed(plan.clone()), untimed(out["attacker"].clone()));
        assert_eq!(out["attacker_survivability"], plan["survivability"]);
        let x = out["attacker_survivability"].as_f64().unwrap();
        assert!(x <= out["undefended_survivability"].as_f64().unwrap());
        // Certified on a small map: a proven bound at least the attacker's value.
        let ub = out["attacker_upper_bound"].as_f64().unwrap();
        assert!(ub >= x - 1e-12);
        for b in ["random", "shortest-path", "plan-routes"] {
            let v = out["baselines"][b]["attacker_survivability"]
                .as_f64()
                .unwrap();
            assert!((0.0..=1.0).contains(&v), "{b}: {v}");
            assert_eq!(out["baselines"][b]["sites"].as_array().unwrap().len(), 3);
        }
        let pic = std::fs::read_to_string(&svg).unwrap();
        assert!(pic.starts_with("<svg") || pic.starts_with("<?xml"));
        // Two panels (the undefended plan, the defended one) and a mark per chosen site.
        assert_eq!(pic.matches("<svg ").count(), 3, "{svg}");
        assert!(pic.contains("undefended") && pic.contains("3 hazards of p = 0.5"));
        assert_eq!(pic.matches("class=\"site\"").count(), 3, "{svg}");
        assert_eq!(pic.matches("class=\"site-reach\"").count(), 3, "{svg}");
    }
}

#[test]
fn tiny_graphs_are_proven_optimal() {
    let dir = temp_dir("defend-tiny");
    let p = json!({
        "map": {"graph": {"vertices": [[0, 0], [1, 1], [1, 0], [1, -1], [2, 1], [2, -1], [3, 0]],
                          "edges": [[0, 1], [0, 2], [0, 3], [1, 4], [2, 4], [2, 5], [3, 5], [4, 6], [5, 6]]}},
        "traps": {"model": "fixed", "traps": [{"vertices": [2], "p": 0.2}]},
        "robots": {"count": 2, "start": 0, "goal": 6},
        "k": 1,
        "defence": {"budget": 2, "sites": "all", "hazard": {"p": 0.6, "lethality": {"profile": "step", "radius": 0.5}}}
    });
    let file = write(&dir, "tiny.json", p.to_string());
    let out = ok(&["defend", &file]);
    assert_eq!(out["optimal"], true);
    assert_eq!(out["attacker_upper_bound"], out["attacker_survivability"]);
    assert!(out["method"]["found_by"].as_str().is_some());
    // Ids on explicit graphs.
    assert!(out["sites"].as_array().unwrap().iter().all(Value::is_u64));
}

#[test]
fn relative_map_files_follow_the_defended_problem() {
    let dir = temp_dir("defend-files");
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    std::fs::create_dir_all(dir.join("out")).unwrap();
    write(
        &dir,
        "maps/small.map",
        "type octile\nheight 4\nwidth 6\nmap\n......\n.@@...\n...@..\n......\n",
    );
    let p = json!({
        "map": {"movingai": "maps/small.map"},
        "traps": {"model": "disc", "radius": 1, "p": 0.05},
        "robots": {"count": 2, "start": [0, 0], "goal": [5, 3]},
        "k": 1,
        "defence": {"budget": 1, "sites": [[2, 0], [1, 2]], "hazard": step_hazard()}
    });
    let file = write(&dir, "p.json", p.to_string());
    let defended = dir.join("out/d.json").display().to_string();
    let out = ok(&["defend", &file, "--out-problem", &defended]);
    let plan = ok(&["plan", &defended]);
    assert_eq!(
        untimed(plan)["paths"],
        untimed(out["attacker"].clone())["paths"]
    );
}

#[test]
fn bad_input_gets_one_error_line() {
    let dir = temp_dir("defend-errors");
    let with = |name: &str, defence: Value| -> String {
        write(&dir, name, grid_problem(defence).to_string())
    };
    let good = with(
        "good.json",
        json!({"budget": 2, "sites": "all", "hazard": step_hazard()}),
    );
    refused(
        &["defend", &good, "--budget", "0"],
        &["<flags>: --budget: 0 must be at least 1"],
    );
    refused(
        &["defend", &good, "--budget", "-3"],
        &["<flags>: --budget: -3 must be at least 1"],
    );
    refused(
        &["defend", &good, "--time-limit", "0"],
        &["--time-limit", "positive"],
    );
    refused(&["defend", &good, "-k", "9"], &["k = 9 is outside 1..3"]);
    refused(&["defend", &good, "--replan", "0"], &["--replan"]);
    refused(
        &["defend", &good, "--out-problem", &good],
        &["--out-problem"],
    );
    let cases = [
        (
            json!({"budget": 0, "sites": "all", "hazard": step_hazard()}),
            "defence.budget: must be at least 1",
        ),
        (
            json!({"budget": -1, "sites": "all", "hazard": step_hazard()}),
            "defence.budget: -1 is not a positive integer",
        ),
        (
            json!({"budget": 1, "sites": [[0, 3], [99, 0]], "hazard": step_hazard()}),
            "defence.sites[1]: cell [99, 0] is outside the 14x8 grid",
        ),
        (
            json!({"budget": 1, "sites": [[3, 1]], "hazard": step_hazard()}),
            "defence.sites[0]: cell [3, 1] is blocked, not a free vertex",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": step_hazard(), "colour": "red"}),
            "defence.colour: unknown field",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": {"p": 2, "lethality": step_hazard()["lethality"]}}),
            "defence.hazard.p: probability 2 is outside [0, 1]",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": {"p": 0.5, "lethality": {"profile": "cone", "radius": 1}}}),
            "defence.hazard.lethality.profile: unknown profile",
        ),
    ];
    for (i, (defence, needle)) in cases.into_iter().enumerate() {
        let file = with(&format!("bad{i}.json"), defence);
        let line = refused(&["defend", &file], &[needle]);
        assert!(line.contains(&format!("bad{i}.json")), "{line}");
    }
    let mut none = grid_problem(json!(null));
    none.as_object_mut().unwrap().remove("defence");
    let file = write(&dir, "none.json", none.to_string());
    refused(&["defend", &file], &["defence: missing required field"]);
    let out = ksurv(&["defend", &dir.join("absent.json").display().to_string()]);
    assert_eq!(out.status.code(), Some(2));
}

/// Every flag `ksurv defend --help` lists is applied (found in the output) or refused; a new
/// flag without a check fails this test.
#[test]
fn every_defend_flag_is_applied_or_refused() {
    let dir = temp_dir("defend-flags");
    let p = grid_problem(json!({"budget": 3, "sites": "all", "hazard": step_hazard()}));
    let file = write(&dir, "p.json", p.to_string());
    let run = |extra: &[&str]| -> Value {
        let mut args = vec!["defend", file.as_str(), "--node-limit", "2000"];
        args.extend_from_slice(extra);
        ok(&args)
    };
    let path = |name: &str| dir.join(name).display().to_string();
    let mut checked = std::collections::BTreeSet::new();
    let mut check = |flag: &'static str, ok: bool| {
        assert!(ok, "{flag}");
        checked.insert(flag.to_string());
    };
    let out = run(&["--budget", "2"]);
    check(
        "--budget",
        out["budget"] == 2 && out["sites"].as_array().unwrap().len() == 2,
    );
    let out = run(&[
        "-k", "1", "--seed", "5", "--replan", "2", "--search", "greedy",
    ]);
    check("-k", out["attacker"]["k"] == 1);
    check(
        "--seed",
        out["method"]["seed"] == 5 && out["attacker"]["method"]["seed"] == 5,
    );
    check("--replan", out["method"]["replan"] == 2);
    check("--search", out["method"]["search"] == "greedy");
    check("--node-limit", out["method"]["node_limit"] == 2000);
    let out = run(&["--time-limit", "0.5", "--attacker-time-limit", "0.25"]);
    check("--time-limit", out["method"]["time_limit"] == 0.5);
    check(
        "--attacker-time-limit",
        out["attacker"]["method"]["time_limit"] == 0.25,
    );
    let (svg1, svg3, png) = (path("a.svg"), path("b.svg"), path("a.png"));
    let (o, op) = (path("out.json"), path("defended.json"));
    let printed = ksurv(&[
        "defend",
        &file,
        "--out",
        &o,
        "--out-problem",
        &op,
        "--svg",
        &svg1,
        "--png",
        &png,
        "--progress",
    ]);
    assert!(printed.status.success());
    check(
        "--out",
        printed.stdout.is_empty() && std::fs::metadata(&o).is_ok(),
    );
    check("--out-problem", std::fs::metadata(&op).is_ok());
    check(
        "--png",
        std::fs::read(&png).unwrap().starts_with(b"\x89PNG"),
    );
    check("--progress", printed.status.success());
    ok(&["defend", &file, "--svg", &svg3, "--traps-seed", "3"]);
    let (a, b) = (
        std::fs::read_to_string(&svg1).unwrap(),
        std::fs::read_to_string(&svg3).unwrap(),
    );
    check("--svg", a.contains("<svg"));
    check("--traps-seed", a != b);
    let line = refused(
        &["defend", &file, "--geojson", &path("p.geojson")],
        &["--geojson"],
    );
    check("--geojson", line.contains("OSM"));
    let out = support::ksurv(&["defend", "--help"]);
    let listed: std::collections::BTreeSet<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix("-k, ").map(|_| "-k ").unwrap_or(l);
            (l.starts_with("--") || l.starts_with("-k "))
                .then(|| l.split([' ', '<', ',']).next().unwrap().to_string())
        })
        .filter(|f| f != "--help")
        .collect();
    assert_eq!(listed, checked, "defend flags without a check");
}
