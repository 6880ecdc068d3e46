//! Problem flags given with a problem file override its values (`--robots`, `--start`,
//! `--goal`, `--radius`, `--p`, `--neighborhood`, `--spacing`, `--min-component`), and a flag
//! that cannot apply to the file's map or traps is refused: exit 2, one `error:` line.

mod support;
use serde_json::{json, Value};
use std::path::Path;
use support::*;

const DEMO: &str = "docs/demo-problem.json";

/// `ksurv plan DEMO --candidates 10 extra...`.
fn plan_demo(extra: &[&str]) -> Value {
    let mut args = vec!["plan", DEMO, "--candidates", "10"];
    args.extend_from_slice(extra);
    ok(&args)
}

/// Writes a problem file into `dir` and returns its path.
fn problem(dir: &Path, name: &str, v: Value) -> String {
    write(dir, name, v.to_string())
}

/// A 6x6 open grid problem with the given traps and robots.
fn grid_problem(dir: &Path, name: &str, traps: Value, robots: Value) -> String {
    let rows = vec!["......"; 6];
    problem(
        dir,
        name,
        json!({"map": {"grid": rows}, "traps": traps, "robots": robots, "k": 1}),
    )
}

/// [`grid_problem`] with two robots from `[0, 0]` to `[5, 5]`.
fn two_robots(dir: &Path, name: &str, traps: Value) -> String {
    grid_problem(
        dir,
        name,
        traps,
        json!({"count": 2, "start": [0, 0], "goal": [5, 5]}),
    )
}

/// A straight 6-node road along latitude 51 (about 70 m between nodes), as OSM XML.
const ROAD_OSM: &str = r#"<osm version="0.6">
  <node id="1" lat="51.0" lon="14.000"/><node id="2" lat="51.0" lon="14.001"/>
  <node id="3" lat="51.0" lon="14.002"/><node id="4" lat="51.0" lon="14.003"/>
  <node id="5" lat="51.0" lon="14.004"/><node id="6" lat="51.0" lon="14.005"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="5"/><nd ref="6"/>
    <tag k="highway" v="primary"/></way>
</osm>"#;

fn osm_problem(dir: &Path) -> String {
    write(dir, "road.osm", ROAD_OSM);
    problem(
        dir,
        "osm.json",
        json!({"map": {"osm": "road.osm"},
               "traps": {"model": "disc", "radius": 30, "p": 0.01},
               "robots": {"count": 2, "start": [14.0, 51.0], "goal": [14.005, 51.0]},
               "k": 1}),
    )
}

#[test]
fn robots_overrides_the_count_of_the_file() {
    let p = plan_demo(&["--robots", "8"]);
    assert_eq!(p["n"], 8);
    assert_eq!(paths(&p).len(), 8);
    for i in 0..8 {
        let c = coords(&p, i);
        assert_eq!((c[0], *c.last().unwrap()), ([0.0, 0.0], [49.0, 49.0]));
    }
    assert_eq!(plan_demo(&[])["n"], 5, "the file's count without the flag");
    // -k applies after the new count.
    let p = plan_demo(&["--robots", "3", "-k", "2"]);
    assert_eq!((p["n"].as_u64(), p["k"].as_u64()), (Some(3), Some(2)));
    refused(
        &["plan", DEMO, "--robots", "3", "-k", "4"],
        &["<flags>", "--k", "outside 1..3"],
    );
    refused(
        &["plan", DEMO, "--robots", "0"],
        &["--robots", "at least 1"],
    );
}

#[test]
fn robots_with_a_robot_list_needs_one_pair() {
    let dir = temp_dir("list");
    let disc = json!({"model": "disc", "radius": 1, "p": 0.01});
    let same = grid_problem(
        &dir,
        "same.json",
        disc.clone(),
        json!([{"start": [0, 0], "goal": [5, 5]}, {"start": [0, 0], "goal": [5, 5]}]),
    );
    let p = ok(&["plan", &same, "--robots", "3", "--candidates", "10"]);
    assert_eq!(p["n"], 3);
    let two = grid_problem(
        &dir,
        "two.json",
        disc,
        json!([{"start": [0, 0], "goal": [5, 5]}, {"start": [0, 5], "goal": [5, 0]}]),
    );
    refused(
        &["plan", &two, "--robots", "3"],
        &[
            &two,
            ": robots: ",
            "--robots 3",
            "robots[1]",
            "--start and --goal",
        ],
    );
    // Only one of the two replaced: the goals still differ.
    refused(
        &["plan", &two, "--robots", "3", "--start", "1,1"],
        &["robots[1]"],
    );
    // Both replaced: 3 robots with the flags' pair.
    let p = ok(&[
        "plan",
        &two,
        "--robots",
        "3",
        "--start",
        "1,1",
        "--goal",
        "4,4",
        "--candidates",
        "10",
    ]);
    assert_eq!(p["n"], 3);
    for i in 0..3 {
        let c = coords(&p, i);
        assert_eq!((c[0], *c.last().unwrap()), ([1.0, 1.0], [4.0, 4.0]));
    }
}

