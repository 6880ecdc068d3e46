//! Adversarial inputs for the built `ksurv` binary.
//!
//! Every case here is input a user (or an attacker) could hand to `ksurv`: truncated files of
//! every format, headers that lie about their size, out-of-range numbers in every numeric
//! field, vertex ids out of range, empty maps, degenerate problems (a start equal to its goal)
//! and requests over the documented limits (10 000 robots, n = 25 with the exact evaluator).
//! The documented contract for invalid input is checked on each one: exit status 2, nothing on
//! stdout, and exactly one stderr line, beginning `error:` and naming the offending file (or
//! `<flags>`). Every run has a deadline, so a hang fails the test instead of blocking it, and a
//! panic (exit status 101) fails it with the panic message.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a single `ksurv` run may take (debug build, 2 shared cores).
const DEADLINE: Duration = Duration::from_secs(120);

/// The maps shipped in the repository's `data/` folder.
fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

/// A temporary directory that is removed, with everything in it, when it is dropped: at the
/// end of the test, and also when the test panics (unwinding drops it).
struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A fresh, empty temporary directory for one test, removed when the returned guard drops.
fn temp_dir(tag: &str) -> TempDir {
    let d = std::env::temp_dir().join(format!("ksurv-adv-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    TempDir(d)
}

fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p.display().to_string()
}

/// The outcome of one run.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs `ksurv args` with stdout and stderr going to files (so a large output cannot block on a
/// full pipe) and kills it after [`DEADLINE`].
fn ksurv(args: &[&str]) -> Run {
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let id = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = temp_dir(&format!("out-{id}"));
    let (out_p, err_p) = (dir.join(format!("{id}.out")), dir.join(format!("{id}.err")));
    let mut child = Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_p).unwrap())
        .stderr(std::fs::File::create(&err_p).unwrap())
        .spawn()
        .expect("spawn ksurv");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            panic!("ksurv {args:?} hung: killed after {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let run = Run {
        code: status.code(),
        stdout: String::from_utf8_lossy(&std::fs::read(&out_p).unwrap()).into_owned(),
        stderr: String::from_utf8_lossy(&std::fs::read(&err_p).unwrap()).into_owned(),
    };
    drop(dir);
    assert_ne!(
        run.code,
        Some(101),
        "ksurv {args:?} panicked: {}",
        run.stderr
    );
    run
}

/// Checks the documented invalid-input behaviour: exit 2, empty stdout, exactly one stderr line
/// starting with `error:` that contains `names` (the file or `<flags>`) and every needle.
fn expect_error(case: &str, args: &[&str], names: &str, needles: &[&str]) -> String {
    let r = ksurv(args);
    assert_eq!(
        r.code,
        Some(2),
        "{case}: exit status {:?}, stderr: {}",
        r.code,
        r.stderr
    );
    assert!(
        r.stdout.is_empty(),
        "{case}: stdout should be empty, got {}",
        r.stdout
    );
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{case}: want one stderr line, got {:?}",
        r.stderr
    );
    assert!(
        lines[0].starts_with("error: "),
        "{case}: stderr line {:?}",
        lines[0]
    );
    assert!(
        lines[0].contains(names),
        "{case}: error line {:?} does not name {names:?}",
        lines[0]
    );
    for n in needles {
        assert!(
            lines[0].contains(n),
            "{case}: error line {:?} lacks {n:?}",
            lines[0]
        );
    }
    lines[0].to_string()
}

/// Checks a successful run and returns its stdout as JSON.
fn expect_ok(case: &str, args: &[&str]) -> serde_json::Value {
    let r = ksurv(args);
    assert_eq!(
        r.code,
        Some(0),
        "{case}: exit status {:?}, stderr: {}",
        r.code,
        r.stderr
    );
    serde_json::from_str(&r.stdout)
        .unwrap_or_else(|e| panic!("{case}: stdout is not JSON ({e}): {}", r.stdout))
}

/// Either a success (exit 0) or a well-formed input error naming `names`: for values that are
/// legal but extreme (a radius of 1e308), where both outcomes are acceptable but a panic or a
/// malformed error is not.
fn expect_ok_or_error(case: &str, args: &[&str], names: &str) {
    let r = ksurv(args);
    match r.code {
        Some(0) => {}
        Some(2) => {
            let lines: Vec<&str> = r.stderr.lines().collect();
            assert!(
                lines.len() == 1 && lines[0].starts_with("error: ") && lines[0].contains(names),
                "{case}: malformed error {:?}",
                r.stderr
            );
        }
        c => panic!("{case}: exit status {c:?}, stderr: {}", r.stderr),
    }
}

/// A one-robot problem on `map` (a JSON map object) with start = goal = vertex 0, and the
/// matching one-vertex paths file.
fn vertex0_problem(dir: &Path, map: &str) -> (String, String) {
    let problem = format!(
        r#"{{"map": {map}, "traps": {{"model": "disc", "radius": 1, "p": 0.01}},
            "robots": [{{"start": 0, "goal": 0}}], "k": 1}}"#
    );
    (
        write(dir, "problem.json", problem),
        write(dir, "paths.json", r#"{"paths": [[0]]}"#),
    )
}

/// Copies `src` into `dir` truncated to `len` bytes, runs `ksurv eval` on a problem whose map is
/// `map_json(copied path)`, and expects an input error naming the copied file.
fn truncated_map_case(
    dir: &Path,
    src: &Path,
    name: &str,
    len: usize,
    map_json: &dyn Fn(&str) -> String,
) {
    let bytes = std::fs::read(src).expect("map in data/");
    let path = write(dir, name, &bytes[..len.min(bytes.len())]);
    let (problem, paths) = vertex0_problem(dir, &map_json(&path));
    let case = format!("{name} truncated to {len} of {} bytes", bytes.len());
    expect_error(&case, &["eval", &problem, &paths], name, &[]);
}

