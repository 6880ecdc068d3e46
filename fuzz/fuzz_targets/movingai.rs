//! Fuzzes the MovingAI `.map` parser (`maps::grid::parse_movingai`) with both neighbourhoods;
//! a map that loads gets a shortest path evaluated.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for nb in [4, 8] {
        if let Ok(map) = ksurv::maps::grid::parse_movingai(data, nb, "fuzz.map") {
            common::evaluate_one_path(map);
        }
    }
});
