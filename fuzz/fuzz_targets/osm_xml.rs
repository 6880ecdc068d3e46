//! Fuzzes the OSM reader on XML input (`maps::osm::read_osm`, plain and gzip by magic bytes),
//! with and without densification; a map that loads gets a shortest path evaluated.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for spacing in [None, Some(50.0)] {
        if let Ok(map) = ksurv::maps::osm::read_osm(data, spacing, "fuzz.osm") {
            common::evaluate_one_path(map);
        }
    }
});
