//! Fuzzes the OSM reader on XML input through its file entry point
//! (`maps::osm::load_osm_with`: the bounded reader, the node, reference and vertex limits;
//! plain and gzip by magic bytes, the file named to match), without densification and
//! keeping every component, and at 50 m dropping the components under 200 nodes; a map that
//! loads gets a shortest path evaluated.
#![no_main]

#[path = "common.rs"]
mod common;

use ksurv::maps::osm::{detect_format, load_osm_with, OsmFormat, DEFAULT_MIN_COMPONENT};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let name = match detect_format(data) {
        OsmFormat::XmlGz => "fuzz.osm.gz",
        OsmFormat::Xml => "fuzz.osm",
        OsmFormat::Pbf => return,
    };
    let path = common::input_file(name, data);
    for (spacing, min_component) in [(None, 0), (Some(50.0), DEFAULT_MIN_COMPONENT)] {
        if let Ok(map) = load_osm_with(&path, spacing, min_component) {
            common::evaluate_one_path(map);
        }
    }
});
