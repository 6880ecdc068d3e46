//! Fuzzes the paths-file reader: arbitrary bytes, written to a file and read by
//! `Problem::read_paths` (the CLI's bounded reader and `parse_paths`) against a fixed 3x3
//! problem with two robots; accepted paths are evaluated exactly.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn problem() -> &'static ksurv::problem::Problem {
    static P: OnceLock<ksurv::problem::Problem> = OnceLock::new();
    P.get_or_init(|| {
        let json = serde_json::json!({
            "map": {"grid": ["...", ".@.", "..."]},
            "traps": {"model": "disc", "radius": 1, "p": 0.1},
            "robots": {"count": 2, "start": [0, 0], "goal": [2, 2]},
            "k": 1
        });
        ksurv::problem::Problem::from_json(&json, std::path::Path::new("."), "fixed.json").unwrap()
    })
}

fuzz_target!(|data: &[u8]| {
    let p = problem();
    let Ok(paths) = p.read_paths(&common::input_file("paths.json", data)) else {
        return;
    };
    assert_eq!(paths.len(), 2);
    let ev = ksurv::eval::evaluate(
        &p.traps,
        &p.map.graph,
        &paths,
        1,
        ksurv::eval::Method::Exact,
    )
    .unwrap();
    assert_eq!(ev.distribution.len(), 3);
});
