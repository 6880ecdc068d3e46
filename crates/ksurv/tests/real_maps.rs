//! Real maps from the repository's `data/` folder: ROS map_server maps and OpenStreetMap extracts load with
//! independently derived vertex and edge counts, their different encodings agree, corrupt and
//! truncated files are refused with a message, and problem files on them snap starts and goals
//! to sensible vertices. (MovingAI counts are checked in `vectors.rs`.)
//!
//! The expected counts were derived outside this crate, by a Python script (pyosmium + numpy +
//! Pillow; `real_maps_reference.py` beside this file), from the same rules:
//! * ROS: free iff `(255 − v) / 255 < free_thresh` on the 8-bit PGM; 4-edges are horizontally or
//!   vertically adjacent free pairs, 8-edges add diagonals whose two orthogonal cells are free.
//! * OSM: ways with a `highway` tag, `area != yes`, `highway ∉ {construction, proposed}`;
//!   vertices are their nodes present in the file; edges the distinct unordered pairs of
//!   consecutive present nodes; with spacing `s` each edge of haversine length `L` adds
//!   `max(1, ⌈L / s⌉) − 1` vertices and as many edges. The XML files were read both with
//!   pyosmium and with Python's ElementTree, with identical results.

use ksurv::graph::VertexId;
use ksurv::maps::{self, osm, ros, MapKind};
use ksurv::problem::Problem;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file in the repository's `data/` folder.
fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(rel)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ksurv-real-maps-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn counts(map: &maps::Map) -> (usize, usize) {
    (map.graph.num_vertices(), map.graph.num_edges())
}

/// Coordinates and edges of a graph.
type Fingerprint = (Vec<[f64; 2]>, Vec<(VertexId, VertexId, f64)>);

/// Coordinates and edges, for comparing two loads of the same data exactly.
fn fingerprint(map: &maps::Map) -> Fingerprint {
    (map.graph.coords().to_vec(), map.graph.edges().collect())
}

// ---------------------------------------------------------------- ROS

#[test]
fn ros_turtlebot3_counts_and_frame() {
    let yaml = data("ros/turtlebot3/map.yaml");
    let m4 = ros::load_ros(&yaml, 4).unwrap();
    let m8 = ros::load_ros(&yaml, 8).unwrap();
    assert_eq!(counts(&m4), (7939, 15535));
    assert_eq!(counts(&m8), (7939, 30717));
    let info = m4.grid().expect("a grid map");
    assert_eq!((info.width, info.height), (384, 384));
    // World metres, y up: origin [-10, -10], 0.05 m per cell, cell centres.
    for v in [0, 1234, 7938] {
        let (x, y) = info.cell(v);
        let c = m4.graph.coord(v);
        let want = [
            -10.0 + 0.05 * (x as f64 + 0.5),
            -10.0 + 0.05 * ((384 - y) as f64 - 0.5),
        ];
        assert!(
            (c[0] - want[0]).abs() < 1e-9 && (c[1] - want[1]).abs() < 1e-9,
            "{c:?} vs {want:?}"
        );
    }
    let (u, w, len) = m4.graph.edges().next().unwrap();
    assert!((len - 0.05).abs() < 1e-12 && m4.graph.edge_length(w, u) == Some(len));
    assert!(m8
        .graph
        .edges()
        .any(|(_, _, l)| (l - 0.05 * std::f64::consts::SQRT_2).abs() < 1e-12));
}

#[test]
fn ros_nav2_depot_counts() {
    let yaml = data("ros/nav2/depot.yaml");
    // free_thresh 0.25: both 254 (p = 0.004) and 205 (p = 0.196) are free, 0 is occupied.
    assert_eq!(counts(&ros::load_ros(&yaml, 4).unwrap()), (179481, 353658));
    assert_eq!(counts(&ros::load_ros(&yaml, 8).unwrap()), (179481, 701986));
}