#[test]
fn start_and_goal_replace_every_robots() {
    let p = plan_demo(&["--start", "2,3", "--goal", "40,40"]);
    assert_eq!(p["n"], 5);
    for i in 0..5 {
        let c = coords(&p, i);
        assert_eq!((c[0], *c.last().unwrap()), ([2.0, 3.0], [40.0, 40.0]));
    }
    // A robot list: every start replaced, the goals kept.
    let dir = temp_dir("start");
    let two = grid_problem(
        &dir,
        "two.json",
        json!({"model": "disc", "radius": 1, "p": 0.01}),
        json!([{"start": [0, 0], "goal": [5, 5]}, {"start": [0, 5], "goal": [5, 0]}]),
    );
    let p = ok(&["plan", &two, "--start", "2,2", "--candidates", "10"]);
    assert_eq!(coords(&p, 0)[0], [2.0, 2.0]);
    assert_eq!(coords(&p, 1)[0], [2.0, 2.0]);
    assert_eq!(*coords(&p, 0).last().unwrap(), [5.0, 5.0]);
    assert_eq!(*coords(&p, 1).last().unwrap(), [5.0, 0.0]);
}

#[test]
fn radius_and_p_override_the_disc_model() {
    let base = survivability(&plan_demo(&[]));
    // The file's own values change nothing.
    assert_eq!(
        survivability(&plan_demo(&["--radius", "5", "--p", "0.004"])),
        base
    );
    let small = survivability(&plan_demo(&["--radius", "1"]));
    let large = survivability(&plan_demo(&["--radius", "8"]));
    assert!(small > base && base > large, "{small} {base} {large}");
    let rare = survivability(&plan_demo(&["--p", "0.001"]));
    let often = survivability(&plan_demo(&["--p", "0.01"]));
    assert!(rare > base && base > often, "{rare} {base} {often}");
    // No trap at all: every robot survives.
    assert_eq!(survivability(&plan_demo(&["--p", "0"])), 1.0);
    refused(&["plan", DEMO, "--p", "1.5"], &["<flags>", "--p", "[0, 1]"]);
    refused(
        &["plan", DEMO, "--radius=-1"],
        &["--radius", "non-negative"],
    );
}

#[test]
fn radius_sets_the_mean_radius_of_variable_discs() {
    let dir = temp_dir("vdisc");
    let file = two_robots(
        &dir,
        "v.json",
        json!({"model": "variable-disc", "mean_radius": 0.5, "p": 0.01}),
    );
    let run = |extra: &[&str]| {
        let mut args = vec!["plan", &file, "--candidates", "10"];
        args.extend_from_slice(extra);
        survivability(&ok(&args))
    };
    let (base, wide) = (run(&[]), run(&["--radius", "3"]));
    assert!(base > wide, "{base} {wide}");
    assert_eq!(run(&["--radius", "0.5"]), base);
    assert!(run(&["--p", "0.001"]) > base);
}

#[test]
fn radius_and_p_are_refused_for_explicit_trap_lists() {
    let dir = temp_dir("fixed");
    let fixed = two_robots(
        &dir,
        "fixed.json",
        json!({"model": "fixed", "traps": [{"vertices": [[2, 2]], "p": 0.5}]}),
    );
    ok(&["plan", &fixed, "--candidates", "10"]);
    for flag in ["--radius", "--p"] {
        refused(
            &["plan", &fixed, flag, "0.5"],
            &["<flags>", flag, &fixed, "explicit `fixed` list"],
        );
    }
    let variable = two_robots(
        &dir,
        "variable.json",
        json!({"model": "variable", "traps": [{"shapes": [{"vertices": [[2, 2]], "p": 0.5}]}]}),
    );
    refused(&["plan", &variable, "--radius", "1"], &["`variable` list"]);
}

