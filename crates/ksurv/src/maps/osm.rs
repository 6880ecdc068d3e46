//! OpenStreetMap road networks: `.osm` XML, `.osm.gz` and `.osm.pbf` files become a graph.
//!
//! Expendable robots on real terrain follow roads and paths, so ksurv reads OSM extracts as they
//! are downloaded. The readers (`osm/xml.rs` streams XML with `quick-xml`, through `flate2` for
//! gzip; `osm/pbf.rs` reads PBF with `osmpbf`) only collect nodes and highway ways; the graph is built here,
//! the same way for every format.
//!
//! # The graph
//!
//! * **Ways**: those tagged `highway=*`, except `area=yes` (squares, parking areas drawn as
//!   polygons) and `highway=construction` / `highway=proposed` (roads that do not exist yet).
//! * **Vertices**: the nodes those ways reference, numbered `0..` in increasing OSM node id, so
//!   the numbering is stable for a given file and the same for its XML and gzip forms.
//! * **Edges**: between consecutive nodes of a way, with their great-circle length in metres
//!   ([`super::haversine_m`]). A node repeated consecutively gives no self-loop; an edge drawn by
//!   several ways is kept once. Two distinct nodes at identical coordinates (a common mapping
//!   slip) are kept as two vertices joined by an edge of length 0.
//! * **Clipped extracts**: a way may reference nodes the file does not contain (the extract cut
//!   the way at its boundary). Such references are skipped and the way is *broken* there: its
//!   nodes on either side of a missing node are not joined, since the way ran outside the
//!   extract between them. A way whose present nodes are all cut apart still contributes them as
//!   vertices, possibly isolated.
//! * **Fragments**: [`load_osm_with`] (which problem files use) then drops the small pieces of
//!   the network that an extract leaves, such as a flight of steps mapped on its own, a
//!   clipped service road or a lone node: it keeps the largest connected component, plus every
//!   component of at least `min_component` vertices, counted in OSM nodes before spacing
//!   ([`DEFAULT_MIN_COMPONENT`] = 200, like GraphHopper's `min_network_size`; 0 or 1 keeps every
//!   component). The kept vertices are renumbered `0..` in the same order, so ids, coordinates,
//!   pictures and GeoJSON all refer to the kept graph. [`load_osm`] and [`read_osm`] keep every
//!   component.
//! * **Spacing**: with `spacing = Some(s)`, every edge of length `L > s` is divided into
//!   `m = ⌈L / s⌉` equal pieces of length `L / m ≤ s` by `m − 1` new vertices placed along the
//!   great circle, so that trap discs see a uniform discretisation (the paper's Fig. 1). The new
//!   vertices follow the OSM nodes, numbered edge by edge in increasing `(u, v)` order.
//! * **Limits**: at most [`MAX_OSM_NODES`] nodes and [`MAX_WAY_REFS`] highway node references,
//!   counted as they stream in, and at most [`MAX_VERTICES`] vertices, the densified ones
//!   included (counted from the edge lengths before any is placed); each is an error naming the
//!   file and `nodes`, `ways` or `spacing`. The worst case within them peaks at about 1.7 GB.
//! * **Coordinates**: local planar metres, x east and y north, by the equirectangular projection
//!   [`GeoInfo`] about the middle of the vertices' longitude/latitude bounding box. Data crossing
//!   the ±180° meridian is not supported (it would be projected across the globe).
//!
//! `action="delete"` and `visible="false"` elements of XML files (JOSM files, history dumps) are
//! ignored. Malformed, truncated or corrupt input is an [`Error::Input`] naming the file and what
//! is wrong; a file with no usable highway is an error too, since it would give an empty map.

use super::files::Opened;
use super::{GeoInfo, Map, MapKind, MAX_VERTICES};
use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use std::io::{BufRead, BufReader};
use std::path::Path;

mod build;
mod pbf;
#[cfg(test)]
mod tests;
mod xml;

use build::build;
#[cfg(test)]
use build::{drop_fragments, great_circle_point};

/// Most OSM nodes (of any kind) a file may have: 2^24, about 16.8 million (24 bytes each while
/// reading, 384 MiB). Counted as they stream in, before each is stored.
pub const MAX_OSM_NODES: usize = 1 << 24;
/// Most node references of highway ways a file may have: 2^25, about 33.6 million (12 bytes
/// each while reading; each may become an edge). Counted as they stream in.
pub const MAX_WAY_REFS: usize = 1 << 25;

/// Default of `min_component` ([`load_osm_with`], the problem file's `map.min_component`): a
/// component of fewer OSM nodes than this is dropped unless it is the largest one.
pub const DEFAULT_MIN_COMPONENT: usize = 200;

/// Largest OSM file read, in bytes (4 GiB; the file is streamed, so this bounds time, not
/// memory: the node and reference limits bound that).
pub const MAX_OSM_BYTES: u64 = 1 << 32;

/// The encodings of an OSM file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OsmFormat {
    /// OSM XML.
    Xml,
    /// Gzip-compressed OSM XML.
    XmlGz,
    /// The OSM PBF binary format.
    Pbf,
}