/// Writes `map.yaml` (with `extra` lines replacing the defaults) and returns its path.
fn write_yaml(dir: &Path, image: &str, replace: &[(&str, &str)]) -> PathBuf {
    let mut text = format!(
        "image: {image}\nresolution: 0.050000\norigin: [-10.000000, -10.000000, 0.000000]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    );
    for (from, to) in replace {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let path = dir.join("map.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The turtlebot3 image's header length, size and pixels.
fn turtlebot3_pixels() -> (usize, usize, Vec<u8>) {
    let raster = ros::decode_image(
        &std::fs::read(data("ros/turtlebot3/map.pgm")).unwrap(),
        "map.pgm",
    )
    .unwrap();
    (
        raster.width,
        raster.height,
        raster.samples.iter().map(|&s| s as u8).collect(),
    )
}

fn write_png(
    path: &Path,
    w: usize,
    h: usize,
    color: png::ColorType,
    depth: png::BitDepth,
    bytes: &[u8],
) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
    enc.set_color(color);
    enc.set_depth(depth);
    let mut writer = enc.write_header().unwrap();
    writer.write_image_data(bytes).unwrap();
    writer.finish().unwrap();
}

#[test]
fn ros_png_and_plain_pgm_give_the_same_graph() {
    let reference = fingerprint(&ros::load_ros(&data("ros/turtlebot3/map.yaml"), 8).unwrap());
    let (w, h, px) = turtlebot3_pixels();
    let dir = temp_dir("ros-png");
    use png::{BitDepth, ColorType};
    // Alpha (all opaque here) is averaged in with the colour channels in trinary mode, as in
    // map_server, which brightens the pixels; scale mode leaves opaque pixels as they are.
    let variants: Vec<(&str, ColorType, BitDepth, Vec<u8>, &str)> = vec![
        (
            "grey8.png",
            ColorType::Grayscale,
            BitDepth::Eight,
            px.clone(),
            "trinary",
        ),
        (
            "grey16.png",
            ColorType::Grayscale,
            BitDepth::Sixteen,
            px.iter().flat_map(|&v| [v, v]).collect(),
            "trinary",
        ),
        (
            "ga.png",
            ColorType::GrayscaleAlpha,
            BitDepth::Eight,
            px.iter().flat_map(|&v| [v, 255]).collect(),
            "scale",
        ),
        (
            "rgb.png",
            ColorType::Rgb,
            BitDepth::Eight,
            px.iter().flat_map(|&v| [v, v, v]).collect(),
            "trinary",
        ),
        (
            "rgba.png",
            ColorType::Rgba,
            BitDepth::Eight,
            px.iter().flat_map(|&v| [v, v, v, 255]).collect(),
            "scale",
        ),
    ];
    for (name, color, depth, bytes, mode) in variants {
        write_png(&dir.join(name), w, h, color, depth, &bytes);
        let yaml = write_yaml(
            &dir,
            name,
            &[("negate: 0", &format!("negate: 0\nmode: {mode}"))],
        );
        let map = ros::load_ros(&yaml, 8).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            fingerprint(&map) == reference,
            "{name} differs from the PGM"
        );
    }
    // Trinary with alpha: unknown grey 205 becomes (3 * 205 + 255) / 4 = 217.5, p = 0.147: free.
    for name in ["ga.png", "rgba.png"] {
        let map = ros::load_ros(&write_yaml(&dir, name, &[]), 4).unwrap();
        assert_eq!(map.graph.num_vertices(), 384 * 384 - 795, "{name}");
    }
    // P2 (plain) with a comment and 16-bit P5 with maxval 65535.
    let mut plain = format!("P2\n# plain copy\n{w} {h}\n255\n");
    for row in px.chunks(w) {
        plain.push_str(
            &row.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(" "),
        );
        plain.push('\n');
    }
    std::fs::write(dir.join("plain.pgm"), plain).unwrap();
    let map = ros::load_ros(&write_yaml(&dir, "plain.pgm", &[]), 8).unwrap();
    assert!(fingerprint(&map) == reference, "P2 differs");
    let mut p16 = format!("P5 {w} {h} 65535\n").into_bytes();
    p16.extend(px.iter().flat_map(|&v| (u16::from(v) * 257).to_be_bytes()));
    std::fs::write(dir.join("p16.pgm"), p16).unwrap();
    let map = ros::load_ros(&write_yaml(&dir, "p16.pgm", &[]), 8).unwrap();
    assert!(fingerprint(&map) == reference, "16-bit P5 differs");
    // Absolute image path.
    let abs = data("ros/turtlebot3/map.pgm");
    let map = ros::load_ros(&write_yaml(&dir, abs.to_str().unwrap(), &[]), 8).unwrap();
    assert!(fingerprint(&map) == reference, "absolute path differs");
}

#[test]
fn ros_negate_and_modes() {
    let dir = temp_dir("ros-modes");
    std::fs::copy(data("ros/turtlebot3/map.pgm"), dir.join("map.pgm")).unwrap();
    // negate: dark pixels are free, so only the 795 black (0) cells are.
    let map = ros::load_ros(
        &write_yaml(&dir, "map.pgm", &[("negate: 0", "negate: 1")]),
        4,
    )
    .unwrap();
    assert_eq!(map.graph.num_vertices(), 795);
    // scale is like trinary for a grey image without alpha.
    let map = ros::load_ros(
        &write_yaml(&dir, "map.pgm", &[("negate: 0", "negate: 0\nmode: scale")]),
        4,
    )
    .unwrap();
    assert_eq!(counts(&map), (7939, 15535));
    // raw: values are occupancy percentages; 0 is free, 205 and 254 unknown.
    let map = ros::load_ros(
        &write_yaml(&dir, "map.pgm", &[("negate: 0", "mode: raw")]),
        4,
    )
    .unwrap();
    assert_eq!(map.graph.num_vertices(), 795);
    // A looser threshold frees the 205 (unknown) cells too.
    let map = ros::load_ros(
        &write_yaml(
            &dir,
            "map.pgm",
            &[("free_thresh: 0.196", "free_thresh: 0.2")],
        ),
        4,
    )
    .unwrap();
    assert_eq!(map.graph.num_vertices(), 384 * 384 - 795);
}

fn ros_err(yaml: &Path) -> String {
    match ros::load_ros(yaml, 4) {
        Ok(m) => panic!(
            "{} loaded ({} vertices), expected an error",
            yaml.display(),
            m.graph.num_vertices()
        ),
        Err(e) => e.to_string(),
    }
}

#[test]
fn ros_bad_yaml_values_are_errors() {
    let dir = temp_dir("ros-yaml");
    std::fs::copy(data("ros/turtlebot3/map.pgm"), dir.join("map.pgm")).unwrap();
    let cases: &[(&str, &str, &str)] = &[
        (
            "resolution: 0.050000",
            "resolution: nan",
            "resolution: nan is not a finite number",
        ),
        (
            "resolution: 0.050000",
            "resolution: .NaN",
            "resolution: `.NaN` is not a number",
        ),
        (
            "resolution: 0.050000",
            "resolution: -0.05",
            "resolution: -0.05 must be a finite positive",
        ),
        (
            "resolution: 0.050000",
            "resolution: 0",
            "resolution: 0 must be a finite positive",
        ),
        (
            "resolution: 0.050000",
            "resolution: inf",
            "resolution: inf is not a finite number",
        ),
        (
            "resolution: 0.050000",
            "",
            "resolution: missing required key",
        ),
        (
            "origin: [-10.000000, -10.000000, 0.000000]",
            "origin: [-10, nan, 0]",
            "origin: nan is not a finite",
        ),
        (
            "origin: [-10.000000, -10.000000, 0.000000]",
            "origin: [-10, -10]",
            "origin: has 2 values",
        ),
        ("negate: 0", "negate: maybe", "negate: `maybe` must be 0, 1"),
        (
            "free_thresh: 0.196",
            "free_thresh: -0.1",
            "free_thresh: -0.1 is outside [0, 1]",
        ),
        (
            "occupied_thresh: 0.65",
            "occupied_thresh: 0.1",
            "free_thresh: 0.196 is above occupied_thresh 0.1",
        ),
        (
            "negate: 0",
            "negate: 0\nmode: binary",
            "mode: `binary` must be trinary, scale or raw",
        ),
        (
            "negate: 0",
            "negate: 0\ncolour: red",
            "unknown key `colour`",
        ),
        ("negate: 0", "negate: 0\nnegate: 1", "key `negate` repeats"),
        (
            "image: map.pgm",
            "image: missing.pgm",
            "image: cannot read `missing.pgm`",
        ),
        ("image: map.pgm", "image: .", "image: `.`"),
        (
            "image: map.pgm",
            "image:",
            "image: must name the image file",
        ),
    ];
    for (from, to, want) in cases {
        let msg = ros_err(&write_yaml(&dir, "map.pgm", &[(from, to)]));
        assert!(
            msg.contains("map.yaml: ") && msg.contains(want),
            "{to:?}: got `{msg}`, want `{want}`"
        );
    }
    std::fs::write(dir.join("bin.yaml"), [0xff, 0xfe, 0x00]).unwrap();
    assert!(ros_err(&dir.join("bin.yaml")).contains("not UTF-8"));
    let e = ros::load_ros(&dir.join("no-such.yaml"), 4)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no-such.yaml"), "{e}");
    let e = ros::load_ros(&write_yaml(&dir, "map.pgm", &[]), 6)
        .unwrap_err()
        .to_string();
    assert!(e.contains("neighborhood: 6 must be 4 or 8"), "{e}");
}

#[test]
fn ros_corrupt_and_lying_images_are_errors() {
    let dir = temp_dir("ros-images");
    let pgm = std::fs::read(data("ros/turtlebot3/map.pgm")).unwrap();
    let header_end = pgm.len() - 384 * 384;
    let mut cases: Vec<(String, Vec<u8>, &str)> = vec![
        (
            "lying P5".into(),
            b"P5 2000000000 2000000000 255\n\x00\x00".to_vec(),
            "exceed the limit",
        ),
        (
            "lying P5 within limit".into(),
            b"P5 2000 2000 255\n\x00\x00\x00".to_vec(),
            "only 3 bytes follow",
        ),
        (
            "lying P5 16-bit".into(),
            b"P5 100 100 65535\n"
                .iter()
                .copied()
                .chain([0u8; 10000])
                .collect(),
            "(20000 bytes) but only 10000",
        ),
        (
            "lying P2".into(),
            b"P2 2000 2000 255\n0 0 0\n".to_vec(),
            "samples but only",
        ),
        ("zero width".into(), b"P5 0 10 255\n".to_vec(), "is empty"),
        ("maxval 0".into(), b"P5 1 1 0\n\x00".to_vec(), "maxval 0"),
        (
            "PPM".into(),
            b"P6 1 1 255\n\x00\x00\x00".to_vec(),
            "a PPM colour image",
        ),
        ("empty".into(), Vec::new(), "an empty file"),
        ("text".into(), b"hello".to_vec(), "not a PGM or PNG"),
    ];
    for cut in [
        1,
        2,
        5,
        header_end - 1,
        header_end,
        header_end + 1000,
        pgm.len() - 1,
    ] {
        cases.push((format!("PGM cut at {cut}"), pgm[..cut].to_vec(), ""));
    }
    // A PNG whose IHDR claims 60000 x 60000 pixels.
    let (w, h, px) = turtlebot3_pixels();
    write_png(
        &dir.join("ok.png"),
        w,
        h,
        png::ColorType::Grayscale,
        png::BitDepth::Eight,
        &px,
    );
    let png_bytes = std::fs::read(dir.join("ok.png")).unwrap();
    let mut lying = png_bytes.clone();
    lying[16..20].copy_from_slice(&60000u32.to_be_bytes());
    lying[20..24].copy_from_slice(&60000u32.to_be_bytes());
    cases.push(("lying PNG (bad CRC)".into(), lying.clone(), "PNG"));
    let crc = crc32(&lying[12..29]);
    lying[29..33].copy_from_slice(&crc.to_be_bytes());
    cases.push(("lying PNG".into(), lying, ""));
    let mut big = png_bytes.clone();
    big[16..20].copy_from_slice(&2000u32.to_be_bytes());
    big[20..24].copy_from_slice(&2000u32.to_be_bytes());
    let crc = crc32(&big[12..29]);
    big[29..33].copy_from_slice(&crc.to_be_bytes());
    cases.push(("PNG header larger than its data".into(), big, "more than"));
    for cut in [
        8,
        20,
        40,
        png_bytes.len() / 2,
        png_bytes.len() - 12,
        png_bytes.len() - 1,
    ] {
        cases.push((format!("PNG cut at {cut}"), png_bytes[..cut].to_vec(), ""));
    }
    let mut flipped = png_bytes.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x55;
    cases.push(("PNG with a flipped byte".into(), flipped, "invalid PNG"));
    for (name, bytes, want) in cases {
        std::fs::write(dir.join("img"), &bytes).unwrap();
        let msg = ros_err(&write_yaml(&dir, "img", &[]));
        assert!(
            msg.contains("img: ") && msg.contains(want),
            "{name}: `{msg}` lacks `{want}`"
        );
    }
}

/// CRC-32 (PNG chunks), for rewriting a header in tests.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                0xedb8_8320 ^ (crc >> 1)
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

// ---------------------------------------------------------------- OSM

struct OsmCase {
    file: &'static str,
    counts: [(Option<f64>, (usize, usize)); 3],
    centre: [f64; 2],
    total_m: f64,
    /// Edges between distinct nodes at identical coordinates (length 0).
    zero_edges: usize,
}

const OSM_CASES: [OsmCase; 3] = [
    OsmCase {
        file: "osm/bautzen.osm",
        counts: [
            (None, (317, 326)),
            (Some(25.0), (520, 529)),
            (Some(10.0), (1073, 1082)),
        ],
        centre: [14.40762475, 51.19841485],
        total_m: 9257.737,
        zero_edges: 0,
    },
    OsmCase {
        file: "osm/monaco.osm.gz",
        counts: [
            (None, (4709, 5093)),
            (Some(25.0), (6092, 6476)),
            (Some(10.0), (10469, 10853)),
        ],
        centre: [7.42180975, 43.7368671],
        total_m: 82342.775,
        zero_edges: 0,
    },
    OsmCase {
        file: "osm/andorra.osm.pbf",
        counts: [
            (None, (38538, 38971)),
            (Some(25.0), (54769, 55202)),
            (Some(10.0), (104296, 104729)),
        ],
        centre: [1.61267765, 42.5557031],
        total_m: 853797.943,
        zero_edges: 29,
    },
];

#[test]
fn osm_counts_lengths_and_projection() {
    for case in &OSM_CASES {
        let path = data(case.file);
        for &(spacing, want) in &case.counts {
            let map = osm::load_osm(&path, spacing).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(counts(&map), want, "{} spacing {spacing:?}", case.file);
            let MapKind::Geo(geo) = map.kind else {
                panic!("not a geographic map")
            };
            assert!(
                (geo.lon0 - case.centre[0]).abs() < 1e-9
                    && (geo.lat0 - case.centre[1]).abs() < 1e-9,
                "{geo:?}"
            );
            // Densification keeps the total great-circle length and bounds every edge.
            let total: f64 = map.graph.edges().map(|e| e.2).sum();
            assert!(
                (total - case.total_m).abs() < 0.01,
                "{}: total {total} m",
                case.file
            );
            if let Some(s) = spacing {
                assert!(map.graph.edges().all(|e| e.2 <= s * (1.0 + 1e-12)));
            }
            assert_eq!(
                map.graph.edges().filter(|e| e.2 == 0.0).count(),
                case.zero_edges,
                "{}",
                case.file
            );
            // Projected edge lengths agree with the great-circle lengths (local, equirectangular).
            for (u, v, len) in map.graph.edges().step_by(97) {
                let (a, b) = (map.graph.coord(u), map.graph.coord(v));
                let planar = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                assert!(
                    (planar - len).abs() <= 0.01 * len + 0.05,
                    "{}: {planar} vs {len}",
                    case.file
                );
            }
            // Notation round trip: vertices are named [lon, lat] near the centre.
            let ll = map.vertex_notation(0);
            assert!(
                (ll[0] - case.centre[0]).abs() < 0.5 && (ll[1] - case.centre[1]).abs() < 0.5,
                "{ll:?}"
            );
        }
    }
}

#[test]
fn osm_xml_and_gz_give_the_same_graph() {
    let dir = temp_dir("osm-gz");
    // bautzen: XML as shipped, gzipped here.
    let xml = std::fs::read(data("osm/bautzen.osm")).unwrap();
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(&xml).unwrap();
    std::fs::write(dir.join("bautzen.osm.gz"), enc.finish().unwrap()).unwrap();
    // monaco: gzip as shipped, decompressed here.
    let gz = std::fs::read(data("osm/monaco.osm.gz")).unwrap();
    let mut plain = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::MultiGzDecoder::new(&gz[..]), &mut plain)
        .unwrap();
    std::fs::write(dir.join("monaco.osm"), &plain).unwrap();
    for spacing in [None, Some(25.0)] {
        for (a, b) in [
            (data("osm/bautzen.osm"), dir.join("bautzen.osm.gz")),
            (dir.join("monaco.osm"), data("osm/monaco.osm.gz")),
        ] {
            let (ma, mb) = (
                osm::load_osm(&a, spacing).unwrap(),
                osm::load_osm(&b, spacing).unwrap(),
            );
            assert!(
                fingerprint(&ma) == fingerprint(&mb),
                "{} vs {}",
                a.display(),
                b.display()
            );
        }
    }
    // The in-memory reader gives the same graph as the file loader.
    let mem = osm::read_osm(&xml[..], Some(10.0), "bautzen").unwrap();
    assert!(
        fingerprint(&mem)
            == fingerprint(&osm::load_osm(&data("osm/bautzen.osm"), Some(10.0)).unwrap())
    );
    // A .pbf name on XML content, and a .gz name on plain XML, are refused.
    std::fs::write(dir.join("fake.osm.pbf"), &xml).unwrap();
    let e = osm::load_osm(&dir.join("fake.osm.pbf"), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("the name says an OSM PBF file"), "{e}");
    std::fs::write(dir.join("fake.osm.gz"), &xml).unwrap();
    let e = osm::load_osm(&dir.join("fake.osm.gz"), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("the name says gzip"), "{e}");
}

#[test]
fn osm_way_rules_on_a_small_file() {
    // 1-2-3-4 residential with node 3 missing (clipped): 1-2 and 4-5 stay apart.
    // 5-6 area=yes, 6-7 proposed, 7-8 construction: skipped. 2-1 again in a second way: one edge.
    // Node 9 deleted (JOSM), way 15 deleted.
    let xml = r#"<?xml version="1.0"?>
<osm version="0.6">
  <bounds minlat="0" minlon="0" maxlat="1" maxlon="1"/>
  <node id="1" lat="51.0" lon="14.0"/>
  <node id="2" lat="51.0" lon="14.001"><tag k="highway" v="crossing"/></node>
  <node id="4" lat="51.0" lon="14.003"/>
  <node id="5" lat="51.0" lon="14.004"/>
  <node id="6" lat="51.001" lon="14.004"/>
  <node id="7" lat="51.002" lon="14.004"/>
  <node id="8" lat="51.003" lon="14.004"/>
  <node id="9" lat="51.004" lon="14.004" action="delete"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="5"/><tag k="highway" v="residential"/></way>
  <way id="11"><nd ref="5"/><nd ref="6"/><tag k="highway" v="pedestrian"/><tag k="area" v="yes"/></way>
  <way id="12"><nd ref="6"/><nd ref="7"/><tag k="highway" v="proposed"/></way>
  <way id="13"><nd ref="7"/><nd ref="8"/><tag k="highway" v="construction"/></way>
  <way id="14"><nd ref="2"/><nd ref="2"/><nd ref="1"/><tag k="highway" v="footway"/></way>
  <way id="15" action="delete"><nd ref="8"/><nd ref="5"/><tag k="highway" v="footway"/></way>
  <way id="16"><nd ref="8"/><nd ref="9"/><tag k="highway" v="footway"/></way>
  <way id="17"><nd ref="6"/><nd ref="8"/><tag k="building" v="yes"/></way>
  <relation id="20"><member type="way" ref="10" role=""/><tag k="type" v="route"/></relation>
</osm>"#;
    let map = osm::read_osm(xml.as_bytes(), None, "small.osm").unwrap();
    // Vertices by OSM id: 1, 2, 4, 5, 8 (8 from way 16, whose node 9 is deleted).
    assert_eq!(counts(&map), (5, 2));
    let names: Vec<[f64; 2]> = (0..5).map(|v| map.vertex_notation(v)).collect();
    let want = [
        [14.0, 51.0],
        [14.001, 51.0],
        [14.003, 51.0],
        [14.004, 51.0],
        [14.004, 51.003],
    ];
    for (got, want) in names.iter().zip(want) {
        assert!(
            (got[0] - want[0]).abs() < 1e-9 && (got[1] - want[1]).abs() < 1e-9,
            "{got:?} vs {want:?}"
        );
    }
    assert!(map.graph.edge_length(0, 1).is_some() && map.graph.edge_length(2, 3).is_some());
    assert!(
        map.graph.edge_length(1, 2).is_none(),
        "the way must break at the missing node 3"
    );
    assert_eq!(map.graph.neighbors(4), &[] as &[VertexId]);
    let expected = maps::haversine_m([14.0, 51.0], [14.001, 51.0]);
    assert!((map.graph.edge_length(0, 1).unwrap() - expected).abs() < 1e-9);
}

fn osm_err_bytes(bytes: &[u8], what: &str) -> String {
    match osm::read_osm(bytes, Some(25.0), "mem.osm") {
        Ok(m) => panic!(
            "{what}: loaded {} vertices, expected an error",
            m.graph.num_vertices()
        ),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("mem.osm: ") && msg.len() > 12,
                "{what}: `{msg}`"
            );
            msg
        }
    }
}

