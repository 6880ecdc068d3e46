//! Fuzzes the MovingAI `.map` reader through its file entry point (`maps::grid::load_movingai`:
//! the bounded reader, the cell limit on the header) with both neighbourhoods; a map that
//! loads gets a shortest path evaluated.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = common::input_file("fuzz.map", data);
    for nb in [4, 8] {
        if let Ok(map) = ksurv::maps::grid::load_movingai(&path, nb) {
            common::evaluate_one_path(map);
        }
    }
});
