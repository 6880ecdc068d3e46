//! Shared by the fuzz targets: the input written to a scratch file, so that it is read through
//! the same bounded, size-checked entry points as the CLI's (`maps::read_limited`, the OSM
//! reader's `Read::take` and its node, reference and vertex limits); and after a successful
//! load, a small evaluation, so that a map that loads but is malformed inside (a bad edge, a
//! NaN coordinate) is caught by the core.
#![allow(dead_code)] // each target uses its own part

use ksurv::eval::{evaluate, Method};
use ksurv::maps::Map;
use ksurv::problem::{Problem, Robot, TrapSpec};
use std::path::PathBuf;
use std::sync::OnceLock;

/// Writes `data` to `name` in this process's scratch directory (under the system temporary
/// directory, one per process, so parallel fuzzing jobs do not share files) and returns its
/// path.
pub fn input_file(name: &str, data: &[u8]) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("ksurv-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("create the scratch directory");
        d
    });
    let path = dir.join(name);
    std::fs::write(&path, data).expect("write the fuzz input");
    path
}

/// A directory that does not exist, as the base of problem files: map files named by a
/// relative path do not load.
pub fn no_base() -> &'static std::path::Path {
    std::path::Path::new("/nonexistent-ksurv-fuzz")
}

/// Maps larger than this are only loaded, not evaluated (keeps each run fast).
const EVAL_LIMIT: usize = 20_000;

/// Plans one robot from vertex 0 to the last vertex of 0's component along a shortest path
/// and evaluates it exactly and by Monte Carlo under disc traps. Panics only on a library bug.
pub fn evaluate_one_path(map: Map) {
    let g = &map.graph;
    let n = g.num_vertices();
    if n == 0 || n > EVAL_LIMIT {
        return;
    }
    let comps = g.components();
    let goal = (0..n).rev().find(|&v| comps[v] == comps[0]).unwrap() as u32;
    let problem = match Problem::new(
        map,
        TrapSpec::Disc {
            radius: 1.0,
            p: 0.05,
        },
        vec![Robot { start: 0, goal }; 2],
        1,
        "fuzz",
    ) {
        Ok(p) => p,
        Err(_) => return,
    };
    let g = &problem.map.graph;
    let w: Vec<f64> = (0..n as u32)
        .flat_map(|v| g.neighbor_lengths(v).to_vec())
        .collect();
    let path = ksurv::plan::paths::shortest_path(g, &w, 0, goal).expect("same component");
    problem
        .check_path(0, &path)
        .expect("a shortest path is a valid path");
    let paths = vec![path.clone(), path];
    let exact = evaluate(&problem.traps, g, &paths, 1, Method::Exact).expect("exact");
    let s = exact.survive_k(1);
    assert!((-1e-9..=1.0 + 1e-9).contains(&s), "Survive_1 = {s}");
    let _ = evaluate(
        &problem.traps,
        g,
        &paths,
        1,
        Method::MonteCarlo {
            samples: 64,
            seed: 1,
        },
    );
}