#[test]
fn osm_malformed_xml_is_an_error() {
    let xml = std::fs::read(data("osm/bautzen.osm")).unwrap();
    let end = xml.windows(6).rposition(|w| w == b"</osm>").unwrap() + 6;
    for cut in [
        0,
        1,
        10,
        38,
        100,
        1000,
        end / 3,
        end / 2,
        end - 100,
        end - 7,
        end - 1,
    ] {
        let msg = osm_err_bytes(&xml[..cut], &format!("cut at {cut}"));
        assert!(
            cut < 40 || msg.contains("truncated") || msg.contains("malformed"),
            "cut {cut}: {msg}"
        );
    }
    let text = String::from_utf8(xml.clone()).unwrap();
    let cases = [
        ("<osm version", "<osx version", "root element is <osx>"),
        (
            "<node id=\"25623747\"",
            "<node id=\"x25623747\"",
            "is not an integer id",
        ),
        (
            "lat=\"51.1893029\"",
            "lat=\"51.18.93029\"",
            "lat `51.18.93029` is not a number",
        ),
        ("lat=\"51.1893029\"", "lat=\"91.5\"", "not on the globe"),
        ("lon=\"14.4124978\"", "lon=\"NaN\"", "not on the globe"),
        ("lat=\"51.1893029\"", "", "needs `id`, `lat` and `lon`"),
        ("lat=\"51.1893029\"", "lat=\"51.1893029", "malformed"),
        ("<nd ref=\"", "<nd rf=\"", "<nd> has no `ref`"),
        ("</way>", "</wax>", "malformed XML"),
        ("</osm>", "</osm><osm></osm>", "second root element"),
        ("</osm>", "</osm>trailing", "text outside"),
        (
            "<node id=\"25623748\" lat=\"51.1882774\" lon=\"14.4101429\"/>",
            "<node id=\"25623747\" lat=\"51.2\" lon=\"14.4\"/>",
            "appears twice",
        ),
    ];
    for (from, to, want) in cases {
        assert!(text.contains(from), "{from}");
        let msg = osm_err_bytes(text.replacen(from, to, 1).as_bytes(), to);
        assert!(msg.contains(want), "{to}: got `{msg}`, want `{want}`");
    }
    let msg = osm_err_bytes(
        b"<osm version=\"0.6\"><node id=\"1\" lat=\"1\" lon=\"1\"/></osm>",
        "no ways",
    );
    assert!(msg.contains("no way is tagged highway"), "{msg}");
    // Oversized input is refused before it is buffered.
    let mut giant = b"<osm><node id=\"1\" lat=\"1\" lon=\"1\" note=\"".to_vec();
    giant.resize(giant.len() + (1 << 24) + 10, b'x');
    giant.extend_from_slice(b"\"/></osm>");
    let msg = osm_err_bytes(&giant, "giant attribute");
    assert!(msg.contains("bytes without a `<`"), "{msg}");
    // The same, streamed out of a small gzip file (a "zip bomb" of one element).
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(&giant).unwrap();
    let bomb = enc.finish().unwrap();
    assert!(bomb.len() < 200_000);
    let msg = osm_err_bytes(&bomb, "gzip bomb");
    assert!(msg.contains("bytes without a `<`"), "{msg}");
    let deep = format!("<osm>{}", "<a>".repeat(100));
    let msg = osm_err_bytes(deep.as_bytes(), "deep nesting");
    assert!(msg.contains("nested deeper than 64"), "{msg}");
    let msg = osm_err_bytes(b"\xff\xfe<\x00o\x00", "utf-16");
    assert!(msg.contains("mem.osm"), "{msg}");
    // Flipped bytes anywhere: an error or a graph, never a panic.
    for i in (0..xml.len()).step_by(997) {
        let mut bad = xml.clone();
        bad[i] ^= 0x20;
        let _ = osm::read_osm(&bad[..], Some(25.0), "mem.osm");
    }
}

