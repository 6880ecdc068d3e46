//! Fuzzes the ROS `map_server` reader at the bytes level: the input is split at the first NUL
//! byte into YAML text and image bytes (PGM or PNG), which go through `parse_yaml`,
//! `decode_image`, `free_mask` and `grid::build` exactly as `load_ros` does; a map that loads
//! gets a shortest path evaluated. Without a NUL, the whole input is the image, with a fixed
//! valid YAML. When the YAML names the image `m.pgm`, both are also written to files and loaded
//! by `load_ros` (the bounded readers of the YAML and the image), which must give the same
//! graph.
#![no_main]

#[path = "common.rs"]
mod common;

use ksurv::maps::{grid, ros};
use libfuzzer_sys::fuzz_target;

const YAML: &str = "image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";

fuzz_target!(|data: &[u8]| {
    let (yaml, image) = match data.iter().position(|&b| b == 0) {
        Some(i) => match std::str::from_utf8(&data[..i]) {
            Ok(t) => (t, &data[i + 1..]),
            Err(_) => return,
        },
        None => (YAML, data),
    };
    let text = yaml;
    let Ok(yaml) = ros::parse_yaml(text, "fuzz.yaml") else {
        return;
    };
    let from_files = (yaml.image == "m.pgm").then(|| {
        common::input_file("m.pgm", image);
        ros::load_ros(&common::input_file("fuzz.yaml", text.as_bytes()), 4)
    });
    let Ok(raster) = ros::decode_image(image, "fuzz.pgm") else {
        return;
    };
    let passable = ros::free_mask(&raster, &yaml);
    assert_eq!(passable.len(), raster.width * raster.height);
    let frame = grid::GridFrame::World {
        resolution: yaml.resolution,
        origin: [yaml.origin[0], yaml.origin[1]],
    };
    let map = grid::build(raster.width, raster.height, &passable, 4, frame)
        .expect("the mask has one entry per pixel");
    if let Some(loaded) = from_files {
        let loaded = loaded.expect("load_ros takes what the bytes-level reader takes");
        assert_eq!(
            (loaded.graph.num_vertices(), loaded.graph.num_edges()),
            (map.graph.num_vertices(), map.graph.num_edges())
        );
    }
    common::evaluate_one_path(map);
});
