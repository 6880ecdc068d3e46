//! Fuzzes the problem-file reader: arbitrary bytes, written to a file and read by
//! `problem::read_json` (the CLI's bounded reader, 64 MiB limit, duplicate keys refused), then
//! `Problem::from_json` (map paths resolve against a missing directory, so only inline grids
//! and graphs load, with the cell and vertex limits); a problem that loads gets its robots'
//! shortest paths evaluated.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = common::input_file("problem.json", data);
    let Ok(value) = ksurv::problem::read_json(&path) else {
        return;
    };
    let Ok(problem) = ksurv::problem::Problem::from_json(&value, common::no_base(), "fuzz.json")
    else {
        return;
    };
    let g = &problem.map.graph;
    if g.num_vertices() > 20_000 || problem.n() > 24 {
        return;
    }
    let w: Vec<f64> = (0..g.num_vertices() as u32)
        .flat_map(|v| g.neighbor_lengths(v).to_vec())
        .collect();
    let paths: Vec<Vec<u32>> = problem
        .robots
        .iter()
        .map(|r| {
            ksurv::plan::paths::shortest_path(g, &w, r.start, r.goal).expect("validated reachable")
        })
        .collect();
    for (i, p) in paths.iter().enumerate() {
        problem.check_path(i, p).expect("a shortest path is valid");
    }
    let ev = ksurv::eval::evaluate(
        &problem.traps,
        g,
        &paths,
        problem.k,
        ksurv::eval::Method::Exact,
    )
    .expect("n <= 24");
    let total: f64 = ev.distribution.iter().sum();
    assert!((total - 1.0).abs() < 1e-6, "distribution sums to {total}");
});
