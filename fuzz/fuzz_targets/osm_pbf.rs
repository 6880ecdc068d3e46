//! Fuzzes the OSM PBF reader through its file entry point (`maps::osm::load_osm_with`: the
//! bounded reader, the blob, node, reference and vertex limits): only inputs that
//! `detect_format` takes for PBF (seed the corpus with PBF files), keeping every component and
//! dropping the components under 200 nodes; a map that loads gets a shortest path evaluated.
#![no_main]

#[path = "common.rs"]
mod common;

use ksurv::maps::osm::{detect_format, load_osm_with, OsmFormat, DEFAULT_MIN_COMPONENT};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if detect_format(data) != OsmFormat::Pbf {
        return;
    }
    let path = common::input_file("fuzz.osm.pbf", data);
    for min_component in [0, DEFAULT_MIN_COMPONENT] {
        if let Ok(map) = load_osm_with(&path, None, min_component) {
            common::evaluate_one_path(map);
        }
    }
});