/// Loads an OSM file (`.osm`, `.osm.gz` or `.osm.pbf`) as a road graph; see the module
/// documentation for what becomes a vertex and an edge.
///
/// The format is decided by the file's first bytes (gzip magic, a PBF `OSMHeader` blob, or
/// else XML); a `.gz` or `.pbf` extension whose content disagrees is an error. `spacing`, in
/// metres, must be finite and positive.
///
/// ```no_run
/// let map = ksurv::maps::osm::load_osm(std::path::Path::new("andorra.osm.pbf"), Some(25.0)).unwrap();
/// assert!(map.graph.edges().all(|(_, _, len)| len <= 25.0));
/// ```
pub fn load_osm(path: &Path, spacing: Option<f64>) -> Result<Map> {
    load_osm_with(path, spacing, 0)
}

/// [`load_osm`], then keeps only the largest connected component and the components of at least
/// `min_component` OSM nodes (0 or 1 keeps them all); see the module documentation.
pub fn load_osm_with(path: &Path, spacing: Option<f64>, min_component: usize) -> Result<Map> {
    check_spacing(spacing, &path.display().to_string())?;
    read_osm_file(super::open_path(path)?, path, spacing, min_component)
}

/// [`load_osm_with`] of an opened file, streamed; `name` is the file's name, whose extension
/// (`.gz`, `.pbf`) must agree with the content.
pub(crate) fn read_osm_file(
    opened: Opened,
    name: &Path,
    spacing: Option<f64>,
    min_component: usize,
) -> Result<Map> {
    let label = opened.label;
    check_spacing(spacing, &label)?;
    let file = super::Limited::new(opened.reader, MAX_OSM_BYTES);
    let over = file.over.clone();
    let mut reader = BufReader::with_capacity(1 << 16, file);
    let format = detect_format(reader.fill_buf().map_err(|e| Error::io(&label, e))?);
    let name = name
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let promised = if name.ends_with(".pbf") {
        Some(OsmFormat::Pbf)
    } else if name.ends_with(".gz") {
        Some(OsmFormat::XmlGz)
    } else {
        None
    };
    if let Some(p) = promised.filter(|&p| p != format) {
        let (want, found) = (describe(p), describe(format));
        return Err(Error::input(
            &label,
            "",
            format!("the name says {want} but the content is not ({found} at best)"),
        ));
    }
    read_as(reader, format, spacing, min_component, &label).map_err(|e| {
        if over.load(std::sync::atomic::Ordering::Relaxed) {
            super::too_large(&label, MAX_OSM_BYTES)
        } else {
            e
        }
    })
}

/// Reads OSM data of any supported format from `reader` (format by magic bytes); `label` names
/// the source in errors. This is [`load_osm`] without a file.
///
/// ```
/// let xml = r#"<osm version="0.6">
///   <node id="1" lat="51.0" lon="14.0"/><node id="2" lat="51.001" lon="14.0"/>
///   <node id="3" lat="51.001" lon="14.001"/>
///   <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><tag k="highway" v="residential"/></way>
///   <way id="11"><nd ref="1"/><nd ref="3"/><tag k="highway" v="construction"/></way>
/// </osm>"#;
/// let map = ksurv::maps::osm::read_osm(xml.as_bytes(), None, "inline.osm").unwrap();
/// assert_eq!((map.graph.num_vertices(), map.graph.num_edges()), (3, 2));
/// let len = map.graph.edge_length(0, 1).unwrap();
/// assert!((len - 111.195).abs() < 0.01, "{len}"); // 0.001 degree of latitude
/// let dense = ksurv::maps::osm::read_osm(xml.as_bytes(), Some(25.0), "inline.osm").unwrap();
/// assert_eq!(dense.graph.num_vertices(), 3 + 4 + 2); // 111 m -> 5 pieces, 70 m -> 3 pieces
/// ```
pub fn read_osm<R: BufRead + Send>(reader: R, spacing: Option<f64>, label: &str) -> Result<Map> {
    read_osm_with(reader, spacing, 0, label)
}

/// [`read_osm`] keeping only the largest component and those of at least `min_component` OSM
/// nodes, as [`load_osm_with`].
///
/// ```
/// // A 3-node road and, 1 km away, a lone 2-node footway.
/// let xml = r#"<osm version="0.6">
///   <node id="1" lat="51.0" lon="14.0"/><node id="2" lat="51.001" lon="14.0"/>
///   <node id="3" lat="51.002" lon="14.0"/>
///   <node id="4" lat="51.0" lon="14.01"/><node id="5" lat="51.0" lon="14.011"/>
///   <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><tag k="highway" v="primary"/></way>
///   <way id="11"><nd ref="4"/><nd ref="5"/><tag k="highway" v="footway"/></way>
/// </osm>"#;
/// use ksurv::maps::osm::read_osm_with;
/// assert_eq!(read_osm_with(xml.as_bytes(), None, 0, "x").unwrap().graph.num_vertices(), 5);
/// assert_eq!(read_osm_with(xml.as_bytes(), None, 3, "x").unwrap().graph.num_vertices(), 3);
/// // The largest component is always kept.
/// assert_eq!(read_osm_with(xml.as_bytes(), None, 200, "x").unwrap().graph.num_vertices(), 3);
/// ```
pub fn read_osm_with<R: BufRead + Send>(
    mut reader: R,
    spacing: Option<f64>,
    min_component: usize,
    label: &str,
) -> Result<Map> {
    check_spacing(spacing, label)?;
    let format = detect_format(reader.fill_buf().map_err(|e| Error::io(label, e))?);
    read_as(reader, format, spacing, min_component, label)
}

