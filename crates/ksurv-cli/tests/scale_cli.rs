//! Scaling at the command line: `--time-limit` holds in every phase, large teams plan, the
//! outputs say how their figures were obtained, `--max-routes` is applied or refused, and
//! progress goes to stderr only when asked off a terminal.

mod support;
use std::time::{Duration, Instant};
use support::{ksurv, ok, ok_with_stderr};

const DEMO: &str = "docs/demo-problem.json";

/// Runs a plan that would take far longer than `limit` seconds and checks that it returns
/// within the limit, plus 10 %, plus 0.2 s of loading, plus a generous margin for a debug
/// build on a shared machine.
fn returns_in_time(args: &[&str], limit: f64) -> serde_json::Value {
    let t = Instant::now();
    let (v, _) = ok_with_stderr(args);
    let took = t.elapsed();
    let bound = Duration::from_secs_f64(limit * 1.1 + 0.2 + 1.5);
    assert!(took <= bound, "{args:?} took {took:?}, over {bound:?}");
    v
}

#[test]
fn time_limit_holds_for_large_teams_and_the_exact_method() {
    let v = returns_in_time(
        &[
            "plan",
            DEMO,
            "--robots",
            "50",
            "-k",
            "1",
            "--candidates",
            "300",
            "--max-routes",
            "16",
            "--time-limit",
            "1",
        ],
        1.0,
    );
    assert_eq!(v["method"]["stopped_early"], serde_json::json!(true));
    assert_eq!(v["paths"].as_array().unwrap().len(), 50);
    assert_eq!(v["exact"], serde_json::json!(true));
    let v = returns_in_time(
        &[
            "plan",
            DEMO,
            "--robots",
            "8",
            "-k",
            "4",
            "--method",
            "exact",
            "--time-limit",
            "1",
        ],
        1.0,
    );
    assert_eq!(v["optimal"], serde_json::json!(false));
    assert!(v["upper_bound"].as_f64().unwrap() >= v["survivability"].as_f64().unwrap());
}

#[test]
fn outputs_name_their_evaluator() {
    let v = ok(&["eval", DEMO, "docs/demo-k2.json"]);
    assert_eq!(v["exact"], serde_json::json!(true));
    assert_eq!(v["evaluator"], serde_json::json!("subset-transform"));
    let v = ok(&[
        "eval",
        DEMO,
        "docs/demo-k2.json",
        "--method",
        "monte-carlo",
        "--samples",
        "1000",
    ]);
    assert_eq!(v["exact"], serde_json::json!(false));
    assert_eq!(v["evaluator"], serde_json::json!("monte-carlo"));
    let v = ok(&[
        "plan",
        DEMO,
        "--robots",
        "30",
        "-k",
        "15",
        "--candidates",
        "20",
    ]);
    assert_eq!(v["exact"], serde_json::json!(true));
    assert_eq!(v["method"]["max_routes"], serde_json::json!(12));
    let mut routes: Vec<&serde_json::Value> = v["paths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| &p["vertices"])
        .collect();
    routes.sort_by_key(|r| r.to_string());
    routes.dedup();
    assert!(routes.len() <= 12, "{} routes", routes.len());
}

#[test]
fn max_routes_is_applied_or_refused() {
    let v = ok(&[
        "plan",
        DEMO,
        "--robots",
        "9",
        "--max-routes",
        "3",
        "--candidates",
        "20",
    ]);
    let mut routes: Vec<String> = v["paths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["vertices"].to_string())
        .collect();
    routes.sort();
    routes.dedup();
    assert!(routes.len() <= 3, "{} routes", routes.len());
    for bad in ["0", "25"] {
        let out = ksurv(&["plan", DEMO, "--max-routes", bad]);
        assert_eq!(out.status.code(), Some(2), "--max-routes {bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("error:") && err.contains("--max-routes"),
            "{err}"
        );
    }
}

#[test]
fn progress_lines_only_when_asked_off_a_terminal() {
    let args = [
        "plan",
        DEMO,
        "--robots",
        "40",
        "--candidates",
        "300",
        "--max-routes",
        "16",
        "--time-limit",
        "2.5",
    ];
    let (_, stderr) = ok_with_stderr(&args);
    assert!(stderr.is_empty(), "silent without --progress: {stderr}");
    let mut with = args.to_vec();
    with.push("--progress");
    let (_, stderr) = ok_with_stderr(&with);
    assert!(
        stderr.lines().any(|l| l.starts_with("progress: ")),
        "no progress line: {stderr:?}"
    );
}
