//! Fuzzes the problem-file reader: arbitrary bytes, parsed as JSON, then `Problem::from_json`
//! (map paths resolve against an empty directory, so only inline grids and graphs load); a
//! problem that loads gets its first robot's shortest path evaluated.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(value) = serde_json::from_slice::<serde_json::Value>(data) else {
        return;
    };
    let base = std::path::Path::new("/nonexistent-ksurv-fuzz");
    let Ok(problem) = ksurv::problem::Problem::from_json(&value, base, "fuzz.json") else {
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