#[test]
fn osm_corrupt_gzip_is_an_error() {
    let gz = std::fs::read(data("osm/monaco.osm.gz")).unwrap();
    for cut in [
        1,
        2,
        10,
        100,
        gz.len() / 2,
        gz.len() - 9,
        gz.len() - 4,
        gz.len() - 1,
    ] {
        let msg = osm_err_bytes(&gz[..cut], &format!("gz cut at {cut}"));
        // One byte is not yet recognisable as gzip; it is refused as XML.
        assert!(
            cut < 2 || msg.contains("cannot read the data"),
            "cut {cut}: {msg}"
        );
    }
    // Flipped bytes in the compressed body (after the header and its file name, 21 bytes) or the
    // trailer (CRC, size): always an error.
    for i in (21..gz.len()).step_by(gz.len() / 23) {
        let mut bad = gz.clone();
        bad[i] ^= 0x41;
        osm_err_bytes(&bad, &format!("gz flip at {i}"));
    }
    let mut bad = gz.clone();
    let n = bad.len();
    bad[n - 1] ^= 1; // the uncompressed size in the trailer
    osm_err_bytes(&bad, "gz size flip");
}

#[test]
fn osm_corrupt_pbf_is_an_error() {
    let pbf = std::fs::read(data("osm/andorra.osm.pbf")).unwrap();
    let dir = temp_dir("osm-pbf");
    for cut in [
        1,
        3,
        4,
        10,
        15,
        100,
        1000,
        pbf.len() / 3,
        pbf.len() / 2,
        pbf.len() - 100,
        pbf.len() - 1,
    ] {
        let msg = osm_err_bytes(&pbf[..cut], &format!("pbf cut at {cut}"));
        // Under 15 bytes the content is not recognisable as PBF (it is refused as XML), but a
        // .pbf file name makes the loader say what is wrong.
        assert!(cut < 15 || msg.contains("truncated"), "cut {cut}: {msg}");
        let file = dir.join("cut.osm.pbf");
        std::fs::write(&file, &pbf[..cut]).unwrap();
        let msg = osm::load_osm(&file, None).unwrap_err().to_string();
        assert!(
            msg.contains("truncated") || msg.contains("the name says an OSM PBF file"),
            "cut {cut}: {msg}"
        );
    }
    let mut huge_header = pbf.clone();
    huge_header[..4].copy_from_slice(&1_000_000u32.to_be_bytes());
    // The first bytes no longer look like PBF: the XML reader refuses them.
    osm_err_bytes(&huge_header, "huge header length");
    let mut huge_header = pbf.clone();
    huge_header[1] = 0x01; // 65536 + 13
    let msg = osm_err_bytes(&huge_header, "huge header length");
    assert!(msg.contains("blob header length"), "{msg}");
    // Flipped bytes: an error or (for the few bytes nobody checks) a graph, never a panic; flips
    // in a compressed block are always caught (zlib checksum or protobuf structure).
    let mut errors = 0;
    let flips: Vec<usize> = (0..40).map(|i| 7 + i * (pbf.len() - 8) / 40).collect();
    for &i in &flips {
        let mut bad = pbf.clone();
        bad[i] ^= 0x5a;
        if osm::read_osm(&bad[..], None, "mem.osm.pbf").is_err() {
            errors += 1;
        }
    }
    assert!(
        errors >= 36,
        "only {errors} of {} flips were detected",
        flips.len()
    );
    osm_err_bytes(&pbf[..0], "empty");
}

