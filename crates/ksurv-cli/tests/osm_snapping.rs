//! OSM maps keep the main road network: small components are dropped (`map.min_component`,
//! `--min-component`), starts and goals snap jointly into one component, each path reports how
//! far its endpoints were snapped (`"snap": {"start_m", "goal_m"}`), and a far snap is noted
//! on stderr.

mod support;
use serde_json::{json, Value};
use std::path::Path;
use support::*;

/// Mean Earth radius (ksurv's), metres.
const R: f64 = 6_371_008.8;

fn haversine(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (la1, la2) = (a[1].to_radians(), b[1].to_radians());
    let h = ((la2 - la1) / 2.0).sin().powi(2)
        + la1.cos() * la2.cos() * ((b[0] - a[0]).to_radians() / 2.0).sin().powi(2);
    2.0 * R * h.sqrt().asin()
}

/// A 6-node main road along latitude 51 (lon 14.000..14.005) and, 11 m north of its node 3,
/// a 2-node footway fragment.
const FRAGMENT_OSM: &str = r#"<osm version="0.6">
  <node id="1" lat="51.0" lon="14.000"/><node id="2" lat="51.0" lon="14.001"/>
  <node id="3" lat="51.0" lon="14.002"/><node id="4" lat="51.0" lon="14.003"/>
  <node id="5" lat="51.0" lon="14.004"/><node id="6" lat="51.0" lon="14.005"/>
  <node id="100" lat="51.0001" lon="14.002"/><node id="101" lat="51.00015" lon="14.0021"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="5"/><nd ref="6"/>
    <tag k="highway" v="primary"/></way>
  <way id="11"><nd ref="100"/><nd ref="101"/><tag k="highway" v="footway"/></way>
</osm>"#;

/// A start 3.3 m from the fragment and 7.8 m from the main road's node 3.
const START: [f64; 2] = [14.002, 51.00007];
const GOAL: [f64; 2] = [14.005, 51.0];

fn problem(dir: &Path, map: Value, start: [f64; 2], goal: [f64; 2]) -> String {
    write(
        dir,
        "problem.json",
        json!({"map": map, "traps": {"model": "disc", "radius": 30, "p": 0.01},
                "robots": {"count": 2, "start": start, "goal": goal}, "k": 1})
        .to_string(),
    )
}

fn snap(plan: &Value, i: usize) -> (f64, f64) {
    let s = &plan["paths"][i]["snap"];
    (
        s["start_m"].as_f64().unwrap(),
        s["goal_m"].as_f64().unwrap(),
    )
}

#[test]
fn an_endpoint_next_to_a_fragment_plans_on_the_main_network() {
    let dir = temp_dir("fragment");
    write(&dir, "f.osm", FRAGMENT_OSM);
    let want = haversine(START, [14.002, 51.0]);
    assert!((want - 7.7836).abs() < 1e-3, "{want}");
    // The default drops the fragment; min_component 0 keeps it, and joint snapping avoids it.
    for (map, fragment_kept) in [
        (json!({"osm": "f.osm"}), false),
        (json!({"osm": "f.osm", "min_component": 0}), true),
    ] {
        let file = problem(&dir, map, START, GOAL);
        let geojson = dir.join("plan.geojson").display().to_string();
        let plan = ok(&["plan", &file, "--candidates", "10", "--geojson", &geojson]);
        for i in 0..2 {
            let (s, g) = snap(&plan, i);
            assert!((s - want).abs() < 1e-3, "start moved {s} m, want {want}");
            assert_eq!(g, 0.0);
            // On the main road from node 3 to node 6, with consistent ids and coordinates.
            let c = coords(&plan, i);
            assert_eq!(c.len(), 4);
            for (j, p) in c.iter().enumerate() {
                assert!((p[0] - (14.002 + 0.001 * j as f64)).abs() < 1e-9 && p[1] == 51.0);
            }
            // Vertices are numbered in OSM node order: the fragment's come after the road's.
            assert_eq!(paths(&plan)[i], vec![2, 3, 4, 5]);
            let gj: Value =
                serde_json::from_str(&std::fs::read_to_string(&geojson).unwrap()).unwrap();
            let line = &gj["features"][i]["geometry"]["coordinates"];
            assert_eq!(line.as_array().unwrap().len(), 4);
            assert_eq!(line[0], json!(c[0]));
        }
        // Endpoints given as ids are not snapped.
        let plain = ok(&[
            "plan",
            &file,
            "--candidates",
            "10",
            "--start",
            "2",
            "--goal",
            "5",
        ]);
        assert!(plain["paths"][0].get("snap").is_none(), "{plain}");
        if fragment_kept {
            assert_eq!(paths(&plain)[0], vec![2, 3, 4, 5]);
        }
    }
    // The flag overrides the file, and vertex ids follow the kept graph: id 6 is the fragment's
    // first node only when it is kept.
    let file = problem(&dir, json!({"osm": "f.osm"}), START, GOAL);
    refused(
        &["plan", &file, "--start", "6", "--goal", "5"],
        &["robots.start", "out of range"],
    );
    refused(
        &[
            "plan",
            &file,
            "--start",
            "6",
            "--goal",
            "5",
            "--min-component",
            "0",
        ],
        &["robots[0].goal", "different components"],
    );
}