fn read_as<R: BufRead + Send>(
    reader: R,
    format: OsmFormat,
    spacing: Option<f64>,
    min_component: usize,
    label: &str,
) -> Result<Map> {
    let raw = match format {
        OsmFormat::Xml => xml::read(reader, label)?,
        OsmFormat::XmlGz => xml::read(
            BufReader::with_capacity(1 << 16, flate2::bufread::MultiGzDecoder::new(reader)),
            label,
        )?,
        OsmFormat::Pbf => pbf::read(reader, label)?,
    };
    build(raw, spacing, min_component, label)
}

fn describe(f: OsmFormat) -> &'static str {
    match f {
        OsmFormat::Xml => "OSM XML",
        OsmFormat::XmlGz => "gzip-compressed data",
        OsmFormat::Pbf => "an OSM PBF file",
    }
}

/// Decides the format from the first bytes of a file: gzip magic, a PBF file's first blob
/// header (a 4-byte length, then the `OSMHeader` type field), or else XML.
///
/// ```
/// use ksurv::maps::osm::{detect_format, OsmFormat};
/// assert_eq!(detect_format(b"\x1f\x8b\x08\x00"), OsmFormat::XmlGz);
/// assert_eq!(detect_format(b"\x00\x00\x00\x0d\x0a\x09OSMHeader\x18"), OsmFormat::Pbf);
/// assert_eq!(detect_format(b"<?xml version='1.0'?>"), OsmFormat::Xml);
/// ```
pub fn detect_format(head: &[u8]) -> OsmFormat {
    if head.starts_with(&[0x1f, 0x8b]) {
        OsmFormat::XmlGz
    } else if head.get(4..15) == Some(b"\x0a\x09OSMHeader") {
        OsmFormat::Pbf
    } else {
        OsmFormat::Xml
    }
}

fn check_spacing(spacing: Option<f64>, label: &str) -> Result<()> {
    match spacing {
        Some(s) if !(s.is_finite() && s > 0.0) => Err(Error::input(
            label,
            "spacing",
            format!("{s} must be a finite positive number of metres"),
        )),
        _ => Ok(()),
    }
}

/// What the readers collect: every node, and the node references of the highway ways kept.
#[derive(Debug, Default)]
pub(crate) struct RawOsm {
    /// `(id, [lon, lat])` of every node, in file order.
    nodes: Vec<(i64, [f64; 2])>,
    /// Node references of the kept ways, concatenated.
    refs: Vec<i64>,
    /// End of each kept way in `refs` (at most [`MAX_WAY_REFS`], so it fits `u32`).
    way_ends: Vec<u32>,
}

impl RawOsm {
    /// Adds a node, checking its coordinates and the node limit.
    fn push_node(&mut self, id: i64, lon: f64, lat: f64, label: &str) -> Result<()> {
        if !(lat.is_finite()
            && lon.is_finite()
            && (-90.0..=90.0).contains(&lat)
            && (-180.0..=180.0).contains(&lon))
        {
            return Err(Error::input(
                label,
                format!("node {id}"),
                format!("coordinates lat {lat}, lon {lon} are not on the globe"),
            ));
        }
        if self.nodes.len() >= MAX_OSM_NODES {
            return Err(Error::input(
                label,
                "nodes",
                format!("more than {MAX_OSM_NODES} nodes (maps::osm::MAX_OSM_NODES): too large to be a map"),
            ));
        }
        self.nodes.push((id, [lon, lat]));
        Ok(())
    }

    /// Adds one node reference of the way being read.
    fn push_ref(&mut self, id: i64, label: &str) -> Result<()> {
        if self.refs.len() >= MAX_WAY_REFS {
            return Err(Error::input(
                label,
                "ways",
                format!("more than {MAX_WAY_REFS} node references of highway ways (maps::osm::MAX_WAY_REFS): too large to be a map"),
            ));
        }
        self.refs.push(id);
        Ok(())
    }

    /// Ends the way whose references start at `start`: keeps it, or drops its references.
    fn end_way(&mut self, start: usize, keep: bool) {
        if keep && self.refs.len() > start {
            self.way_ends.push(self.refs.len() as u32);
        } else {
            self.refs.truncate(start);
        }
    }
}

/// Does a way with these tags belong to the road graph? `highway` is its `highway` value.
fn keep_way(highway: Option<&[u8]>, area_yes: bool) -> bool {
    matches!(highway, Some(h) if h != b"construction" && h != b"proposed") && !area_yes
}
