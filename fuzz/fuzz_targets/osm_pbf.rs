//! Fuzzes the OSM PBF reader: the input is prefixed with nothing, so `read_osm` detects PBF
//! only when the input starts like one (seed the corpus with PBF files); a map that loads gets
//! a shortest path evaluated.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if ksurv::maps::osm::detect_format(data) != ksurv::maps::osm::OsmFormat::Pbf {
        return;
    }
    if let Ok(map) = ksurv::maps::osm::read_osm(data, None, "fuzz.osm.pbf") {
        common::evaluate_one_path(map);
    }
});
