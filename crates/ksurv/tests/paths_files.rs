//! Paths and plan files read as a stream (`Problem::read_paths`) give exactly what the same JSON
//! parsed in memory gives (`Problem::parse_paths` of `parse_json`), paths and errors alike, and
//! each case also has its expected answer written out here. The stream keeps only the vertex ids,
//! so plans far over the 64 MiB JSON limit read back (`round_trips.rs` in the CLI tests runs one).

use ksurv::problem::{parse_json, Problem};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A temporary folder, removed when dropped (also when a test panics).
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        let d = std::env::temp_dir().join(format!("ksurv-paths-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Reads `text` both ways; they must agree. Returns the paths or the error line.
fn both(p: &Problem, dir: &TempDir, text: &str) -> Result<Vec<Vec<u32>>, String> {
    let file = dir.0.join("paths.json");
    std::fs::write(&file, text).unwrap();
    let label = file.display().to_string();
    let streamed = p.read_paths(&file).map_err(|e| e.to_string());
    if let Ok(v) = parse_json(text.as_bytes()) {
        let parsed = p.parse_paths(&v, &label).map_err(|e| e.to_string());
        assert_eq!(
            streamed, parsed,
            "the stream and the parse differ on {text}"
        );
    }
    streamed.map_err(|e| e.replace(&format!("{label}: "), ""))
}

#[test]
fn streamed_paths_match_the_parsed_ones_and_the_expected() {
    let p = Problem::from_file(&root().join("docs/demo-problem.json")).unwrap();
    let dir = TempDir::new("match");
    let plan_text = std::fs::read_to_string(root().join("docs/demo-k1.json")).unwrap();
    let plan: serde_json::Value = serde_json::from_str(&plan_text).unwrap();
    let by_robot: Vec<Vec<u32>> = (0..p.n())
        .map(|i| {
            let path = plan["paths"]
                .as_array()
                .unwrap()
                .iter()
                .find(|q| q["robot"] == i)
                .unwrap();
            path["vertices"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap() as u32)
                .collect()
        })
        .collect();
    // The plan as written, and as a plain paths file.
    assert_eq!(both(&p, &dir, &plan_text), Ok(by_robot.clone()));
    let plain = serde_json::json!({ "paths": by_robot }).to_string();
    assert_eq!(both(&p, &dir, &plain), Ok(by_robot.clone()));
    // A plan with its paths first and its robots in reverse order is still a plan.
    let mut reversed = plan.clone();
    reversed["paths"].as_array_mut().unwrap().reverse();
    let o = reversed.as_object().unwrap();
    let mut text = format!("{{\"paths\": {}", o["paths"]);
    for (k, v) in o.iter().filter(|(k, _)| *k != "paths") {
        text.push_str(&format!(", \"{k}\": {v}"));
    }
    text.push('}');
    assert_eq!(both(&p, &dir, &text), Ok(by_robot.clone()));

    let first = serde_json::to_string(&by_robot[0]).unwrap();
    let rest: Vec<String> = by_robot[1..]
        .iter()
        .map(|q| serde_json::to_string(q).unwrap())
        .collect();
    let rest = rest.join(",");
    let cases: Vec<(String, &str)> = vec![
        (
            format!("{{\"paths\": [{first},{rest},{first}]}}"),
            "paths: has 6 paths, the problem has 5 robots",
        ),
        (
            format!("{{\"paths\": [{rest}]}}"),
            "paths: has 4 paths, the problem has 5 robots",
        ),
        (
            format!("{{\"k\": 1, \"paths\": [{first},{rest}]}}"),
            "k: unknown field (expected one of: paths)",
        ),
        ("{}".to_string(), "paths: missing required field"),
        ("[1]".to_string(), "top level: must be a JSON object"),
        (
            "{\"paths\": 3}".to_string(),
            "paths: must be a list of paths",
        ),
        (
            format!("{{\"paths\": [7,{rest}]}}"),
            "paths[0]: must be a list of vertices",
        ),
        (
            format!("{{\"paths\": [[0, 99999],{rest}]}}"),
            "paths[0][1]: vertex id 99999 is out of range",
        ),
        (
            format!(
                "{{\"survivability\": 1, \"paths\": [{{\"robot\": 0, \"vertices\": {first}}}, {{\"robot\": 0, \"vertices\": {first}}}]}}"
            ),
            "paths[1].robot: robot 0 has two paths",
        ),
        (
            format!(
                "{{\"survivability\": 1, \"paths\": [{{\"robot\": 9, \"vertices\": {first}}}]}}"
            ),
            "paths[0].robot: must be a robot index in 0..5 (got 9)",
        ),
        (
            "{\"survivability\": 1, \"paths\": [{\"robot\": 0}]}".to_string(),
            "paths[0]: a plan path needs a `vertices` list",
        ),
        (
            format!("{{\"survivability\": 1, \"paths\": [{{\"vertices\": {first}}}]}}"),
            "paths[0]: a plan path needs a `robot` field",
        ),
        (
            "{\"survivability\": 1, \"paths\": [{\"robot\": 0, \"vertices\": [[0, 0]]}]}"
                .to_string(),
            "paths[0].vertices[0]: must be a vertex id",
        ),
    ];
    for (text, want) in &cases {
        match both(&p, &dir, text) {
            Err(e) => assert!(e.starts_with(want), "{text}: got `{e}`, want `{want}`"),
            Ok(_) => panic!("{text}: accepted, want `{want}`"),
        }
    }
}

/// Repeated keys are refused at every depth, also inside the fields the stream skips.
#[test]
fn repeated_keys_are_refused_in_skipped_fields_too() {
    let p = Problem::from_file(&root().join("docs/demo-problem.json")).unwrap();
    let dir = TempDir::new("keys");
    let plan = std::fs::read_to_string(root().join("docs/demo-k1.json")).unwrap();
    for (from, to) in [
        ("\"k\": 1,", "\"k\": 1, \"k\": 1,"),
        ("\"method\": {", "\"method\": {\"seed\": 0,"),
        ("\"robot\": 0,", "\"robot\": 0, \"length\": 0,"),
    ] {
        assert!(plan.contains(from), "{from}");
        let text = plan.replacen(from, to, 1);
        let e = both(&p, &dir, &text).unwrap_err();
        assert!(e.contains("duplicate key"), "{to}: {e}");
    }
}