#[test]
fn osm_bad_spacing_is_an_error() {
    let path = data("osm/bautzen.osm");
    for s in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let e = osm::load_osm(&path, Some(s)).unwrap_err().to_string();
        assert!(
            e.contains("spacing: ") && e.contains("must be a finite positive"),
            "{e}"
        );
    }
    let e = osm::load_osm(&path, Some(1e-6)).unwrap_err().to_string();
    assert!(e.contains("over the limit"), "{e}");
    let e = osm::load_osm(&data("osm/missing.osm"), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.osm"), "{e}");
}

// ---------------------------------------------------------------- problem files

fn json_path(p: &Path) -> String {
    serde_json::to_string(p.to_str().unwrap()).unwrap()
}

#[test]
fn problem_file_on_a_ros_map_snaps_world_metres() {
    let yaml = data("ros/turtlebot3/map.yaml");
    let map = ros::load_ros(&yaml, 8).unwrap();
    let comp = map.graph.components();
    let (s, g) = (2000 as VertexId, 6000 as VertexId);
    assert_eq!(
        comp[s as usize], comp[g as usize],
        "pick two connected cells"
    );
    let (cs, cg) = (map.graph.coord(s), map.graph.coord(g));
    let dir = temp_dir("problem-ros");
    let file = dir.join("problem.json");
    let text = format!(
        r#"{{"map": {{"ros": {}, "neighborhood": 8}},
            "traps": {{"model": "disc", "radius": 0.3, "p": 0.01}},
            "robots": [{{"start": [{}, {}], "goal": [{}, {}]}}, {{"start": {s}, "goal": {g}}}],
            "k": 1}}"#,
        json_path(&yaml),
        cs[0] + 0.01,
        cs[1] - 0.02,
        cg[0] - 0.024,
        cg[1] + 0.024
    );
    std::fs::write(&file, text).unwrap();
    let p = Problem::from_file(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((p.robots[0].start, p.robots[0].goal), (s, g));
    assert_eq!(p.robots[1], p.robots[0]);
    // Any point snaps to the nearest free cell.
    let blocked = [0.3, -1.7];
    let v = map.resolve_vertex(&serde_json::json!(blocked)).unwrap();
    let c = map.graph.coord(v);
    let d = ((c[0] - blocked[0]).powi(2) + (c[1] - blocked[1]).powi(2)).sqrt();
    let best = map
        .graph
        .coords()
        .iter()
        .map(|c| ((c[0] - blocked[0]).powi(2) + (c[1] - blocked[1]).powi(2)).sqrt())
        .fold(f64::INFINITY, f64::min);
    assert!((d - best).abs() < 1e-12, "{d} vs {best}");
}

