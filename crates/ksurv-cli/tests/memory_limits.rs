//! The documented limits of teams, walks and outputs reached under an address-space limit
//! (`RLIMIT_AS`) of 3 GB: each run exits 0 or is refused with one `error:` line (exit 2), never
//! aborts on an allocation (134). Each prints its peak RSS (from `wait4`) with `--nocapture`.
//!
//! The small cases run in CI. The cases at the limits take seconds to a minute each in a release
//! build and are ignored: `cargo test --release -p ksurv-cli --test memory_limits --
//! --include-ignored --nocapture`.

mod support;

use std::path::{Path, PathBuf};
use std::process::Output;

/// The address-space limit: 3 GB.
const AS_LIMIT: u64 = 3_000_000_000;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A temporary folder, removed when dropped (also when a test panics).
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        let d = std::env::temp_dir().join(format!("ksurv-mem-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).display().to_string()
    }
    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> String {
        std::fs::write(self.0.join(name), bytes).unwrap();
        self.path(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs a case in the workspace root under [`AS_LIMIT`], its output in `dir`
/// ([`support::worst_case`]): exit 0 when `refused` is empty, else exit 2 with one `error:`
/// line holding every needle of `refused`; never a signal. Prints the peak RSS and time.
fn case(dir: &TempDir, what: &str, args: &[&str], refused: &[&str]) -> Output {
    support::worst_case(&root(), &dir.0, AS_LIMIT, what, args, refused).out
}

/// The demo plan's paths by robot, with robot 0's path starting by `steps` steps back and
/// forth on its first edge: a long walk that is still a valid path.
fn walk(steps: usize) -> String {
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root().join("docs/demo-k1.json")).unwrap()).unwrap();
    let mut paths: Vec<Vec<u64>> = vec![Vec::new(); 5];
    for p in plan["paths"].as_array().unwrap() {
        paths[p["robot"].as_u64().unwrap() as usize] = p["vertices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
    }
    let (a, b) = (paths[0][0], paths[0][1]);
    let mut w = vec![a];
    for _ in 0..steps / 2 {
        w.extend([b, a]);
    }
    w.extend_from_slice(&paths[0][1..]);
    paths[0] = w;
    serde_json::json!({ "paths": paths }).to_string()
}

/// `render` and `eval` of a walk of 200 001 steps (CI) and of 6 million (ignored): the picture
/// draws each distinct segment once, so memory follows the map, not the walk.
fn long_walk(steps: usize) {
    let d = TempDir::new(&format!("walk-{steps}"));
    let paths = d.write("walk.json", walk(steps));
    let (svg, png) = (d.path("walk.svg"), d.path("walk.png"));
    let p = "docs/demo-problem.json";
    let what = format!("render of a {steps}-step walk");
    case(
        &d,
        &what,
        &["render", p, &paths, "--svg", &svg, "--png", &png],
        &[],
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.len() < 1 << 20,
        "{what}: the SVG is {} bytes",
        text.len()
    );
    let what = format!("eval of a {steps}-step walk");
    case(
        &d,
        &what,
        &["eval", p, &paths, "--out", &d.path("e.json")],
        &[],
    );
}

#[test]
fn a_long_walk_renders_in_the_memory_of_its_segments() {
    long_walk(200_000);
}

#[test]
#[ignore = "large: a 6-million-vertex walk (release build: about 20 s)"]
fn a_six_million_vertex_walk_renders_under_3_gb() {
    long_walk(6_000_000);
}

/// A paths file past the path-vertex limit is refused as it streams in, naming the limit.
#[test]
#[ignore = "large: a 270 MB paths file (release build: about 30 s)"]
fn paths_past_the_vertex_limit_are_refused() {
    let d = TempDir::new("vertex-limit");
    let steps = (1usize << 27) + 2;
    let paths = d.write("walk.json", walk(steps));
    case(
        &d,
        "eval of 2^27 + 1 path vertices",
        &["eval", "docs/demo-problem.json", &paths],
        &["walk.json: paths[0][", "problem::MAX_PATH_VERTICES"],
    );
}

/// The largest explicit graph, 2^23 vertices, all at one point (a 50 MB file), with one edge:
/// `plan` answers.
#[test]
#[ignore = "large: a 50 MB explicit graph (release build: about 25 s)"]
fn the_largest_explicit_graph_at_one_point_plans_under_3_gb() {
    let d = TempDir::new("one-point");
    let n = 1usize << 23;
    let mut text = String::with_capacity(6 * n + 200);
    text.push_str(r#"{"map": {"graph": {"vertices": ["#);
    for i in 0..n {
        text.push_str(if i == 0 { "[0,0]" } else { ",[0,0]" });
    }
    text.push_str(r#"], "edges": [[0, 1]]}}, "traps": {"model": "fixed", "traps": [{"vertices": [0], "p": 0.1}]}, "robots": [{"start": 0, "goal": 1}], "k": 1}"#);
    let p = d.write("p.json", text);
    let out = d.path("plan.json");
    case(
        &d,
        "plan on 2^23 vertices at one point",
        &["plan", &p, "--time-limit", "5", "--out", &out],
        &[],
    );
}

/// `plan` of the demo with the most robots a problem may have, its output streamed.
#[test]
#[ignore = "large: a million robots (release build: about a minute)"]
fn a_million_robots_plan_under_3_gb() {
    let d = TempDir::new("million");
    case(
        &d,
        "plan of 10^6 robots",
        &[
            "plan",
            "docs/demo-problem.json",
            "--robots",
            "1000000",
            "--time-limit",
            "1",
            "--out",
            "/dev/null",
        ],
        &[],
    );
}

/// `plan` on a 1 x 4 194 304 MovingAI corridor (the cell limit), 5 robots: a 1.5 GB plan,
/// streamed to its file, then read back by `eval`.
#[test]
#[ignore = "large: a 1.5 GB plan (release build: about a minute)"]
fn the_longest_corridor_plans_and_reads_back_under_3_gb() {
    let d = TempDir::new("corridor");
    let w = 1usize << 22;
    d.write(
        "corridor.map",
        format!("type octile\nheight 1\nwidth {w}\nmap\n{}\n", ".".repeat(w)),
    );
    let problem = format!(
        r#"{{"map": {{"movingai": "corridor.map"}}, "traps": {{"model": "disc", "p": 0.004, "radius": 5}}, "robots": {{"count": 5, "start": [0, 0], "goal": [{}, 0]}}, "k": 1}}"#,
        w - 1
    );
    let p = d.write("corridor.json", problem);
    let plan = d.path("plan.json");
    case(
        &d,
        "plan on the 1 x 2^22 corridor",
        &["plan", &p, "--time-limit", "5", "--out", &plan],
        &[],
    );
    let back = d.path("back.json");
    case(
        &d,
        "eval of its plan",
        &["eval", &p, &plan, "--out", &back],
        &[],
    );
}

/// `bench merge` of a shard whose line of ksurv's own plan (drawn in Figure 5) holds a walk of
/// 33 million vertices, just under the 64 MiB line limit.
#[test]
#[ignore = "large: a 64 MiB shard line (release build: about 40 s)"]
fn a_64_mib_shard_line_merges_under_3_gb() {
    let d = TempDir::new("shard-line");
    let shard = d.path("s.jsonl");
    case(
        &d,
        "bench paper, one repetition",
        &[
            "bench", "paper", "--reps", "1", "--shard", "0/1", "--jsonl", &shard,
        ],
        &[],
    );
    let text = std::fs::read_to_string(&shard).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let others: usize = lines.iter().map(|l| l.len() + 1).sum();
    let at = lines
        .iter()
        .position(|l| l.contains("(ksurv default)"))
        .expect("the default planner's unit");
    let mut unit: serde_json::Value = serde_json::from_str(&lines[at]).unwrap();
    let path = &mut unit["trials"][0]["paths"][0];
    let p: Vec<u64> = path
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    let step = format!("{},{},", p[1], p[0]).len();
    let room = (1usize << 26) - others - 1000;
    let mut walk = vec![p[0]];
    for _ in 0..room / step {
        walk.extend([p[1], p[0]]);
    }
    walk.extend_from_slice(&p[1..]);
    *path = walk.into();
    lines[at] = unit.to_string();
    assert!(lines[at].len() <= 1 << 26);
    let big = d.write("big.jsonl", lines.join("\n") + "\n");
    case(
        &d,
        "bench merge of a 64 MiB line",
        &["bench", "merge", &big, "--out", &d.path("merged")],
        &[],
    );
    assert!(d.0.join("merged/figure5-k1.png").is_file());
}