/// Does some step of the path move diagonally?
fn has_diagonal(c: &[[f64; 2]]) -> bool {
    c.windows(2)
        .any(|w| w[0][0] != w[1][0] && w[0][1] != w[1][1])
}

#[test]
fn neighborhood_overrides_the_grid_and_is_refused_elsewhere() {
    let four = plan_demo(&[]);
    let eight = plan_demo(&["--neighborhood", "8"]);
    assert!((0..5).all(|i| !has_diagonal(&coords(&four, i))));
    assert!((0..5).all(|i| has_diagonal(&coords(&eight, i))));
    refused(
        &["plan", DEMO, "--neighborhood", "6"],
        &["map.neighborhood", "4 or 8"],
    );
    let dir = temp_dir("neighborhood");
    let osm = osm_problem(&dir);
    refused(
        &["plan", &osm, "--neighborhood", "8"],
        &["<flags>", "--neighborhood", &osm, "an OSM map"],
    );
    let graph = problem(
        &dir,
        "graph.json",
        json!({"map": {"graph": {"vertices": [[0, 0], [1, 0]], "edges": [[0, 1]]}},
               "traps": {"model": "disc", "radius": 1, "p": 0.1},
               "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1}),
    );
    ok(&["plan", &graph, "--candidates", "10"]);
    refused(
        &["plan", &graph, "--neighborhood", "4"],
        &["--neighborhood", "an explicit graph"],
    );
}

#[test]
fn spacing_overrides_the_osm_spacing_and_is_refused_elsewhere() {
    let dir = temp_dir("spacing");
    let osm = osm_problem(&dir);
    let run = |spacing: Option<&str>| {
        let mut args = vec!["plan", &osm, "--candidates", "10"];
        if let Some(s) = spacing {
            args.extend_from_slice(&["--spacing", s]);
        }
        paths(&ok(&args))[0].len()
    };
    // 5 edges of 69.98 m: 6 vertices, then 2 pieces per edge at 50 m, 7 at 10 m.
    assert_eq!(run(None), 6);
    assert_eq!(run(Some("50")), 11);
    assert_eq!(run(Some("10")), 36);
    refused(
        &["plan", &osm, "--spacing", "0"],
        &["--spacing", "positive"],
    );
    refused(
        &["plan", DEMO, "--spacing", "10"],
        &[
            "<flags>",
            "--spacing",
            DEMO,
            "only OSM maps",
            "an inline grid",
        ],
    );
    refused(
        &["plan", DEMO, "--min-component", "10"],
        &["--min-component", DEMO],
    );
    // A ROS map: a 4x4 free image.
    let mut pgm = b"P5 4 4 255\n".to_vec();
    pgm.extend([254u8; 16]);
    std::fs::write(dir.join("m.pgm"), pgm).unwrap();
    write(
        &dir,
        "m.yaml",
        "image: m.pgm\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let ros = problem(
        &dir,
        "ros.json",
        json!({"map": {"ros": "m.yaml"}, "traps": {"model": "disc", "radius": 1, "p": 0.01},
               "robots": {"count": 1, "start": [0.5, 0.5], "goal": [3.5, 3.5]}, "k": 1}),
    );
    ok(&["plan", &ros, "--candidates", "10"]);
    refused(
        &["plan", &ros, "--spacing", "10"],
        &["--spacing", "a ROS map"],
    );
    // ... where --neighborhood applies.
    let p = ok(&["plan", &ros, "--candidates", "10", "--neighborhood", "8"]);
    assert!(has_diagonal(&coords(&p, 0)));
}

#[test]
fn flags_alone_still_build_the_problem() {
    let p = ok(&[
        "plan",
        "--map",
        "data/osm/monaco.osm.gz",
        "--start",
        "7.4193681,43.7324543",
        "--goal",
        "7.4221017,43.7329303",
        "--candidates",
        "10",
    ]);
    assert_eq!((p["n"].as_u64(), p["k"].as_u64()), (Some(5), Some(1)));
    refused(
        &["plan", "--map", "data/osm/monaco.osm.gz", "--start", "1"],
        &["--goal", "required with --map"],
    );
    refused(
        &[
            "plan",
            "--map",
            "data/osm/monaco.osm.gz",
            "--start",
            "1",
            "--goal",
            "2",
            "--neighborhood",
            "8",
        ],
        &["--neighborhood", "the --map file", "an OSM map"],
    );
    refused(
        &["plan", DEMO, "--map", "data/osm/monaco.osm.gz"],
        &["--map", "not both"],
    );
}
