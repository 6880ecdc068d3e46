//! Every flag of every subcommand is applied or refused, never dropped: the test reads each
//! subcommand's `--help`, and each flag listed there must have a check below. A check either
//! runs the flag with a value other than its default and finds it in the output (the `method`
//! block, the plan, a file written), or shows where it is refused. A new flag without a check
//! fails the test.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ksurv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(args)
        .output()
        .expect("run ksurv")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn demo() -> String {
    root().join("docs/demo-problem.json").display().to_string()
}

/// The flags `ksurv SUB --help` lists (long names, and `-k`).
fn flags_of(sub: &str) -> BTreeSet<String> {
    let out = ksurv(&[sub, "--help"]);
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix("-k, ").unwrap_or(l);
            l.starts_with("--")
                .then(|| l.split([' ', '<', ',']).next().unwrap().to_string())
        })
        .filter(|f| f != "--help")
        .collect()
}

fn ok_json(args: &[&str]) -> Value {
    let out = ksurv(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn refused(args: &[&str], needle: &str) {
    let out = ksurv(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-flags-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_plan_flag_is_applied_or_refused() {
    let d = temp_dir("plan");
    let demo = demo();
    let fast = ["--candidates", "10"];
    let plan = |extra: &[&str]| -> Value {
        let mut args = vec!["plan", demo.as_str()];
        args.extend_from_slice(&fast);
        args.extend_from_slice(extra);
        ok_json(&args)
    };
    let mut checked: BTreeSet<&str> = BTreeSet::new();
    let mut check = |flag: &'static str, ok: bool, what: &str| {
        assert!(ok, "{flag}: {what}");
        checked.insert(flag);
    };

    // The planner's settings appear in the method block.
    let m = |v: &Value, key: &str| v["method"][key].clone();
    let v = plan(&["--generate", "random-tree", "--select", "remote-clique"]);
    check("--generate", m(&v, "generate") == "random-tree", "generate");
    check("--select", m(&v, "select") == "remote-clique", "select");
    check(
        "--candidates",
        m(&plan(&[]), "candidates") == 10,
        "candidates",
    );
    let v = plan(&[
        "--penalty-factor",
        "3",
        "--local-maxima",
        "2",
        "--improve",
        "paper",
    ]);
    check("--penalty-factor", m(&v, "penalty_factor") == 3.0, "factor");
    check("--local-maxima", m(&v, "local_maxima") == 2, "local maxima");
    check("--improve", m(&v, "improve") == "paper", "improve");
    let v = plan(&["--window", "8", "--seed", "7", "--max-routes", "3"]);
    check("--window", m(&v, "window") == 8, "window");
    check("--seed", m(&v, "seed") == 7, "seed");
    check("--max-routes", m(&v, "max_routes") == 3, "max routes");
    let v = plan(&["--time-limit", "0.3"]);
    check("--time-limit", m(&v, "time_limit") == 0.3, "time limit");
    let v = plan(&["--method", "exact", "--node-limit", "50"]);
    check("--method", m(&v, "name") == "exact", "method");
    check("--node-limit", m(&v, "node_limit") == 50, "node limit");
    refused(&["plan", &demo, "--node-limit", "5"], "--method exact only");

    // The problem flags change the problem the plan is for.
    let v = plan(&["-k", "2", "--robots", "3"]);
    check("--k", v["k"] == 2, "k");
    check("--robots", v["n"] == 3, "robots");
    let v = plan(&["--p", "0"]);
    check(
        "--p",
        v["survivability"] == 1.0,
        "p = 0 makes every route safe",
    );
    let small = plan(&["--radius", "1"])["survivability"].as_f64().unwrap();
    let big = plan(&[])["survivability"].as_f64().unwrap();
    check("--radius", small > big, "a smaller disc is safer");
    let diagonal = |v: &Value| {
        let c = v["paths"][0]["coords"].as_array().unwrap().clone();
        c.windows(2)
            .any(|w| w[0][0] != w[1][0] && w[0][1] != w[1][1])
    };
    check(
        "--neighborhood",
        diagonal(&plan(&["--neighborhood", "8"])) && !diagonal(&plan(&[])),
        "8-connected paths step diagonally",
    );
    let map = root().join("data/movingai/den312d.map");
    let v = ok_json(&[
        "plan",
        "--map",
        map.to_str().unwrap(),
        "--start",
        "10,10",
        "--goal",
        "40,30",
        "--candidates",
        "10",
    ]);
    let coords = v["paths"][0]["coords"].as_array().unwrap();
    let at = |c: &Value| [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()];
    check(
        "--map",
        v["n"] == 5,
        "a problem from the map, 5 robots by default",
    );
    check("--start", at(&coords[0]) == [10.0, 10.0], "start");
    check("--goal", at(coords.last().unwrap()) == [40.0, 30.0], "goal");
    let soft = plan(&["--lethality", "linear:5"]);
    check(
        "--lethality",
        soft["survivability"] != plan(&[])["survivability"],
        "a soft field plans differently",
    );
    // --risk and --p-max: applied and refused in hazard_flags.rs (an image is needed).
    refused(&["plan", &demo, "--p-max", "0.5"], "--p-max");
    check("--p-max", true, "refused without --risk");
    refused(&["plan", &demo, "--risk", "/nonexistent.png"], "--risk");
    check("--risk", true, "names the image");
    // OSM only.
    refused(
        &["plan", &demo, "--spacing", "5"],
        "only OSM maps take a spacing",
    );
    check("--spacing", true, "refused off OSM");
    refused(&["plan", &demo, "--min-component", "5"], "only OSM maps");
    check("--min-component", true, "refused off OSM");

    // Outputs are written.
    let (out, svg, png) = (d.join("p.json"), d.join("p.svg"), d.join("p.png"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let args = [
        "plan",
        &demo,
        "--candidates",
        "10",
        "--out",
        &s(&out),
        "--svg",
        &s(&svg),
        "--png",
        &s(&png),
        "--traps-seed",
        "9",
    ];
    let r = ksurv(&args);
    assert!(r.status.success());
    check("--out", out.exists(), "plan file");
    check("--svg", svg.exists(), "svg");
    check("--png", png.exists(), "png");
    let svg_9 = std::fs::read_to_string(&svg).unwrap();
    let r = ksurv(&["plan", &demo, "--candidates", "10", "--svg", &s(&svg)]);
    assert!(r.status.success());
    check(
        "--traps-seed",
        svg_9 != std::fs::read_to_string(&svg).unwrap(),
        "another realisation is drawn",
    );
    refused(
        &["plan", &demo, "--geojson", &s(&d.join("p.geojson"))],
        "--geojson",
    );
    check("--geojson", true, "refused off OSM maps");
    // One line a second: a plan of 1.5 s prints one.
    let r = ksurv(&[
        "plan",
        &demo,
        "--candidates",
        "10",
        "--progress",
        "--time-limit",
        "1.5",
    ]);
    let err = String::from_utf8_lossy(&r.stderr).to_string();
    check(
        "--progress",
        r.status.success() && err.starts_with("progress: "),
        "progress lines on stderr",
    );
    let r = ksurv(&["plan", &demo, "--candidates", "10", "--time-limit", "1.5"]);
    assert!(r.stderr.is_empty(), "no progress lines without the flag");

    let listed = flags_of("plan");
    assert!(listed.len() >= 30 && listed.contains("--k"), "{listed:?}");
    let missing: Vec<&String> = listed
        .iter()
        .filter(|f| !checked.contains(f.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "plan flags without a check: {missing:?}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn every_eval_render_and_demo_flag_is_applied_or_refused() {
    let d = temp_dir("eval");
    let demo = demo();
    let paths = root().join("docs/demo-k2.json").display().to_string();
    let mut checked: BTreeSet<&str> = BTreeSet::new();
    let mut check = |flag: &'static str, ok: bool, what: &str| {
        assert!(ok, "{flag}: {what}");
        checked.insert(flag);
    };
    let base = ["eval", demo.as_str(), paths.as_str()];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        ok_json(&a)
    };
    let mc = with(&[
        "--method",
        "monte-carlo",
        "--samples",
        "500",
        "--seed",
        "3",
        "--time-limit",
        "60",
    ]);
    check("--method", mc["evaluator"] == "monte-carlo", "method");
    check(
        "--samples",
        mc["method"]["samples_requested"] == 500,
        "samples",
    );
    check("--seed", mc["method"]["seed"] == 3, "seed");
    check(
        "--time-limit",
        mc["method"]["time_limit"] == 60.0,
        "time limit",
    );
    refused(
        &[base.as_slice(), &["--samples", "5"]].concat(),
        "--method monte-carlo only",
    );
    check(
        "--time-limit",
        with(&["--time-limit", "1"])["method"]["time_limit"] == 1.0,
        "default method's time limit",
    );
    refused(
        &[
            base.as_slice(),
            &["--method", "inclusion-exclusion", "--time-limit", "1"],
        ]
        .concat(),
        "inclusion-exclusion",
    );
    check("--k", with(&["-k", "3"])["k"] == 3, "k");
    let out = d.join("e.json");
    let r = ksurv(&[base.as_slice(), &["--out", out.to_str().unwrap()]].concat());
    check("--out", r.status.success() && out.exists(), "written");
    let listed = flags_of("eval");
    assert!(
        listed.contains("--samples") && listed.contains("--k"),
        "{listed:?}"
    );
    let missing: Vec<&String> = listed
        .iter()
        .filter(|f| !checked.contains(f.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "eval flags without a check: {missing:?}"
    );

    // render
    let mut checked: BTreeSet<&str> = BTreeSet::new();
    let mut check = |flag: &'static str, ok: bool, what: &str| {
        assert!(ok, "{flag}: {what}");
        checked.insert(flag);
    };
    let (svg, png) = (d.join("r.svg"), d.join("r.png"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let r = ksurv(&[
        "render",
        &demo,
        &paths,
        "--svg",
        &s(&svg),
        "--png",
        &s(&png),
        "-k",
        "3",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    check("--svg", svg.exists(), "svg");
    check("--png", png.exists(), "png");
    check(
        "--k",
        text.contains(r#"font-size="12">3</tspan>"#),
        "Survive_3 in the title",
    );
    refused(
        &["render", &demo, "--svg", &s(&svg), "-k", "3"],
        "plan or paths file only",
    );
    let r = ksurv(&[
        "render",
        &demo,
        &paths,
        "--svg",
        &s(&svg),
        "--traps-seed",
        "9",
    ]);
    assert!(r.status.success());
    check(
        "--traps-seed",
        std::fs::read_to_string(&svg).unwrap() != text,
        "another realisation",
    );
    refused(
        &[
            "render",
            &demo,
            &paths,
            "--geojson",
            &s(&d.join("r.geojson")),
        ],
        "--geojson",
    );
    check("--geojson", true, "refused off OSM maps");
    let listed = flags_of("render");
    assert!(listed.contains("--traps-seed"), "{listed:?}");
    let missing: Vec<&String> = listed
        .iter()
        .filter(|f| !checked.contains(f.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "render flags without a check: {missing:?}"
    );

    // demo
    let out = d.join("demo");
    let r = ksurv(&["demo", "--out", out.to_str().unwrap()]);
    assert!(r.status.success());
    assert!(out.join("demo-k1.json").exists());
    assert_eq!(flags_of("demo"), BTreeSet::from(["--out".to_string()]));
    std::fs::remove_dir_all(&d).ok();
}
