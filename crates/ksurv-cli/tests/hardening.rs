//! Hardening, round two: hostile and careless use of the built `ksurv` binary.
//!
//! Every case exits 0 or 2 (never 101 or 134), a refusal prints exactly one `error:` line, and a
//! failed run leaves the files it was asked to write untouched.

mod support;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use support::{ksurv, one_error, refused, root, temp_dir, write, LimitedRun};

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
        &[
            "eval",
            &p,
            &demo_k2(),
            "--method",
            "inclusion-exclusion",
            "--time-limit",
            "1",
        ],
        &["--time-limit", "inclusion-exclusion"],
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
    // Paths files are parsed as they arrive: the first NUL byte is not JSON.
    refused(&["eval", &p, "/dev/zero"], &["/dev/zero", "expected value"]);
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

/// The address-space limit (`RLIMIT_AS`) the worst cases run under: 3 GiB.
const WORST_CASE_AS: u64 = 3 << 30;

/// A worst case in `dir` under [`WORST_CASE_AS`] ([`support::worst_case`]).
fn worst_case(dir: &Path, what: &str, args: &[&str], refused: &[&str]) -> LimitedRun {
    support::worst_case(dir, dir, WORST_CASE_AS, what, args, refused)
}

/// A problem file in `dir` on `map` (a JSON object), with no traps and one robot standing on
/// vertex 0; returns its name.
fn one_robot_problem(dir: &Path, name: &str, map: &str) -> String {
    write(
        dir,
        name,
        format!(
            r#"{{"map": {map}, "traps": {{"model": "fixed", "traps": []}},
                "robots": {{"count": 1, "start": 0, "goal": 0}}, "k": 1}}"#
        ),
    );
    name.to_string()
}