#[test]
fn problem_file_on_an_osm_map_snaps_lon_lat() {
    let pbf = data("osm/andorra.osm.pbf");
    let map = osm::load_osm(&pbf, Some(25.0)).unwrap();
    // min_component 0: the problem keeps every component, so ids are load_osm's.
    let comp = map.graph.components();
    let s: VertexId = 100;
    let g = (0..map.graph.num_vertices() as VertexId)
        .rev()
        .find(|&v| comp[v as usize] == comp[s as usize] && v != s)
        .unwrap();
    let (ls, lg) = (map.vertex_notation(s), map.vertex_notation(g));
    let dir = temp_dir("problem-osm");
    let file = dir.join("problem.json");
    // An off-road point 80 m north-east of the goal.
    let off = [lg[0] + 0.0007, lg[1] + 0.0005];
    let text = format!(
        r#"{{"map": {{"osm": {}, "spacing": 25, "min_component": 0}},
            "traps": {{"model": "disc", "radius": 30, "p": 0.001}},
            "robots": {{"count": 3, "start": [{}, {}], "goal": [{}, {}]}},
            "k": 2}}"#,
        json_path(&pbf),
        ls[0] + 1e-7,
        ls[1] - 1e-7,
        off[0],
        off[1]
    );
    std::fs::write(&file, text).unwrap();
    let p = Problem::from_file(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.robots.len(), 3);
    assert_eq!(p.robots[0].start, s);
    // The snapped goal is the great-circle-nearest vertex to the off-road point (to 1 cm).
    let d = |v: VertexId| maps::haversine_m(map.vertex_notation(v), off);
    let best = (0..map.graph.num_vertices() as VertexId)
        .map(d)
        .fold(f64::INFINITY, f64::min);
    assert!(
        d(p.robots[0].goal) - best < 0.01,
        "snapped {} m away, nearest is {best} m",
        d(p.robots[0].goal)
    );
    assert_eq!(comp[p.robots[0].goal as usize], comp[s as usize]);

    // Start and goal in different components: the error says so.
    let other = (0..map.graph.num_vertices() as VertexId)
        .find(|&v| comp[v as usize] != comp[s as usize])
        .unwrap();
    let lo = map.vertex_notation(other);
    let text = format!(
        r#"{{"map": {{"osm": {}, "spacing": 25, "min_component": 0}}, "traps": {{"model": "disc", "radius": 30, "p": 0.001}},
            "robots": [{{"start": [{}, {}], "goal": [{}, {}]}}], "k": 1}}"#,
        json_path(&pbf),
        ls[0],
        ls[1],
        lo[0],
        lo[1]
    );
    std::fs::write(&file, text).unwrap();
    let e = Problem::from_file(&file).unwrap_err().to_string();
    assert!(
        e.contains("robots[0].goal") && e.contains("different components"),
        "{e}"
    );
}