/// Offsets at which to truncate a file of `len` bytes: the very start, inside a small header,
/// the middle, and just before the end.
fn offsets(len: usize, near_end: usize) -> Vec<usize> {
    vec![0, 3, len / 3, len / 2, len - near_end]
}

/// The full (untruncated) file must load: a control, so that the truncation cases cannot pass
/// only because the problem around them is wrong.
fn full_map_loads(dir: &Path, map: &str) {
    let (problem, paths) = vertex0_problem(dir, map);
    let out = expect_ok(&format!("full map {map}"), &["eval", &problem, &paths]);
    assert_eq!(out["n"], 1);
}

#[test]
fn truncated_movingai() {
    let dir = temp_dir("trunc-movingai");
    let src = data().join("movingai/maze-32-32-2.map");
    let len = std::fs::metadata(&src).unwrap().len() as usize;
    let map = |p: &str| format!(r#"{{"movingai": {p:?}}}"#);
    full_map_loads(&dir, &map(&src.display().to_string()));
    // 40 bytes before the end cuts the last row (rows are 33 bytes long).
    for off in offsets(len, 40) {
        truncated_map_case(&dir, &src, "maze.map", off, &map);
    }
}

#[test]
fn truncated_ros_yaml_and_pgm() {
    let dir = temp_dir("trunc-ros");
    let yaml_src = data().join("ros/nav2/depot.yaml");
    let pgm_src = data().join("ros/nav2/depot.pgm");
    let yaml = std::fs::read(&yaml_src).unwrap();
    let pgm = std::fs::read(&pgm_src).unwrap();
    let map = |p: &str| format!(r#"{{"ros": {p:?}}}"#);
    // A YAML cut before its last key misses a required key (`free_thresh`).
    for off in [0, 3, yaml.len() / 2, yaml.len() - 20] {
        write(&dir, "depot.pgm", &pgm);
        truncated_map_case(&dir, &yaml_src, "depot.yaml", off, &map);
    }
    // The full YAML with a truncated image: the error names the image.
    let yaml_path = write(&dir, "depot.yaml", &yaml);
    full_map_loads(&dir, &map(&yaml_path));
    for off in [0, 2, 8, 15, pgm.len() / 2, pgm.len() - 1] {
        write(&dir, "depot.pgm", &pgm[..off]);
        let (problem, paths) = vertex0_problem(&dir, &map(&yaml_path));
        let case = format!("depot.pgm truncated to {off} of {} bytes", pgm.len());
        expect_error(&case, &["eval", &problem, &paths], "depot.pgm", &[]);
    }
}

#[test]
fn truncated_osm_xml() {
    let dir = temp_dir("trunc-osm");
    let src = data().join("osm/bautzen.osm");
    let len = std::fs::metadata(&src).unwrap().len() as usize;
    let map = |p: &str| format!(r#"{{"osm": {p:?}}}"#);
    full_map_loads(&dir, &map(&src.display().to_string()));
    for off in offsets(len, 10) {
        truncated_map_case(&dir, &src, "bautzen.osm", off, &map);
    }
}

#[test]
fn truncated_osm_gz() {
    let dir = temp_dir("trunc-gz");
    let src = data().join("osm/monaco.osm.gz");
    let len = std::fs::metadata(&src).unwrap().len() as usize;
    let map = |p: &str| format!(r#"{{"osm": {p:?}}}"#);
    full_map_loads(&dir, &map(&src.display().to_string()));
    // 4 bytes before the end cuts the gzip trailer (its ISIZE field).
    for off in offsets(len, 4) {
        truncated_map_case(&dir, &src, "monaco.osm.gz", off, &map);
    }
}

#[test]
fn truncated_osm_pbf() {
    let dir = temp_dir("trunc-pbf");
    let src = data().join("osm/andorra.osm.pbf");
    let len = std::fs::metadata(&src).unwrap().len() as usize;
    let map = |p: &str| format!(r#"{{"osm": {p:?}}}"#);
    full_map_loads(&dir, &map(&src.display().to_string()));
    for off in [0, 3, 20, len / 3, len / 2, len - 1] {
        truncated_map_case(&dir, &src, "andorra.osm.pbf", off, &map);
    }
}

const GOOD_PROBLEM: &str = r#"{
  "map": {"grid": ["...", ".@.", "..."], "neighborhood": 4},
  "traps": {"model": "disc", "radius": 1, "p": 0.1},
  "robots": {"count": 2, "start": [0, 0], "goal": [2, 2]},
  "k": 1
}"#;

const GOOD_PATHS: &str = r#"{"paths": [[[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]], [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2]]]}"#;

#[test]
fn truncated_problem_and_paths_json() {
    let dir = temp_dir("trunc-json");
    let good_problem = write(&dir, "good-problem.json", GOOD_PROBLEM);
    let good_paths = write(&dir, "good-paths.json", GOOD_PATHS);
    expect_ok("control", &["eval", &good_problem, &good_paths]);
    for off in offsets(GOOD_PROBLEM.len(), 1) {
        let p = write(&dir, "cut-problem.json", &GOOD_PROBLEM[..off]);
        let case = format!("problem truncated to {off}");
        expect_error(&case, &["eval", &p, &good_paths], "cut-problem.json", &[]);
        expect_error(&case, &["plan", &p], "cut-problem.json", &[]);
    }
    for off in offsets(GOOD_PATHS.len(), 1) {
        let p = write(&dir, "cut-paths.json", &GOOD_PATHS[..off]);
        let case = format!("paths truncated to {off}");
        expect_error(&case, &["eval", &good_problem, &p], "cut-paths.json", &[]);
    }
}

#[test]
fn lying_movingai_headers() {
    let dir = temp_dir("lying-movingai");
    let cases = [
        (
            "height 2000000000",
            "type octile\nheight 2000000000\nwidth 4\nmap\n....\n",
        ),
        (
            "2000000000 squared",
            "type octile\nheight 2000000000\nwidth 2000000000\nmap\n....\n",
        ),
        (
            "usize overflow",
            "type octile\nheight 99999999999999999999999\nwidth 4\nmap\n....\n",
        ),
        (
            "negative height",
            "type octile\nheight -1\nwidth 4\nmap\n....\n",
        ),
        ("height 0", "type octile\nheight 0\nwidth 0\nmap\n"),
        (
            "fewer rows",
            "type octile\nheight 3\nwidth 4\nmap\n....\n....\n",
        ),
        (
            "more rows",
            "type octile\nheight 1\nwidth 4\nmap\n....\n....\n",
        ),
        (
            "short row",
            "type octile\nheight 2\nwidth 4\nmap\n....\n..\n",
        ),
        ("no map line", "type octile\nheight 1\nwidth 4\n....\n"),
        ("binary", "\u{0}\u{1}\u{2}\u{ff}"),
    ];
    for (case, text) in cases {
        let path = write(&dir, "lie.map", text);
        let (problem, paths) = vertex0_problem(&dir, &format!(r#"{{"movingai": {path:?}}}"#));
        expect_error(case, &["eval", &problem, &paths], "lie.map", &[]);
        // The same file given by flags.
        expect_error(
            case,
            &["plan", "--map", &path, "--start", "0", "--goal", "0"],
            "lie.map",
            &[],
        );
    }
}

#[test]
fn lying_pgm_headers() {
    let dir = temp_dir("lying-pgm");
    let yaml = "image: lie.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
                occupied_thresh: 0.65\nfree_thresh: 0.25\n";
    let yaml_path = write(&dir, "lie.yaml", yaml);
    let mut cases: Vec<(&str, Vec<u8>)> = vec![
        ("P5 2e9 x 2e9", b"P5 2000000000 2000000000 255\n".to_vec()),
        ("P5 4 x 2e9", b"P5 4 2000000000 255\n".to_vec()),
        ("P2 2e9 x 1", b"P2 2000000000 1 255\n0 0 0\n".to_vec()),
        (
            "u64 overflow",
            b"P5 99999999999999999999999 1 255\n\xfe".to_vec(),
        ),
        ("maxval 0", b"P5 2 2 0\n\xfe\xfe\xfe\xfe".to_vec()),
        ("maxval 65536", b"P5 1 1 65536\n\xfe\xfe".to_vec()),
        ("negative width", b"P5 -2 2 255\n\xfe\xfe\xfe\xfe".to_vec()),
        ("0 x 0", b"P5 0 0 255\n".to_vec()),
        ("P2 sample over maxval", b"P2 2 1 255\n254 300\n".to_vec()),
        ("P2 too few samples", b"P2 2 2 255\n254 254 254\n".to_vec()),
        ("not an image", b"hello".to_vec()),
        ("PNG magic only", b"\x89PNG\r\n\x1a\n".to_vec()),
    ];
    // A 16-bit P5 header with only 8-bit data.
    cases.push((
        "16-bit short data",
        b"P5 2 2 65535\n\xff\xff\xff\xff".to_vec(),
    ));
    for (case, bytes) in cases {
        write(&dir, "lie.pgm", &bytes);
        let (problem, paths) = vertex0_problem(&dir, &format!(r#"{{"ros": {yaml_path:?}}}"#));
        expect_error(case, &["eval", &problem, &paths], "lie.pgm", &[]);
    }
}

#[test]
fn lying_osm_files() {
    let dir = temp_dir("lying-osm");
    // A PBF whose first blob header claims a 2 GiB blob.
    let mut pbf = vec![0, 0, 0, 17, 0x0a, 0x09];
    pbf.extend_from_slice(b"OSMHeader");
    pbf.extend_from_slice(&[0x18, 0xff, 0xff, 0xff, 0xff, 0x07]);
    // A PBF whose blob header length prefix claims 2 GiB.
    let mut pbf_len = vec![0x7f, 0xff, 0xff, 0xff, 0x0a, 0x09];
    pbf_len.extend_from_slice(b"OSMHeader");
    let node = |lat: &str, lon: &str| {
        format!(
            r#"<osm version="0.6"><node id="1" lat="{lat}" lon="{lon}"/><node id="2" lat="51" lon="14"/>
               <way id="3"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/></way></osm>"#
        )
    };
    let cases: Vec<(&str, &str, Vec<u8>)> = vec![
        ("huge blob", "lie.osm.pbf", pbf),
        ("huge blob header", "lie.osm.pbf", pbf_len),
        ("lat NaN", "lie.osm", node("NaN", "14").into_bytes()),
        ("lat inf", "lie.osm", node("inf", "14").into_bytes()),
        ("lat 1e999", "lie.osm", node("1e999", "14").into_bytes()),
        ("lat 91", "lie.osm", node("91", "14").into_bytes()),
        ("lon -181", "lie.osm", node("51", "-181").into_bytes()),
        ("lat empty", "lie.osm", node("", "14").into_bytes()),
        (
            "not gzip",
            "lie.osm.gz",
            b"<osm version=\"0.6\"></osm>".to_vec(),
        ),
        (
            "gzip header only",
            "lie.osm.gz",
            vec![0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3],
        ),
    ];
    for (case, name, bytes) in cases {
        let path = write(&dir, name, &bytes);
        let (problem, paths) = vertex0_problem(&dir, &format!(r#"{{"osm": {path:?}}}"#));
        expect_error(case, &["eval", &problem, &paths], name, &[]);
        let _ = std::fs::remove_file(&path);
    }
    // A way that refers to a node missing from the file is normal in extracts (ways clipped at
    // the extract's border): the reader drops the missing references and keeps the rest.
    let path = write(
        &dir,
        "clipped.osm",
        br#"<osm version="0.6"><node id="1" lat="51" lon="14"/><node id="2" lat="51.001" lon="14"/>
           <way id="3"><nd ref="1"/><nd ref="2"/><nd ref="99"/><tag k="highway" v="residential"/></way></osm>"#,
    );
    let (problem, paths) = vertex0_problem(&dir, &format!(r#"{{"osm": {path:?}}}"#));
    expect_ok("way to a missing node", &["eval", &problem, &paths]);
}

/// Problem templates with one numeric field replaced by `@`: (name, template, whether the field
/// is an integer). Together they cover every numeric field of the problem format.
const NUMERIC_FIELDS: &[(&str, &str, bool)] = &[
    (
        "traps.radius",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": @, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        false,
    ),
    (
        "traps.p",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": @}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        false,
    ),
    (
        "traps.mean_radius",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "variable-disc", "mean_radius": @, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        false,
    ),
    (
        "variable-disc p",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "variable-disc", "mean_radius": 1, "p": @}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        false,
    ),
    (
        "fixed p",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "fixed", "traps": [{"vertices": [1], "p": @}]}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        false,
    ),
    (
        "fixed vertex",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "fixed", "traps": [{"vertices": [@], "p": 0.1}]}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        true,
    ),
    (
        "variable shape p",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "variable", "traps": [{"shapes": [{"vertices": [1], "p": @}]}]}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        false,
    ),
    (
        "variable shape vertex",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "variable", "traps": [{"shapes": [{"vertices": [@], "p": 0.1}]}]}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        true,
    ),
    (
        "robots.count",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": @, "start": 0, "goal": 2}, "k": 1}"#,
        true,
    ),
    (
        "robots.start id",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 1, "start": @, "goal": 2}, "k": 1}"#,
        true,
    ),
    (
        "robots.goal x",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": [{"start": [0, 0], "goal": [@, 0]}], "k": 1}"#,
        true,
    ),
    (
        "robots[0].start y",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": [{"start": [0, @], "goal": [2, 0]}], "k": 1}"#,
        true,
    ),
    (
        "k",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": @}"#,
        true,
    ),
    (
        "map.neighborhood",
        r#"{"map": {"grid": ["...", "..."], "neighborhood": @}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
        true,
    ),
    (
        "graph vertex x",
        r#"{"map": {"graph": {"vertices": [[@, 0], [1, 0]], "edges": [[0, 1]]}}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1}"#,
        false,
    ),
    (
        "graph edge u",
        r#"{"map": {"graph": {"vertices": [[0, 0], [1, 0]], "edges": [[@, 1]]}}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1}"#,
        true,
    ),
    (
        "graph edge length",
        r#"{"map": {"graph": {"vertices": [[0, 0], [1, 0]], "edges": [[0, 1, @]]}}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1}"#,
        false,
    ),
];

/// Values that are invalid in every numeric field. JSON has no NaN or Infinity literal;
/// `1e999` is its nearest spelling, and serde_json rejects it ("number out of range") rather
/// than parsing it as infinity, so it is an error at the JSON level, with a line and column.
const ALWAYS_BAD: &[&str] = &["1e999", "-1e999", "-1", "NaN", "Infinity", "\"1\"", "null"];
/// Values that are invalid in integer fields only (fractions, u32 and u64 overflow).
const BAD_INTEGERS: &[&str] = &["0.5", "4294967296", "18446744073709551616", "1e300"];

#[test]
fn bad_numbers_in_every_problem_field() {
    let dir = temp_dir("numbers");
    for (field, template, integer) in NUMERIC_FIELDS {
        // Control: a valid value makes the template load.
        let ok = match *field {
            "traps.p" | "variable-disc p" | "fixed p" | "variable shape p" => "0.5",
            "map.neighborhood" => "4",
            "fixed vertex"
            | "variable shape vertex"
            | "robots.start id"
            | "robots[0].start y"
            | "graph edge u" => "0",
            _ => "1",
        };
        let p = write(&dir, "num.json", template.replace('@', ok));
        let r = ksurv(&["plan", &p, "--candidates", "5"]);
        assert_eq!(r.code, Some(0), "{field} = {ok} (control): {}", r.stderr);
        let mut bad: Vec<&str> = ALWAYS_BAD.to_vec();
        if *integer {
            bad.extend_from_slice(BAD_INTEGERS);
        }
        // Vertex coordinates may be negative.
        if *field == "graph vertex x" {
            bad.retain(|v| *v != "-1");
        }
        for v in bad {
            let p = write(&dir, "num.json", template.replace('@', v));
            expect_error(&format!("{field} = {v}"), &["plan", &p], "num.json", &[]);
        }
    }
}

#[test]
fn extreme_but_finite_numbers_do_not_panic() {
    let dir = temp_dir("extreme");
    for (field, template, _) in NUMERIC_FIELDS {
        for v in ["1e308", "-1e308", "5e-324", "0"] {
            let p = write(&dir, "ext.json", template.replace('@', v));
            expect_ok_or_error(
                &format!("{field} = {v}"),
                &["plan", &p, "--candidates", "5"],
                "ext.json",
            );
        }
    }
}

#[test]
fn bad_numbers_in_paths_and_flags() {
    let dir = temp_dir("paths-flags");
    let problem = write(&dir, "problem.json", GOOD_PROBLEM);
    for v in [
        "-1",
        "1e999",
        "0.5",
        "4294967296",
        "18446744073709551616",
        "99999",
        "NaN",
    ] {
        let paths = write(
            &dir,
            "paths.json",
            format!(r#"{{"paths": [[{v}, 1, 2, 4, 8], [0, 3, 6, 7, 8]]}}"#),
        );
        expect_error(
            &format!("path vertex {v}"),
            &["eval", &problem, &paths],
            "paths.json",
            &[],
        );
        let paths = write(
            &dir,
            "paths.json",
            format!(r#"{{"paths": [[[0, {v}], [1, 0]], [[0, 0]]]}}"#),
        );
        expect_error(
            &format!("path cell {v}"),
            &["eval", &problem, &paths],
            "paths.json",
            &[],
        );
        // A plan file's `vertices` lists take ids only.
        let plan = write(
            &dir,
            "plan.json",
            format!(
                r#"{{"survivability": 0.5, "paths": [{{"vertices": [{v}, 1]}}, {{"vertices": [0]}}]}}"#
            ),
        );
        expect_error(
            &format!("plan vertex {v}"),
            &["eval", &problem, &plan],
            "plan.json",
            &[],
        );
    }
    // Numeric flags that clap accepts but ksurv must check: NaN and infinities.
    let map = data()
        .join("movingai/maze-32-32-2.map")
        .display()
        .to_string();
    let flag_cases: &[(&str, &[&str])] = &[
        ("--radius NaN", &["--radius", "NaN"]),
        ("--radius -1", &["--radius=-1"]),
        ("--p inf", &["--p", "inf"]),
        ("--p -0.1", &["--p=-0.1"]),
        ("--spacing NaN", &["--spacing", "NaN"]),
        ("--neighborhood 5", &["--neighborhood", "5"]),
        ("--start NaN", &["--start", "NaN,1"]),
        ("--start inf", &["--start", "inf,1"]),
        ("--start 1e999", &["--start", "1e999,1"]),
        ("--start out of range id", &["--start", "99999999"]),
        ("--robots 0", &["--robots", "0"]),
        ("-k 0", &["-k", "0"]),
        ("-k 6", &["-k", "6"]),
        ("--penalty-factor NaN", &["--penalty-factor", "NaN"]),
        ("--penalty-factor 1", &["--penalty-factor", "1"]),
        ("--candidates 0", &["--candidates", "0"]),
        ("--local-maxima 0", &["--local-maxima", "0"]),
        (
            "--time-limit NaN",
            &["--method", "exact", "--time-limit", "NaN"],
        ),
        ("--time-limit -1", &["--method", "exact", "--time-limit=-1"]),
        (
            "--time-limit inf",
            &["--method", "exact", "--time-limit", "inf"],
        ),
    ];
    for (case, extra) in flag_cases {
        let mut args = vec!["plan", "--map", map.as_str()];
        if !extra.contains(&"--start") {
            args.extend_from_slice(&["--start", "1,1"]);
        }
        args.extend_from_slice(&["--goal", "1,1"]);
        args.extend_from_slice(extra);
        expect_error(case, &args, "<flags>", &[]);
    }
    let paths = write(&dir, "good-paths.json", GOOD_PATHS);
    expect_error(
        "--samples 0",
        &[
            "eval",
            &problem,
            &paths,
            "--method",
            "monte-carlo",
            "--samples",
            "0",
        ],
        "<flags>",
        &["--samples"],
    );
    for k in ["0", "3"] {
        expect_error(
            &format!("eval --k {k}"),
            &["eval", &problem, &paths, "--k", k],
            "<flags>",
            &["--k"],
        );
    }
}

#[test]
fn vertex_ids_out_of_range() {
    let dir = temp_dir("ids");
    let base = r#""traps": {"model": "disc", "radius": 1, "p": 0.1}"#;
    let cases = [
        (
            "start id",
            format!(r#"{{"map": {{"grid": ["..."]}}, {base}, "robots": {{"count": 1, "start": 3, "goal": 0}}, "k": 1}}"#),
        ),
        (
            "goal cell",
            format!(r#"{{"map": {{"grid": ["..."]}}, {base}, "robots": [{{"start": [0, 0], "goal": [3, 0]}}], "k": 1}}"#),
        ),
        (
            "blocked goal cell",
            format!(r#"{{"map": {{"grid": ["..@"]}}, {base}, "robots": [{{"start": [0, 0], "goal": [2, 0]}}], "k": 1}}"#),
        ),
        (
            "unreachable goal",
            format!(r#"{{"map": {{"grid": [".@."]}}, {base}, "robots": [{{"start": [0, 0], "goal": [2, 0]}}], "k": 1}}"#),
        ),
        (
            "fixed trap vertex",
            r#"{"map": {"grid": ["..."]}, "traps": {"model": "fixed", "traps": [{"vertices": [0, 3], "p": 0.1}]}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#.to_string(),
        ),
        (
            "variable shape vertex",
            r#"{"map": {"grid": ["..."]}, "traps": {"model": "variable", "traps": [{"shapes": [{"vertices": [7], "p": 0.1}]}]}, "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#.to_string(),
        ),
        (
            "edge endpoint",
            format!(r#"{{"map": {{"graph": {{"vertices": [[0, 0], [1, 0]], "edges": [[0, 2]]}}}}, {base}, "robots": {{"count": 1, "start": 0, "goal": 1}}, "k": 1}}"#),
        ),
        (
            "self loop and vertex u32::MAX",
            format!(r#"{{"map": {{"graph": {{"vertices": [[0, 0], [1, 0]], "edges": [[0, 4294967295]]}}}}, {base}, "robots": {{"count": 1, "start": 0, "goal": 1}}, "k": 1}}"#),
        ),
    ];
    for (case, text) in cases {
        let p = write(&dir, "ids.json", text);
        expect_error(case, &["plan", &p], "ids.json", &[]);
    }
    let problem = write(&dir, "problem.json", GOOD_PROBLEM);
    for (case, paths) in [
        (
            "path id 9",
            r#"{"paths": [[0, 1, 2, 5, 9], [0, 3, 6, 7, 8]]}"#,
        ),
        (
            "path cell [3, 0]",
            r#"{"paths": [[[0, 0], [3, 0]], [[0, 0]]]}"#,
        ),
        (
            "path through the blocked cell",
            r#"{"paths": [[[0, 0], [1, 0], [1, 1], [2, 1], [2, 2]], [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2]]]}"#,
        ),
        ("too few paths", r#"{"paths": [[0, 1, 2, 5, 8]]}"#),
        ("empty path", r#"{"paths": [[], [0, 3, 6, 7, 8]]}"#),
        (
            "not adjacent",
            r#"{"paths": [[0, 2, 5, 8], [0, 3, 6, 7, 8]]}"#,
        ),
    ] {
        let p = write(&dir, "ids-paths.json", paths);
        expect_error(case, &["eval", &problem, &p], "ids-paths.json", &[]);
    }
}

#[test]
fn empty_maps() {
    let dir = temp_dir("empty");
    let tail = r#""traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 1, "start": 0, "goal": 0}, "k": 1"#;
    let write_map = |name: &str, bytes: &[u8]| write(&dir, name, bytes);
    let mut maps = vec![
        ("grid []", r#"{"grid": []}"#.to_string(), "empty.json"),
        ("grid [\"\"]", r#"{"grid": [""]}"#.to_string(), "empty.json"),
        (
            "grid all blocked",
            r#"{"grid": ["@@@", "TTT"]}"#.to_string(),
            "empty.json",
        ),
        (
            "graph without vertices",
            r#"{"graph": {"vertices": [], "edges": []}}"#.to_string(),
            "empty.json",
        ),
    ];
    let e = write_map("empty.map", b"");
    maps.push((
        "empty .map",
        format!(r#"{{"movingai": {e:?}}}"#),
        "empty.map",
    ));
    let b = write_map("blocked.map", b"type octile\nheight 1\nwidth 3\nmap\n@@@\n");
    maps.push((
        "all-blocked .map",
        format!(r#"{{"movingai": {b:?}}}"#),
        "blocked.map",
    ));
    let o = write_map("empty.osm", br#"<osm version="0.6"></osm>"#);
    maps.push((
        "OSM without nodes",
        format!(r#"{{"osm": {o:?}}}"#),
        "empty.osm",
    ));
    let nh = write_map(
        "nohighway.osm",
        br#"<osm version="0.6"><node id="1" lat="51" lon="14"/><node id="2" lat="51.001" lon="14"/>
            <way id="3"><nd ref="1"/><nd ref="2"/><tag k="building" v="yes"/></way></osm>"#,
    );
    maps.push((
        "OSM without highways",
        format!(r#"{{"osm": {nh:?}}}"#),
        "nohighway.osm",
    ));
    let pbf = write_map("empty.osm.pbf", b"");
    maps.push((
        "empty .osm.pbf",
        format!(r#"{{"osm": {pbf:?}}}"#),
        "empty.osm.pbf",
    ));
    let gz = write_map("empty.osm.gz", b"");
    maps.push((
        "empty .osm.gz",
        format!(r#"{{"osm": {gz:?}}}"#),
        "empty.osm.gz",
    ));
    write_map("blocked.pgm", b"P5 2 2 255\n\0\0\0\0");
    let y = write_map(
        "blocked.yaml",
        b"image: blocked.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.25\n",
    );
    maps.push((
        "all-occupied ROS map",
        format!(r#"{{"ros": {y:?}}}"#),
        "blocked.yaml",
    ));
    let ey = write_map("empty.yaml", b"");
    maps.push((
        "empty ROS yaml",
        format!(r#"{{"ros": {ey:?}}}"#),
        "empty.yaml",
    ));
    // An empty map file is an error of the map file; a well-formed map without free vertices
    // loads, and the problem's `robots.start` (vertex 0) is then the error of the problem file.
    for (case, map, names) in maps {
        let p = write(&dir, "empty.json", format!(r#"{{"map": {map}, {tail}}}"#));
        let line = expect_error(case, &["plan", &p], "error: ", &[]);
        assert!(
            line.contains(names) || line.contains("empty.json: robots.start"),
            "{case}: {line:?} names neither {names} nor the problem's robots.start"
        );
    }
    let p = write(&dir, "empty-problem.json", "");
    expect_error(
        "empty problem file",
        &["plan", &p],
        "empty-problem.json",
        &[],
    );
    let p = write(&dir, "null-problem.json", "null");
    expect_error("null problem", &["plan", &p], "null-problem.json", &[]);
    let p = write(
        &dir,
        "no-robots.json",
        r#"{"map": {"grid": ["."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": [], "k": 1}"#,
    );
    expect_error("no robots", &["plan", &p], "no-robots.json", &[]);
    let missing = dir.join("does-not-exist.json").display().to_string();
    expect_error(
        "missing file",
        &["plan", &missing],
        "does-not-exist.json",
        &[],
    );
    let as_dir = dir.display().to_string();
    expect_error("a directory", &["plan", &as_dir], &as_dir, &[]);
}

/// A start equal to its goal: the one-vertex path is legal; `eval` and both planners succeed.
#[test]
fn start_equal_to_goal() {
    let dir = temp_dir("start-goal");
    for traps in [
        r#"{"model": "disc", "radius": 1, "p": 0.1}"#,
        r#"{"model": "variable-disc", "mean_radius": 1, "p": 0.1}"#,
        r#"{"model": "fixed", "traps": [{"vertices": [1], "p": 0.5}]}"#,
        r#"{"model": "variable", "traps": [{"shapes": [{"vertices": [1], "p": 0.5}, {"vertices": [2], "p": 0.25}]}]}"#,
    ] {
        let problem = write(
            &dir,
            "same.json",
            format!(
                r#"{{"map": {{"grid": ["...", "..."]}}, "traps": {traps},
                    "robots": {{"count": 3, "start": [1, 0], "goal": [1, 0]}}, "k": 2}}"#
            ),
        );
        let paths = write(
            &dir,
            "same-paths.json",
            r#"{"paths": [[[1, 0]], [[1, 0]], [1]]}"#,
        );
        let ev = expect_ok(traps, &["eval", &problem, &paths]);
        let s = ev["survivability"].as_f64().unwrap();
        // All three robots stand on vertex 1: they all survive or all die together.
        let d = ev["distribution"].as_array().unwrap();
        assert_eq!(d.len(), 4, "{traps}");
        assert!(
            (d[0].as_f64().unwrap() + d[3].as_f64().unwrap() - 1.0).abs() < 1e-12,
            "{traps}: {d:?}"
        );
        assert!((0.0..1.0).contains(&s), "{traps}: {s}");
        for method in [
            &["inclusion-exclusion"][..],
            &["monte-carlo", "--samples", "1000"],
        ] {
            let mut args = vec!["eval", problem.as_str(), paths.as_str(), "--method"];
            args.extend_from_slice(method);
            expect_ok(traps, &args);
        }
        for method in ["heuristic", "exact"] {
            let plan = expect_ok(
                traps,
                &["plan", &problem, "--method", method, "--candidates", "5"],
            );
            for p in plan["paths"].as_array().unwrap() {
                assert_eq!(p["vertices"], serde_json::json!([1]), "{traps} {method}");
                assert_eq!(p["length"], serde_json::json!(0.0), "{traps} {method}");
            }
            assert!((plan["survivability"].as_f64().unwrap() - s).abs() < 1e-12);
        }
    }
}

/// `n` robots from the centre of a star graph to their own leaf, each leaf a fixed trap of
/// probability 0.1: the number of survivors is binomial(n, 0.9).
fn star_problem(dir: &Path, n: usize, k: usize) -> (String, String) {
    let vertices: Vec<String> = std::iter::once("[0, 0]".to_string())
        .chain((1..=n).map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            format!("[{}, {}]", a.cos(), a.sin())
        }))
        .collect();
    let edges: Vec<String> = (1..=n).map(|i| format!("[0, {i}]")).collect();
    let traps: Vec<String> = (1..=n)
        .map(|i| format!(r#"{{"vertices": [{i}], "p": 0.1}}"#))
        .collect();
    let robots: Vec<String> = (1..=n)
        .map(|i| format!(r#"{{"start": 0, "goal": {i}}}"#))
        .collect();
    let problem = format!(
        r#"{{"map": {{"graph": {{"vertices": [{}], "edges": [{}]}}}},
            "traps": {{"model": "fixed", "traps": [{}]}}, "robots": [{}], "k": {k}}}"#,
        vertices.join(", "),
        edges.join(", "),
        traps.join(", "),
        robots.join(", ")
    );
    let paths: Vec<String> = (1..=n).map(|i| format!("[0, {i}]")).collect();
    (
        write(dir, &format!("star{n}.json"), problem),
        write(
            dir,
            &format!("star{n}-paths.json"),
            format!(r#"{{"paths": [{}]}}"#, paths.join(", ")),
        ),
    )
}

#[test]
fn exact_evaluation_at_its_limit_of_24_paths() {
    let dir = temp_dir("n24");
    let (problem, paths) = star_problem(&dir, 24, 24);
    let ev = expect_ok(
        "n = k = 24",
        &["eval", &problem, &paths, "--method", "exact"],
    );
    let want = 0.9f64.powi(24);
    let got = ev["survivability"].as_f64().unwrap();
    assert!(
        (got - want).abs() < 1e-12,
        "Survive_24 = {got}, want 0.9^24 = {want}"
    );
    assert_eq!(ev["distribution"].as_array().unwrap().len(), 25);
    // The heuristic planner (which evaluates exactly) accepts 24 robots too.
    let plan = expect_ok(
        "plan n = 24",
        &["plan", &problem, "--candidates", "2", "--local-maxima", "1"],
    );
    assert!((plan["survivability"].as_f64().unwrap() - want).abs() < 1e-12);
}

#[test]
fn n_25_distinct_paths_evaluate_exactly_by_the_window_sweep() {
    let dir = temp_dir("n25");
    let (problem, paths) = star_problem(&dir, 25, 25);
    // Each trap blocks one path: the window sweep evaluates 25 distinct paths exactly.
    let ev = expect_ok(
        "eval exact n = 25",
        &["eval", &problem, &paths, "--method", "exact"],
    );
    let want = 0.9f64.powi(25);
    assert!((ev["survivability"].as_f64().unwrap() - want).abs() < 1e-12);
    assert_eq!(ev["exact"], serde_json::json!(true));
    assert_eq!(ev["evaluator"], serde_json::json!("window-sweep"));
    // The paper's formula has 2^25 terms: refused, pointing to the methods that work.
    expect_error(
        "eval inclusion-exclusion n = 25",
        &["eval", &problem, &paths, "--method", "inclusion-exclusion"],
        "inclusion-exclusion",
        &["n = 25"],
    );
    // 25 robots with 25 different (start, goal) pairs need 25 routes.
    expect_error(
        "plan n = 25",
        &["plan", &problem],
        "at most 24 distinct (start, goal) pairs",
        &["25"],
    );
    // Monte Carlo has no such limit.
    let ev = expect_ok(
        "eval monte-carlo n = 25",
        &[
            "eval",
            &problem,
            &paths,
            "--method",
            "monte-carlo",
            "--samples",
            "20000",
        ],
    );
    let want = 0.9f64.powi(25);
    let got = ev["survivability"].as_f64().unwrap();
    let ci = ev["confidence_interval"].as_array().unwrap();
    assert!(
        ci[0].as_f64().unwrap() <= want && want <= ci[1].as_f64().unwrap(),
        "0.9^25 = {want} outside the 95% interval {ci:?} (estimate {got})"
    );
    // The exact search's own, lower limit.
    let (problem13, _) = star_problem(&dir, 13, 1);
    expect_error(
        "plan --method exact n = 13",
        &["plan", &problem13, "--method", "exact", "--candidates", "2"],
        "at most 12 robots",
        &["n = 13"],
    );
}

#[test]
fn ten_thousand_robots() {
    let dir = temp_dir("n10000");
    let problem = write(
        &dir,
        "many.json",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
            "robots": {"count": 10000, "start": [0, 0], "goal": [2, 1]}, "k": 5000}"#,
    );
    let one = "[[0, 0], [1, 0], [2, 0], [2, 1]]";
    let paths = write(
        &dir,
        "many-paths.json",
        format!(r#"{{"paths": [{}]}}"#, vec![one; 10000].join(", ")),
    );
    // All 10 000 robots share one path: exact evaluation collapses them into one weighted slot.
    // The path meets every disc centre of the 3x2 grid, so Survive_5000 = 0.9^6.
    let want = 0.9f64.powi(6);
    let ev = expect_ok("eval exact 10 000 robots", &["eval", &problem, &paths]);
    let got = ev["survivability"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-12, "exact: {got} vs {want}");
    assert_eq!(ev["distribution"].as_array().unwrap().len(), 10_001);
    // The planner shares routes between robots: 10 000 robots plan.
    let plan = expect_ok("plan 10 000 robots", &["plan", &problem]);
    assert_eq!(plan["paths"].as_array().unwrap().len(), 10_000);
    assert!(plan["survivability"].as_f64().unwrap() >= want - 1e-12);
    assert_eq!(plan["exact"], serde_json::json!(true));
    // Monte Carlo samples the one distinct path with weight 10 000.
    let ev = expect_ok(
        "eval monte-carlo 10 000 robots",
        &[
            "eval",
            &problem,
            &paths,
            "--method",
            "monte-carlo",
            "--samples",
            "20000",
        ],
    );
    let ci = ev["confidence_interval"].as_array().unwrap();
    assert!(
        ci[0].as_f64().unwrap() <= want && want <= ci[1].as_f64().unwrap(),
        "0.9^6 = {want} outside the 95% interval {ci:?}"
    );
    expect_error(
        "eval inclusion-exclusion 10 000 robots",
        &["eval", &problem, &paths, "--method", "inclusion-exclusion"],
        "inclusion-exclusion",
        &["10000"],
    );
    // Over MAX_ROBOTS (1 000 000) is refused before anything is built.
    let over = write(
        &dir,
        "over.json",
        r#"{"map": {"grid": ["..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
            "robots": {"count": 1000001, "start": 0, "goal": 2}, "k": 1}"#,
    );
    expect_error(
        "1 000 001 robots",
        &["plan", &over],
        "over.json",
        &["robots.count"],
    );
}

/// Regression: a disc radius of 1e308 on a grid overflowed the offset reach in
/// `traps::disc::build_disc` (`attempt to add with overflow`, exit 101; in release the reach
/// wrapped negative and the disc lost every vertex, even its centre).
#[test]
fn disc_radius_1e308_on_a_grid_overflowed_reach() {
    let dir = temp_dir("radius-1e308");
    let problem = write(
        &dir,
        "huge-radius.json",
        r#"{"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1e308, "p": 0.1},
            "robots": {"count": 1, "start": 0, "goal": 2}, "k": 1}"#,
    );
    let paths = write(&dir, "huge-radius-paths.json", r#"{"paths": [[0, 1, 2]]}"#);
    let ev = expect_ok("radius 1e308", &["eval", &problem, &paths]);
    // Every one of the 6 vertices is a trap centre whose disc covers the path.
    let want = 0.9f64.powi(6);
    let got = ev["survivability"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-12, "{got}, want 0.9^6 = {want}");
}