#[test]
fn a_far_snap_is_noted_on_stderr() {
    let dir = temp_dir("far");
    write(&dir, "f.osm", FRAGMENT_OSM);
    // Within the 50 m tolerance (no spacing): no note.
    let file = problem(&dir, json!({"osm": "f.osm"}), START, GOAL);
    ok(&["plan", &file, "--candidates", "10"]);
    // More than a 5 m spacing: one note.
    let (_, stderr) = ok_with_stderr(&["plan", &file, "--candidates", "10", "--spacing", "5"]);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("note: ")
            && stderr.contains("robot 0's start")
            && stderr.contains("5 m"),
        "{stderr}"
    );
    // A start 9 000 km away, in the southern hemisphere.
    let away = [14.002, -30.0];
    let file = problem(&dir, json!({"osm": "f.osm"}), away, GOAL);
    let (plan, stderr) = ok_with_stderr(&["plan", &file, "--candidates", "10"]);
    let (s, _) = snap(&plan, 0);
    let want = haversine(away, [14.002, 51.0]);
    assert!(want > 9.0e6 && (s - want).abs() < 1e-3, "{s} vs {want}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("note: ") && stderr.contains("2 robot(s)"),
        "{stderr}"
    );
}

/// Two 3-node roads 7 km apart.
const TWO_NETWORKS_OSM: &str = r#"<osm version="0.6">
  <node id="1" lat="51.0" lon="14.000"/><node id="2" lat="51.0" lon="14.001"/>
  <node id="3" lat="51.0" lon="14.002"/>
  <node id="4" lat="51.0" lon="14.100"/><node id="5" lat="51.0" lon="14.101"/>
  <node id="6" lat="51.0" lon="14.102"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><tag k="highway" v="primary"/></way>
  <way id="11"><nd ref="4"/><nd ref="5"/><nd ref="6"/><tag k="highway" v="primary"/></way>
</osm>"#;

#[test]
fn truly_separate_networks_are_refused() {
    let dir = temp_dir("separate");
    write(&dir, "two.osm", TWO_NETWORKS_OSM);
    let file = problem(
        &dir,
        json!({"osm": "two.osm", "min_component": 3}),
        [14.0, 51.0],
        [14.102, 51.0],
    );
    refused(
        &["plan", &file, "--candidates", "10"],
        &[
            &file,
            "robots[0].goal",
            "unreachable",
            "different components",
        ],
    );
    // With the default, the second network is a dropped fragment: the goal snaps onto the
    // first, 7 km away, with a note.
    let (plan, stderr) = ok_with_stderr(&[
        "plan",
        &file,
        "--candidates",
        "10",
        "--min-component",
        "200",
    ]);
    let (_, g) = snap(&plan, 0);
    assert!(
        (g - haversine([14.102, 51.0], [14.002, 51.0])).abs() < 1e-3,
        "{g}"
    );
    assert!(
        stderr.starts_with("note: ") && stderr.lines().count() == 1,
        "{stderr}"
    );
}

#[test]
fn monaco_main_roads_at_spacing_20() {
    // A start on the Bretelle (primary) whose nearest vertex at spacing 20 is a 5-node flight of
    // steps, and a goal on Boulevard d'Italie: before component filtering and joint snapping,
    // "goal vertex 58 is unreachable from start vertex 2859 (different components)".
    let start = "7.42114505,43.737253275";
    let goal = "7.4321651,43.747839";
    for min in ["200", "0"] {
        let plan = ok(&[
            "plan",
            "--map",
            "data/osm/monaco.osm.gz",
            "--spacing",
            "20",
            "--start",
            start,
            "--goal",
            goal,
            "--robots",
            "3",
            "--radius",
            "20",
            "--p",
            "0.001",
            "--candidates",
            "10",
            "--min-component",
            min,
        ]);
        assert_eq!(plan["n"], 3);
        let (s, g) = snap(&plan, 0);
        assert!((s - 9.128).abs() < 0.01 && g < 1e-3, "{s} {g}");
        assert!(plan["paths"][0]["length"].as_f64().unwrap() > 1000.0);
    }
}