/// CRC-32 (ISO-HDLC, as PNG chunks use).
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 {
                (c >> 1) ^ 0xedb8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A `w` × `h` 16-bit RGBA PNG, every pixel opaque white (free in a ROS map).
fn white_rgba16_png(w: u32, h: u32) -> Vec<u8> {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    let mut row = vec![0xffu8; 1 + 8 * w as usize];
    row[0] = 0; // filter: none
    for _ in 0..h {
        z.write_all(&row).unwrap();
    }
    let idat = z.finish().unwrap();
    let mut ihdr = Vec::new();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([16, 6, 0, 0, 0]); // 16 bits, RGBA, deflate, no filter set, no interlace
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    for (kind, data) in [(&b"IHDR"[..], &ihdr[..]), (b"IDAT", &idat), (b"IEND", &[])] {
        png.extend((data.len() as u32).to_be_bytes());
        let start = png.len();
        png.extend(kind);
        png.extend(data);
        let crc = crc32(&png[start..]);
        png.extend(crc.to_be_bytes());
    }
    png
}

/// A gzip member of `text`.
fn gzip(text: &str) -> Vec<u8> {
    let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    z.write_all(text.as_bytes()).unwrap();
    z.finish().unwrap()
}

/// An `.osm.gz` of `head`, `element` repeated `count` times (a multiple of 65 536) and `tail`:
/// one member compressed once and repeated, so that a file of 10^7 elements takes a moment.
fn repeated_osm_gz(head: &str, element: &str, count: usize, tail: &str) -> Vec<u8> {
    let block = gzip(&element.repeat(1 << 16));
    let mut out = gzip(head);
    for _ in 0..count >> 16 {
        out.extend(&block);
    }
    out.extend(gzip(tail));
    out
}

/// Section 3: the worst cases of the documented limits run under `RLIMIT_AS` = 3 GiB, each
/// exiting 0 or refused with one `error:` line naming the file and field: all-free grids at the
/// cell limit (MovingAI and a 16-bit RGBA ROS PNG, 8-connected), explicit graphs at the vertex
/// limit and of 64 MiB of edges, and OSM files past the node and reference limits or densified
/// past the vertex limit. The OSM maps *at* the limits take too long for a debug build:
/// `osm_maps_at_the_limits_fit_in_the_address_space_limit` (ignored) runs them.
#[test]
fn worst_cases_run_under_a_3_gib_address_space_limit() {
    let d = temp_dir("worst");
    let one = write(&d, "one.json", r#"{"paths": [[0]]}"#);
    let side = 2048; // sqrt(MAX_CELLS)

    let rows = ".".repeat(side) + "\n";
    write(
        &d,
        "free.map",
        format!(
            "type octile\nheight {side}\nwidth {side}\nmap\n{}",
            rows.repeat(side)
        ),
    );
    let p = one_robot_problem(
        &d,
        "grid.json",
        r#"{"movingai": "free.map", "neighborhood": 8}"#,
    );
    worst_case(
        &d,
        "MovingAI 2048x2048, 8-connected",
        &["eval", &p, &one],
        &[],
    );

    write(&d, "free.png", white_rgba16_png(side as u32, side as u32));
    write(
        &d,
        "free.yaml",
        "image: free.png\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let p = one_robot_problem(&d, "ros.json", r#"{"ros": "free.yaml", "neighborhood": 8}"#);
    worst_case(
        &d,
        "ROS 16-bit RGBA PNG 2048x2048, 8-connected",
        &["eval", &p, &one],
        &[],
    );

    // Explicit graphs: 2^23 vertices and edges up to the 64 MiB of a JSON file; one vertex
    // more; 11 million edges between two vertices (the largest explicit graph in memory).
    let v = 1usize << 23;
    let graph = |vertices: usize, edges: &dyn Fn(&mut String)| {
        let mut s = String::from(r#"{"map": {"graph": {"vertices": ["#);
        s.push_str(&vec!["[0,0]"; vertices].join(","));
        s.push_str(r#"], "edges": ["#);
        edges(&mut s);
        s.push_str(r#"]}}, "traps": {"model": "fixed", "traps": []}, "robots": {"count": 1, "start": 0, "goal": 0}, "k": 1}"#);
        assert!(s.len() <= 1 << 26, "{} bytes", s.len());
        s
    };
    let fill = |s: &mut String, edge: &dyn Fn(usize) -> String| {
        let room = (1usize << 26) - 200;
        let mut i = 0;
        loop {
            let e = edge(i);
            if s.len() + e.len() + 1 > room {
                break;
            }
            if i > 0 {
                s.push(',');
            }
            s.push_str(&e);
            i += 1;
        }
    };
    write(
        &d,
        "graph.json",
        graph(v, &|s| fill(s, &|i| format!("[{i},{}]", i + 1))),
    );
    worst_case(
        &d,
        "explicit graph, 2^23 vertices",
        &["eval", "graph.json", &one],
        &[],
    );
    write(&d, "over.json", graph(v + 1, &|_| {}));
    worst_case(
        &d,
        "explicit graph, 2^23 + 1 vertices",
        &["eval", "over.json", &one],
        &["over.json: map.graph.vertices: 8388609 vertices exceed the limit of 8388608"],
    );
    write(
        &d,
        "edges.json",
        graph(2, &|s| fill(s, &|_| "[0,1]".to_string())),
    );
    worst_case(
        &d,
        "explicit graph, 11 million edges",
        &["eval", "edges.json", &one],
        &[],
    );

    // OSM: one node more than MAX_OSM_NODES (2^24), one reference more than MAX_WAY_REFS
    // (2^25), both refused as they stream in.
    let osm = "<osm version=\"0.6\">";
    std::fs::write(
        d.join("nodes.osm.gz"),
        repeated_osm_gz(
            osm,
            r#"<node id="1" lat="0" lon="0"/>"#,
            (1 << 24) + (1 << 16),
            "</osm>",
        ),
    )
    .unwrap();
    let p = one_robot_problem(&d, "nodes.json", r#"{"osm": "nodes.osm.gz"}"#);
    worst_case(
        &d,
        "OSM, 2^24 + 2^16 nodes",
        &["eval", &p, &one],
        &["nodes.osm.gz: nodes: more than 16777216 nodes"],
    );
    std::fs::write(
        d.join("refs.osm.gz"),
        repeated_osm_gz(
            &format!(r#"{osm}<node id="1" lat="0" lon="0"/><way id="1">"#),
            r#"<nd ref="1"/>"#,
            (1 << 25) + (1 << 16),
            r#"<tag k="highway" v="residential"/></way></osm>"#,
        ),
    )
    .unwrap();
    let p = one_robot_problem(&d, "refs.json", r#"{"osm": "refs.osm.gz"}"#);
    worst_case(
        &d,
        "OSM, 2^25 + 2^16 way references",
        &["eval", &p, &one],
        &["refs.osm.gz: ways: more than 33554432 node references"],
    );

    // Densification at 1 m of a way across the globe (19 800 km): about 2 * 10^7 vertices,
    // refused from the edge lengths before any is placed.
    write(
        &d,
        "globe.osm",
        format!(
            r#"{osm}<node id="1" lat="0" lon="-89"/><node id="2" lat="0" lon="89"/>
               <way id="1"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/></way></osm>"#
        ),
    );
    let p = one_robot_problem(&d, "globe.json", r#"{"osm": "globe.osm", "spacing": 1}"#);
    let t = Instant::now();
    worst_case(
        &d,
        "OSM, a way across the globe at 1 m spacing",
        &["eval", &p, &one],
        &[
            "globe.osm: spacing: 1 m would add 1979",
            "over the limit of 8388608",
        ],
    );
    assert!(t.elapsed() < Duration::from_secs(10), "{:?}", t.elapsed());
    let _ = std::fs::remove_dir_all(&d);
}

/// Writes OSM XML with [`MAX_OSM_NODES`](ksurv::maps::osm::MAX_OSM_NODES) = 2^24 nodes and
/// `MAX_WAY_REFS` = 2^25 references: `used` of the nodes are on the highway ways, one way per
/// stride `k` visiting node `i·k mod used` for every `i`, so that the ways give 2^25 distinct
/// edges. With `line`, the used nodes lie on a line 0.07 m apart, so that the strides' 64
/// wrap-around edges (about 290 km each) are the only ones a spacing of a few metres divides.
fn osm_at_the_limits(path: &Path, used: usize, strides: &[usize], line: bool) {
    let (nodes, refs) = (1usize << 24, 1usize << 25);
    assert_eq!(used * strides.len(), refs);
    let mut f = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).unwrap());
    writeln!(f, "<osm version=\"0.6\">").unwrap();
    for i in 0..nodes {
        let (lat, lon) = if line && i < used {
            (51.0, 14.0 + i as f64 * 1e-6)
        } else {
            (
                51.0 + (i >> 12) as f64 * 1e-5,
                14.0 + (i & 4095) as f64 * 1e-5,
            )
        };
        writeln!(f, r#"<node id="{}" lat="{lat:.7}" lon="{lon:.7}"/>"#, i + 1).unwrap();
    }
    for (w, &k) in strides.iter().enumerate() {
        writeln!(f, r#"<way id="{}">"#, w + 1).unwrap();
        for i in 0..used {
            writeln!(f, r#"<nd ref="{}"/>"#, i * k % used + 1).unwrap();
        }
        writeln!(f, r#"<tag k="highway" v="residential"/></way>"#).unwrap();
    }
    writeln!(f, "</osm>").unwrap();
    f.flush().unwrap();
}

/// Section 3, OSM maps *at* the limits under `RLIMIT_AS` = 3 GiB (1.5 GB of XML each, about a
/// minute in a release build: `cargo test --release -p ksurv-cli --test hardening --
/// --ignored --nocapture` prints each peak RSS): 2^24 nodes, 2^25 references and 2^23 vertices
/// with 2^25 edges; and 2^22 vertices densified to just under 2^23 (spacing 3.95 m), with
/// 2^25 + 4·10^6 edges.
#[test]
#[ignore = "writes 3 GB of OSM XML and loads each file for about a minute"]
fn osm_maps_at_the_limits_fit_in_the_address_space_limit() {
    let d = temp_dir("worst-osm");
    let one = write(&d, "one.json", r#"{"paths": [[0]]}"#);
    osm_at_the_limits(&d.join("grid.osm"), 1 << 23, &[1, 3, 5, 7], false);
    let p = one_robot_problem(&d, "grid.json", r#"{"osm": "grid.osm"}"#);
    let run = worst_case(
        &d,
        "OSM, 2^24 nodes, 2^23 vertices, 2^25 edges",
        &["eval", &p, &one],
        &[],
    );
    assert!(run.peak_rss < 2_000_000_000, "{} bytes", run.peak_rss);
    std::fs::remove_file(d.join("grid.osm")).unwrap();
    osm_at_the_limits(
        &d.join("line.osm"),
        1 << 22,
        &[1, 3, 5, 7, 9, 11, 13, 15],
        true,
    );
    let p = one_robot_problem(&d, "line.json", r#"{"osm": "line.osm", "spacing": 3.95}"#);
    let run = worst_case(
        &d,
        "OSM, 2^22 vertices densified to 8.36 million",
        &["eval", &p, &one],
        &[],
    );
    assert!(run.peak_rss < 2_000_000_000, "{} bytes", run.peak_rss);
    let p = one_robot_problem(&d, "line39.json", r#"{"osm": "line.osm", "spacing": 3.9}"#);
    worst_case(
        &d,
        "OSM, 2^22 vertices densified past 2^23",
        &["eval", &p, &one],
        &[
            "line.osm: spacing: 3.9 m would add",
            "over the limit of 8388608",
        ],
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Section 6: a start 9 000 km off an OSM map snaps to the nearest vertex, and says so: one
/// `note:` line with the distance (the plan's `snap.start_m`) and the tolerance.
#[test]
fn a_start_9000_km_off_an_osm_map_is_noted() {
    for (spacing, tolerance) in [(None, "50 m"), (Some("25"), "25 m")] {
        let mut args = vec![
            "plan",
            "--map",
            "data/osm/monaco.osm.gz",
            "--start",
            "7.4215,-37.3",
            "--goal",
            "7.4321651,43.747839",
            "--candidates",
            "10",
        ];
        if let Some(s) = spacing {
            args.extend(["--spacing", s]);
        }
        let out = ksurv(&args);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        let plan = json(&out);
        let moved = plan["paths"][0]["snap"]["start_m"].as_f64().unwrap();
        assert!((9.0e6..9.1e6).contains(&moved), "{moved}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{stderr}");
        let prefix = "note: <flags>: robot 0's start is ";
        assert!(lines[0].starts_with(prefix), "{stderr}");
        let said: f64 = lines[0][prefix.len()..]
            .split(' ')
            .next()
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("no distance in {stderr}"));
        assert_eq!(said, moved, "{stderr}");
        assert!(
            lines[0].contains("m from the vertex it snapped to")
                && lines[0].contains(&format!("snap tolerance of {tolerance}")),
            "{stderr}"
        );
    }
}