// ---------------------------------------------------------------- hand-built PBF files

/// A minimal protobuf writer for building PBF files in tests.
mod pb {
    pub fn varint(mut v: u64, out: &mut Vec<u8>) {
        while v >= 0x80 {
            out.push((v as u8) | 0x80);
            v >>= 7;
        }
        out.push(v as u8);
    }
    pub fn uint(field: u64, v: u64) -> Vec<u8> {
        let mut out = Vec::new();
        varint(field << 3, &mut out);
        varint(v, &mut out);
        out
    }
    pub fn bytes(field: u64, b: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        varint((field << 3) | 2, &mut out);
        varint(b.len() as u64, &mut out);
        out.extend_from_slice(b);
        out
    }
    pub fn packed_sint(field: u64, vs: &[i64]) -> Vec<u8> {
        let mut body = Vec::new();
        for &v in vs {
            varint(((v << 1) ^ (v >> 63)) as u64, &mut body);
        }
        bytes(field, &body)
    }
    pub fn packed_uint(field: u64, vs: &[u64]) -> Vec<u8> {
        let mut body = Vec::new();
        for &v in vs {
            varint(v, &mut body);
        }
        bytes(field, &body)
    }
    /// One framed blob: length, BlobHeader, Blob with raw content.
    pub fn blob(kind: &str, content: &[u8]) -> Vec<u8> {
        let blob = [bytes(1, content), uint(2, content.len() as u64)].concat();
        let header = [bytes(1, kind.as_bytes()), uint(3, blob.len() as u64)].concat();
        [(header.len() as u32).to_be_bytes().to_vec(), header, blob].concat()
    }
    pub fn header_block(features: &[&str]) -> Vec<u8> {
        features
            .iter()
            .flat_map(|f| bytes(4, f.as_bytes()))
            .collect()
    }
    /// A way: id, `(key, value)` string-table indices, node refs.
    pub type Way = (i64, Vec<(u64, u64)>, Vec<i64>);
    /// A PrimitiveBlock with dense nodes (ids, lat, lon in 1e-7 degrees, delta-coded here) and
    /// ways `(id, [(key, value) string indices], refs)`.
    pub fn data_block(strings: &[&str], nodes: &[(i64, i64, i64)], ways: &[Way]) -> Vec<u8> {
        let table: Vec<u8> = strings
            .iter()
            .flat_map(|s| bytes(1, s.as_bytes()))
            .collect();
        let delta = |xs: Vec<i64>| -> Vec<i64> {
            xs.iter()
                .scan(0i64, |prev, &x| {
                    let d = x.wrapping_sub(*prev);
                    *prev = x;
                    Some(d)
                })
                .collect()
        };
        let dense = [
            packed_sint(1, &delta(nodes.iter().map(|n| n.0).collect())),
            packed_sint(8, &delta(nodes.iter().map(|n| n.1).collect())),
            packed_sint(9, &delta(nodes.iter().map(|n| n.2).collect())),
        ]
        .concat();
        let mut group = bytes(2, &dense);
        for (id, tags, refs) in ways {
            let way = [
                uint(1, *id as u64),
                packed_uint(2, &tags.iter().map(|t| t.0).collect::<Vec<_>>()),
                packed_uint(3, &tags.iter().map(|t| t.1).collect::<Vec<_>>()),
                packed_sint(8, &delta(refs.clone())),
            ]
            .concat();
            group.extend(bytes(3, &way));
        }
        [bytes(1, &table), bytes(2, &group)].concat()
    }
}

