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

mod pbf;
mod xml;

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

/// Builds the graph from collected data; see the module documentation.
///
/// Memory: each collected array is dropped as soon as the next step no longer needs it, and
/// every limit is checked before the allocation it guards (the vertices of the ways before their
/// coordinates are copied, the densified vertices before any is placed).
fn build(raw: RawOsm, spacing: Option<f64>, min_component: usize, label: &str) -> Result<Map> {
    let RawOsm {
        mut nodes,
        mut refs,
        way_ends,
    } = raw;
    // In place (equal ids are merged below, so stability does not matter).
    nodes.sort_unstable_by_key(|n| n.0);
    let mut duplicate = None;
    nodes.dedup_by(|later, earlier| {
        if later.0 == earlier.0 && later.1 != earlier.1 && duplicate.is_none() {
            duplicate = Some(later.0);
        }
        later.0 == earlier.0
    });
    if let Some(id) = duplicate {
        return Err(Error::input(
            label,
            format!("node {id}"),
            "appears twice with different coordinates",
        ));
    }
    // Each reference becomes, in place, the index of its node (-1: not in the file).
    for r in refs.iter_mut() {
        let id = *r;
        *r = nodes
            .binary_search_by_key(&id, |n| n.0)
            .map_or(-1, |i| i as i64);
    }
    let mut vertex_of = vec![u32::MAX; nodes.len()];
    for &i in &refs {
        if i >= 0 {
            vertex_of[i as usize] = 0;
        }
    }
    let count = vertex_of.iter().filter(|&&v| v == 0).count();
    if count == 0 {
        let why = if way_ends.is_empty() {
            "no way is tagged highway=* (skipping area=yes, construction and proposed)"
        } else {
            "the highway ways reference no node that the file contains"
        };
        return Err(Error::input(
            label,
            "",
            format!("{why}: the map would have no vertices"),
        ));
    }
    if count > MAX_VERTICES {
        return Err(Error::input(
            label,
            "ways",
            format!("the highway ways have {count} nodes, over the limit of {MAX_VERTICES} vertices (maps::MAX_VERTICES)"),
        ));
    }
    let mut lonlat: Vec<[f64; 2]> = Vec::with_capacity(count);
    for (i, v) in vertex_of.iter_mut().enumerate() {
        if *v == 0 {
            *v = lonlat.len() as u32;
            lonlat.push(nodes[i].1);
        }
    }
    drop(nodes);
    let mut pairs: Vec<(VertexId, VertexId)> = Vec::new();
    let mut start = 0;
    for &end in &way_ends {
        for w in refs[start..end as usize].windows(2) {
            if w[0] >= 0 && w[1] >= 0 {
                let (a, b) = (vertex_of[w[0] as usize], vertex_of[w[1] as usize]);
                if a != b {
                    pairs.push((a.min(b), a.max(b)));
                }
            }
        }
        start = end as usize;
    }
    drop((refs, way_ends, vertex_of));
    pairs.sort_unstable();
    pairs.dedup();
    if min_component > 1 {
        (lonlat, pairs) = drop_fragments(lonlat, pairs, min_component);
    }

    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &lonlat {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let geo = GeoInfo {
        lon0: (lo[0] + hi[0]) / 2.0,
        lat0: (lo[1] + hi[1]) / 2.0,
    };

    let length = |ll: &[[f64; 2]], (a, b): (VertexId, VertexId)| {
        super::haversine_m(ll[a as usize], ll[b as usize])
    };
    // Pieces of an edge of length `l` (1 without spacing); saturates on absurd spacings.
    let pieces = |l: f64| spacing.map_or(1, |s| ((l / s).ceil() as u64).max(1));
    // The vertices the spacing adds, counted from the lengths before any is placed.
    let mut extra = 0u64;
    if let Some(s) = spacing {
        extra = pairs.iter().fold(0u64, |acc, &p| {
            acc.saturating_add(pieces(length(&lonlat, p)) - 1)
        });
        if extra.saturating_add(lonlat.len() as u64) > MAX_VERTICES as u64 {
            return Err(Error::input(
                label,
                "spacing",
                format!(
                    "{s} m would add {extra} vertices to the {} of the ways, over the limit of {MAX_VERTICES} (maps::MAX_VERTICES): choose a larger spacing",
                    lonlat.len()
                ),
            ));
        }
    }
    let mut edges: Vec<(VertexId, VertexId, f64)> =
        Vec::with_capacity(pairs.len() + extra as usize);
    lonlat.reserve_exact(extra as usize);
    for &(a, b) in &pairs {
        let l = length(&lonlat, (a, b));
        let m = pieces(l);
        if m == 1 {
            edges.push((a, b, l));
            continue;
        }
        let (pa, pb) = (lonlat[a as usize], lonlat[b as usize]);
        let piece = l / m as f64;
        let mut prev = a;
        for i in 1..m {
            let v = lonlat.len() as VertexId;
            lonlat.push(great_circle_point(pa, pb, i as f64 / m as f64));
            edges.push((prev, v, piece));
            prev = v;
        }
        edges.push((prev, b, piece));
    }
    drop(pairs);
    // Projected in place: `lonlat` becomes the coordinates.
    for p in lonlat.iter_mut() {
        *p = geo.project(*p);
    }
    Ok(Map {
        graph: Graph::from_edges(lonlat, &edges),
        kind: MapKind::Geo(geo),
    })
}

/// Keeps the largest component (the first one on ties) and those of at least `min_component`
/// vertices, renumbering the kept vertices in order; `pairs` are sorted `(min, max)` edges, and
/// stay so. Components by union-find: 8 bytes per vertex besides the input.
fn drop_fragments(
    lonlat: Vec<[f64; 2]>,
    mut pairs: Vec<(VertexId, VertexId)>,
    min_component: usize,
) -> (Vec<[f64; 2]>, Vec<(VertexId, VertexId)>) {
    let n = lonlat.len();
    // Every parent is smaller than its child, so a root is its component's smallest vertex.
    let mut parent: Vec<VertexId> = (0..n as VertexId).collect();
    let find = |parent: &mut [VertexId], mut x: VertexId| {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    };
    for &(a, b) in &pairs {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
    }
    // Labels dense in order of each component's first vertex, as `Graph::components`.
    let mut comp = vec![0u32; n];
    let mut size: Vec<usize> = Vec::new();
    for v in 0..n {
        let r = find(&mut parent, v as VertexId) as usize;
        comp[v] = if r == v {
            size.push(0);
            (size.len() - 1) as u32
        } else {
            comp[r]
        };
        size[comp[v] as usize] += 1;
    }
    drop(parent);
    let largest = (0..size.len()).rev().max_by_key(|&c| size[c]).unwrap_or(0);
    let keep = |c: u32| c as usize == largest || size[c as usize] >= min_component;
    let mut new_id = vec![VertexId::MAX; n];
    let mut kept = Vec::new();
    for (v, &c) in comp.iter().enumerate() {
        if keep(c) {
            new_id[v] = kept.len() as VertexId;
            kept.push(lonlat[v]);
        }
    }
    drop(lonlat);
    pairs.retain(|&(a, _)| keep(comp[a as usize]));
    for p in pairs.iter_mut() {
        *p = (new_id[p.0 as usize], new_id[p.1 as usize]);
    }
    (kept, pairs)
}

/// The point a fraction `t` of the way from `a` to `b` along their great circle (`[lon, lat]`).
fn great_circle_point(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    let unit = |p: [f64; 2]| {
        let (lon, lat) = (p[0].to_radians(), p[1].to_radians());
        [lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()]
    };
    let (u, v) = (unit(a), unit(b));
    let cross = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let sin_theta = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
    let theta = sin_theta.atan2(u[0] * v[0] + u[1] * v[1] + u[2] * v[2]);
    if sin_theta < 1e-12 {
        return [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    }
    let (wa, wb) = (
        ((1.0 - t) * theta).sin() / sin_theta,
        (t * theta).sin() / sin_theta,
    );
    let p = [
        wa * u[0] + wb * v[0],
        wa * u[1] + wb * v[1],
        wa * u[2] + wb * v[2],
    ];
    [
        p[1].atan2(p[0]).to_degrees(),
        p[2].atan2((p[0] * p[0] + p[1] * p[1]).sqrt()).to_degrees(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn great_circle_midpoint_halves_the_distance() {
        let (a, b) = ([14.0, 51.0], [14.02, 51.01]);
        let total = super::super::haversine_m(a, b);
        for t in [0.25, 0.5, 0.75] {
            let p = great_circle_point(a, b, t);
            let (d1, d2) = (
                super::super::haversine_m(a, p),
                super::super::haversine_m(p, b),
            );
            assert!(
                (d1 - t * total).abs() < 1e-6 && (d2 - (1.0 - t) * total).abs() < 1e-6,
                "{t}: {d1} {d2} of {total}"
            );
        }
        assert_eq!(great_circle_point(a, a, 0.5), a);
    }

    #[test]
    fn fragments_by_union_find_match_graph_components() {
        // A deterministic pseudo-random sparse graph of many components.
        let n = 500u32;
        let mut x = 12345u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut pairs: Vec<(VertexId, VertexId)> = (0..300)
            .map(|_| {
                let (a, b) = ((next() % n as u64) as u32, (next() % n as u64) as u32);
                (a.min(b), a.max(b))
            })
            .filter(|&(a, b)| a != b)
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let lonlat: Vec<[f64; 2]> = (0..n).map(|i| [f64::from(i), 0.0]).collect();
        let edges: Vec<_> = pairs.iter().map(|&(a, b)| (a, b, 0.0)).collect();
        let comp = Graph::from_edges(vec![[0.0; 2]; n as usize], &edges).components();
        for min in [2, 3, 5, 1000] {
            let (kept, kept_pairs) = drop_fragments(lonlat.clone(), pairs.clone(), min);
            let mut size = vec![0usize; n as usize];
            for &c in &comp {
                size[c as usize] += 1;
            }
            let largest = (0..size.len()).rev().max_by_key(|&c| size[c]).unwrap();
            let keep: Vec<bool> = comp
                .iter()
                .map(|&c| c as usize == largest || size[c as usize] >= min)
                .collect();
            let want: Vec<[f64; 2]> = (0..n as usize)
                .filter(|&v| keep[v])
                .map(|v| lonlat[v])
                .collect();
            assert_eq!(kept, want, "min {min}");
            let id = |v: u32| kept.iter().position(|p| p[0] == f64::from(v)).unwrap() as u32;
            let want_pairs: Vec<_> = pairs
                .iter()
                .filter(|&&(a, _)| keep[a as usize])
                .map(|&(a, b)| (id(a), id(b)))
                .collect();
            assert_eq!(kept_pairs, want_pairs, "min {min}");
        }
    }

    #[test]
    fn way_filter() {
        assert!(keep_way(Some(b"residential"), false));
        assert!(!keep_way(Some(b"pedestrian"), true));
        assert!(!keep_way(Some(b"construction"), false));
        assert!(!keep_way(Some(b"proposed"), false));
        assert!(!keep_way(None, false));
    }
}
