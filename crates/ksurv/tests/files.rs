//! Where a problem's files are read from ([`Files`]): disk, an in-memory store, one folder, or
//! nowhere. Every file a problem names goes through the policy, each refusal names its field,
//! and the size limits hold whatever the source.

use ksurv::maps::{self, MapSource};
use ksurv::problem::files::sibling;
use ksurv::problem::{Disk, Files, NoFiles, Opened, Problem, Within, MAX_JSON_BYTES};
use ksurv::{Error, Result};
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn examples() -> PathBuf {
    root().join("docs/examples")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-files-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Uploads by the names a problem writes, recording every name opened.
#[derive(Default)]
struct Store {
    files: HashMap<String, Vec<u8>>,
    /// Names whose content never ends.
    endless: Vec<String>,
    opened: Mutex<Vec<String>>,
}

impl Files for Store {
    fn open(&self, name: &str, file: &str, field: &str) -> Result<Opened> {
        self.opened.lock().unwrap().push(name.to_string());
        if self.endless.iter().any(|n| n == name) {
            return Ok(Opened {
                reader: Box::new(std::io::repeat(b' ')),
                label: format!("upload {name}"),
                len: None,
            });
        }
        match self.files.get(name) {
            Some(bytes) => Ok(Opened::from_bytes(bytes.clone(), format!("upload {name}"))),
            None => Err(Error::input(file, field, format!("no upload `{name}`"))),
        }
    }
}

impl Store {
    fn with(files: &[(&str, &[u8])]) -> Store {
        Store {
            files: files
                .iter()
                .map(|(n, b)| (n.to_string(), b.to_vec()))
                .collect(),
            ..Store::default()
        }
    }

    fn opened(&self) -> Vec<String> {
        let mut v = self.opened.lock().unwrap().clone();
        v.sort();
        v
    }
}

/// The names of the files a problem names, as written (a ROS image joined to its YAML's name).
fn named_files(v: &Value, base: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for key in ["movingai", "ros", "osm"] {
        if let Some(name) = v["map"][key].as_str() {
            out.push(name.to_string());
            if key == "ros" {
                let text = std::fs::read_to_string(base.join(name)).unwrap();
                let yaml = maps::ros::parse_yaml(&text, name).unwrap();
                out.push(sibling(name, &yaml.image));
            }
        }
    }
    let models = match &v["traps"] {
        Value::Array(list) => list.clone(),
        one => vec![one.clone()],
    };
    for m in models {
        for key in ["image", "file"] {
            if let Some(name) = m[key].as_str() {
                out.push(name.to_string());
            }
        }
    }
    out.sort();
    out
}

fn assert_same(a: &Problem, b: &Problem, what: &str) {
    let (ga, gb) = (&a.map.graph, &b.map.graph);
    assert_eq!(ga.num_vertices(), gb.num_vertices(), "{what}: vertices");
    assert_eq!(ga.coords(), gb.coords(), "{what}: coordinates");
    let edges = |g: &ksurv::graph::Graph| g.edges().collect::<Vec<_>>();
    assert_eq!(edges(ga), edges(gb), "{what}: edges");
    assert_eq!(a.trap_spec, b.trap_spec, "{what}: traps");
    assert_eq!(a.robots, b.robots, "{what}: robots");
    assert_eq!(a.k, b.k, "{what}: k");
    assert_eq!(a.snaps, b.snaps, "{what}: snaps");
    assert_eq!(a.snap_tolerance, b.snap_tolerance, "{what}: snap tolerance");
}

const EXAMPLES: [&str; 5] = [
    "den312d.json",
    "minefield.json",
    "turtlebot3.json",
    "monaco.json",
    "andorra-convoy.json",
];

#[test]
fn disk_and_a_store_give_the_problem_of_from_json() {
    let base = examples();
    for name in EXAMPLES {
        let v = ksurv::problem::read_json(&base.join(name)).unwrap();
        let old = Problem::from_json(&v, &base, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        let disk = Disk { base: base.clone() };
        let new = Problem::from_json_with(&v, &disk, name).unwrap();
        assert_same(&old, &new, name);

        // The map is the one the path-based loaders read.
        let m = &v["map"];
        let at = |key: &str| base.join(m[key].as_str().unwrap());
        let source = if m.get("movingai").is_some() {
            MapSource::MovingAi {
                path: at("movingai"),
                neighborhood: m["neighborhood"].as_u64().unwrap_or(4) as u8,
            }
        } else if m.get("ros").is_some() {
            MapSource::Ros {
                path: at("ros"),
                neighborhood: 4,
            }
        } else {
            MapSource::Osm {
                path: at("osm"),
                spacing: m["spacing"].as_f64(),
                min_component: maps::osm::DEFAULT_MIN_COMPONENT,
            }
        };
        let direct = maps::load(&source, name).unwrap();
        assert_eq!(direct.graph.coords(), old.map.graph.coords(), "{name}");

        // Every file kind from memory, each opened once under the name the problem writes.
        let names = named_files(&v, &base);
        let store = Store {
            files: names
                .iter()
                .map(|n| (n.clone(), std::fs::read(base.join(n)).unwrap()))
                .collect(),
            ..Store::default()
        };
        let stored = Problem::from_json_with(&v, &store, name).unwrap_or_else(|e| panic!("{e}"));
        assert_same(&old, &stored, &format!("{name} from memory"));
        assert_eq!(
            store.opened(),
            names,
            "{name}: every file through the store"
        );
    }
}

#[test]
fn a_store_without_a_ros_image_refuses_it_in_the_yaml() {
    let base = examples();
    let v = ksurv::problem::read_json(&base.join("turtlebot3.json")).unwrap();
    let yaml_name = v["map"]["ros"].as_str().unwrap();
    let yaml = std::fs::read(base.join(yaml_name)).unwrap();
    let store = Store::with(&[(yaml_name, &yaml)]);
    let e = Problem::from_json_with(&v, &store, "t.json")
        .unwrap_err()
        .to_string();
    let image = sibling(yaml_name, "map.pgm");
    assert_eq!(
        e,
        format!("upload {yaml_name}: image: no upload `{image}`"),
        "{e}"
    );
}

/// A problem on the MovingAI map `name`, with `traps`.
fn on_movingai(name: &str, traps: Value) -> Value {
    json!({
        "map": {"movingai": name},
        "traps": traps,
        "robots": {"count": 2, "start": [0, 0], "goal": [2, 1]},
        "k": 1
    })
}

const SMALL_MAP: &str = "type octile\nheight 2\nwidth 3\nmap\n...\n...\n";
const SMALL_PGM: &[u8] = b"P2 3 2 255\n0 10 0\n0 0 255\n";
const SMALL_YAML: &str = "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

fn raster(image: &str) -> Value {
    json!({"model": "raster", "image": image, "p_max": 0.1, "lethality": {"profile": "step", "radius": 1}})
}

/// A folder holding a map, a risk image and a ROS map, and a file just outside it.
fn folder(tag: &str) -> (PathBuf, PathBuf) {
    let top = temp_dir(tag);
    let root = top.join("root");
    std::fs::create_dir_all(root.join("maps")).unwrap();
    std::fs::write(root.join("maps/a.map"), SMALL_MAP).unwrap();
    std::fs::write(root.join("risk.pgm"), SMALL_PGM).unwrap();
    std::fs::write(root.join("maps/m.pgm"), SMALL_PGM).unwrap();
    std::fs::write(root.join("maps/m.yaml"), SMALL_YAML).unwrap();
    std::fs::write(top.join("x.map"), SMALL_MAP).unwrap();
    std::fs::write(top.join("x.pgm"), SMALL_PGM).unwrap();
    (top, root)
}

#[test]
fn within_reads_inside_and_nothing_outside() {
    let (top, root) = folder("within");
    let within = Within::new(&root).unwrap();
    assert_eq!(within.root(), std::fs::canonicalize(&root).unwrap());
    let inside = Problem::from_json_with(
        &on_movingai("maps/a.map", raster("risk.pgm")),
        &within,
        "request",
    )
    .unwrap();
    assert_eq!(inside.map.graph.num_vertices(), 6);
    // `..` that stays inside, and an absolute path inside, are inside.
    let abs_inside = root.join("maps/a.map").display().to_string();
    for name in ["maps/../maps/./a.map", abs_inside.as_str()] {
        let v = on_movingai(name, json!({"model": "disc", "radius": 1, "p": 0.1}));
        Problem::from_json_with(&v, &within, "request").unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let ros = json!({"map": {"ros": "maps/m.yaml"}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
        "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1});
    Problem::from_json_with(&ros, &within, "request").unwrap();

    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(top.join("x.map"), root.join("out.map")).unwrap();
        std::os::unix::fs::symlink(root.join("maps/a.map"), root.join("in.map")).unwrap();
        std::os::unix::fs::symlink(&top, root.join("up")).unwrap();
        let v = on_movingai("in.map", json!({"model": "disc", "radius": 1, "p": 0.1}));
        Problem::from_json_with(&v, &within, "request").unwrap();
    }
    let abs_outside = top.join("x.map").display().to_string();
    let disc = json!({"model": "disc", "radius": 1, "p": 0.1});
    let mut refused = vec![
        (
            on_movingai("../x.map", disc.clone()),
            "map.movingai",
            "../x.map",
        ),
        (
            on_movingai("maps/../../x.map", disc.clone()),
            "map.movingai",
            "maps/../../x.map",
        ),
        (on_movingai(&abs_outside, disc.clone()), "map.movingai", ""),
        (
            on_movingai("maps/a.map", raster("../x.pgm")),
            "traps.image",
            "../x.pgm",
        ),
        (
            on_movingai("maps/a.map", json!([disc.clone(), raster("/etc/passwd")])),
            "traps[1].image",
            "/etc/passwd",
        ),
    ];
    if cfg!(unix) {
        refused.push((
            on_movingai("out.map", disc.clone()),
            "map.movingai",
            "out.map",
        ));
        refused.push((
            on_movingai("up/x.map", disc.clone()),
            "map.movingai",
            "up/x.map",
        ));
    }
    let shown = [
        root.display().to_string(),
        within.root().display().to_string(),
    ];
    for (v, field, name) in refused {
        let e = Problem::from_json_with(&v, &within, "request")
            .unwrap_err()
            .to_string();
        let want = format!("request: {field}: `{name}");
        assert!(
            e.starts_with(&want) && e.ends_with("` is outside the folder this problem may read"),
            "got `{e}`, want `{want}...`"
        );
        for s in &shown {
            assert!(!e.contains(s.as_str()), "{e} shows the folder");
        }
    }

    // A ROS YAML inside naming an image outside.
    std::fs::write(
        root.join("maps/esc.yaml"),
        SMALL_YAML.replace("m.pgm", "../../x.pgm"),
    )
    .unwrap();
    let mut v = ros.clone();
    v["map"]["ros"] = json!("maps/esc.yaml");
    let e = Problem::from_json_with(&v, &within, "request")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "maps/esc.yaml: image: `maps/../../x.pgm` is outside the folder this problem may read"
    );

    // What is inside but no readable file: errors name it as written, not where it is.
    for (name, want) in [
        ("maps", "maps: is a directory, not a file"),
        (
            "missing.map",
            "request: map.movingai: cannot read `missing.map`: ",
        ),
    ] {
        let e = Problem::from_json_with(&on_movingai(name, disc.clone()), &within, "request")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(want), "{e}");
        for s in &shown {
            assert!(!e.contains(s.as_str()), "{e} shows the folder");
        }
    }
    // Content errors are labelled by the name as written.
    std::fs::write(root.join("bad.map"), "type octile\nheight x\n").unwrap();
    let e = Problem::from_json_with(&on_movingai("bad.map", disc), &within, "request")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("bad.map: "), "{e}");

    assert!(Within::new(root.join("maps/a.map")).is_err());
    assert!(Within::new(root.join("no-such-folder")).is_err());
}

#[test]
fn no_files_refuses_every_file_field() {
    let disc = json!({"model": "disc", "radius": 1, "p": 0.1});
    let robots = json!({"count": 1, "start": 0, "goal": 1});
    let grid = json!({"grid": ["...", "..."]});
    let cases = [
        (
            json!({"movingai": "a.map"}),
            disc.clone(),
            "map.movingai",
            "a.map",
        ),
        (
            json!({"ros": "m/a.yaml"}),
            disc.clone(),
            "map.ros",
            "m/a.yaml",
        ),
        (
            json!({"osm": "/data/x.osm.pbf"}),
            disc.clone(),
            "map.osm",
            "/data/x.osm.pbf",
        ),
        (grid.clone(), raster("risk.pgm"), "traps.image", "risk.pgm"),
        (
            grid.clone(),
            json!([disc.clone(), raster("r.png")]),
            "traps[1].image",
            "r.png",
        ),
    ];
    for (map, traps, field, name) in cases {
        let v = json!({"map": map, "traps": traps, "robots": robots, "k": 1});
        let e = Problem::from_json_with(&v, &NoFiles, "request")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            format!("request: {field}: names the file `{name}`, but this problem may read no files (give the data inline)")
        );
    }
    // A GeoJSON layer needs an OSM map: from a store that refuses everything else.
    struct OnlyMap(Store);
    impl Files for OnlyMap {
        fn open(&self, name: &str, file: &str, field: &str) -> Result<Opened> {
            if field == "map.osm" {
                self.0.open(name, file, field)
            } else {
                NoFiles.open(name, file, field)
            }
        }
    }
    let osm = std::fs::read(root().join("data/osm/bautzen.osm")).unwrap();
    let only = OnlyMap(Store::with(&[("b.osm", &osm)]));
    let v = json!({"map": {"osm": "b.osm"}, "traps": [disc, {"model": "geojson", "file": "z.geojson"}], "robots": robots, "k": 1});
    let e = Problem::from_json_with(&v, &only, "request")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "request: traps[1].file: names the file `z.geojson`, but this problem may read no files (give the data inline)");

    // Inline data needs no file.
    let v = json!({"map": grid, "traps": {"model": "disc", "radius": 1, "p": 0.1}, "robots": {"count": 2, "start": [0, 0], "goal": [2, 1]}, "k": 1});
    let p = Problem::from_json_with(&v, &NoFiles, "request").unwrap();
    assert_eq!(p.map.graph.num_vertices(), 6);
}