fn tiny_pbf(features: &[&str], nodes: &[(i64, i64, i64)], tags: Vec<(u64, u64)>) -> Vec<u8> {
    let strings = ["", "highway", "residential", "name"];
    [
        pb::blob("OSMHeader", &pb::header_block(features)),
        pb::blob(
            "OSMData",
            &pb::data_block(&strings, nodes, &[(10, tags, vec![1, 2, 3])]),
        ),
    ]
    .concat()
}

const TINY_NODES: [(i64, i64, i64); 3] = [
    (1, 510_000_000, 140_000_000),
    (2, 510_010_000, 140_000_000),
    (3, 510_010_000, 140_010_000),
];

#[test]
fn hand_built_pbf_matches_the_same_xml() {
    let pbf = tiny_pbf(
        &["OsmSchema-V0.6", "DenseNodes"],
        &TINY_NODES,
        vec![(3, 2), (1, 2)],
    );
    let from_pbf =
        osm::read_osm(&pbf[..], Some(25.0), "tiny.osm.pbf").unwrap_or_else(|e| panic!("{e}"));
    let xml = r#"<osm><node id="1" lat="51.0" lon="14.0"/><node id="2" lat="51.001" lon="14.0"/>
        <node id="3" lat="51.001" lon="14.001"/>
        <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><tag k="name" v="residential"/><tag k="highway" v="residential"/></way></osm>"#;
    let from_xml = osm::read_osm(xml.as_bytes(), Some(25.0), "tiny.osm").unwrap();
    assert_eq!(counts(&from_pbf), (9, 8));
    assert!(fingerprint(&from_pbf) == fingerprint(&from_xml));
}

#[test]
fn hand_built_corrupt_pbf_is_an_error() {
    let ok_tags = vec![(1, 2)];
    let features = ["OsmSchema-V0.6", "DenseNodes"];
    let check = |bytes: Vec<u8>, want: &str| {
        let msg = osm_err_bytes(&bytes, want);
        assert!(msg.contains(want), "got `{msg}`, want `{want}`");
    };
    check(
        tiny_pbf(
            &["OsmSchema-V0.6", "HistoricalInformation"],
            &TINY_NODES,
            ok_tags.clone(),
        ),
        "feature `HistoricalInformation`",
    );
    check(
        tiny_pbf(&features, &TINY_NODES, vec![(1, 99)]),
        "string table index 99 is out of range",
    );
    let off_globe = [(1, 950_000_000, 0), (2, 0, 0), (3, 0, 1)];
    check(
        tiny_pbf(&features, &off_globe, ok_tags.clone()),
        "not on the globe",
    );
    // Node ids whose deltas overflow i64: osmpbf panics (debug) or wraps (release, where the
    // latitude of 100 degrees is refused); either way the load is an error.
    let overflow = [
        (i64::MAX, 0, 0),
        (i64::MIN + 1, 1_000_000_000, 0),
        (3, 0, 1),
    ];
    check(
        tiny_pbf(&features, &overflow, ok_tags.clone()),
        "blob 1 at byte 49: corrupt PBF: primitive group 0: dense node 1: delta-coded ids overflow",
    );
    // Dense-node arrays that do not add up: three ids, two latitudes.
    let dense = [
        pb::packed_sint(1, &[1, 1, 1]),
        pb::packed_sint(8, &[0, 10]),
        pb::packed_sint(9, &[0, 0, 10]),
    ]
    .concat();
    let block = [
        pb::bytes(1, &pb::bytes(1, b"")),
        pb::bytes(2, &pb::bytes(2, &dense)),
    ]
    .concat();
    check(
        [
            pb::blob("OSMHeader", &pb::header_block(&features)),
            pb::blob("OSMData", &block),
        ]
        .concat(),
        "corrupt PBF: primitive group 0: the dense nodes have 3 ids, 2 latitudes and 3 longitudes",
    );
    // A data blob first, without the header blob.
    let data_only = pb::blob(
        "OSMData",
        &pb::data_block(
            &["", "highway", "x"],
            &TINY_NODES,
            &[(10, vec![(1, 2)], vec![1, 2, 3])],
        ),
    );
    let mut fake = data_only.clone();
    // Keep the PBF magic so that the PBF reader is used: rename the type in place (same length).
    let at = fake.windows(7).position(|w| w == b"OSMData").unwrap();
    fake[at..at + 7].copy_from_slice(b"OSMDatx");
    check(
        [pb::blob("OSMHeader", &pb::header_block(&features)), fake].concat(),
        "no way is tagged highway",
    );
    // Without the OSMHeader blob at the start, the content is not recognised as PBF at all.
    check(data_only, "malformed XML");
    // A blob that claims more bytes than the file has.
    let mut short = tiny_pbf(&features, &TINY_NODES, ok_tags);
    short.truncate(short.len() - 3);
    check(short, "the file ends inside a blob");
}