#[test]
fn hostile_names_are_quoted_short_and_printable() {
    let long = format!("{}\u{1b}[31m\n.map", "a/".repeat(5000));
    let v = on_movingai(&long, json!({"model": "disc", "radius": 1, "p": 0.1}));
    let within = Within::new(std::env::temp_dir()).unwrap();
    for files in [&NoFiles as &dyn Files, &within] {
        let e = Problem::from_json_with(&v, files, "request")
            .unwrap_err()
            .to_string();
        assert!(e.len() < 300, "{} bytes: {e}", e.len());
        assert!(!e.chars().any(char::is_control), "{e:?}");
    }
}

#[test]
fn store_files_past_their_limit_are_too_large() {
    // MovingAI: a file one byte over the limit, and an endless one.
    let over = vec![b' '; maps::grid::MAX_MOVINGAI_BYTES as usize + 1];
    let mut store = Store::with(&[("big.map", &over)]);
    store.endless.push("endless.map".into());
    let disc = json!({"model": "disc", "radius": 1, "p": 0.1});
    for name in ["big.map", "endless.map"] {
        let e = Problem::from_json_with(&on_movingai(name, disc.clone()), &store, "request")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            format!(
                "upload {name}: too large: more than {} bytes",
                maps::grid::MAX_MOVINGAI_BYTES
            )
        );
    }
    // A risk image and a ROS image that never end.
    let mut store = Store::with(&[
        ("a.map", SMALL_MAP.as_bytes()),
        ("m/a.yaml", SMALL_YAML.as_bytes()),
    ]);
    store.endless = vec!["r.pgm".into(), "m/m.pgm".into(), "z.geojson".into()];
    let e = Problem::from_json_with(&on_movingai("a.map", raster("r.pgm")), &store, "request")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("request: traps.image: upload r.pgm: too large: more than "),
        "{e}"
    );
    let ros = json!({"map": {"ros": "m/a.yaml"}, "traps": disc, "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1});
    let e = Problem::from_json_with(&ros, &store, "request")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("upload m/m.pgm: too large: more than "),
        "{e}"
    );
    // A GeoJSON layer past the JSON limit.
    let xml = br#"<osm version="0.6"><node id="1" lat="51.0" lon="14.0"/><node id="2" lat="51.001" lon="14.0"/>
        <way id="10"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/></way></osm>"#;
    store.files.insert("t.osm".into(), xml.to_vec());
    let v = json!({"map": {"osm": "t.osm"}, "traps": {"model": "geojson", "file": "z.geojson"},
        "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1});
    let e = Problem::from_json_with(&v, &store, "request")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "request: traps.file: upload z.geojson: too large: more than {MAX_JSON_BYTES} bytes"
        )
    );
}
