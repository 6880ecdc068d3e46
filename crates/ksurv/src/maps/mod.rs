//! Maps: every input format becomes one [`Map`], a [`Graph`] plus what is needed to read and
//! write vertices in the map's own notation (grid cells, world metres, `[lon, lat]`).
//!
//! Each format lives in its own file and only produces a `Map`; the core (traps, evaluation,
//! planning) sees nothing but the graph. Adding a reader means its file here, a [`MapSource`]
//! variant with its arms in [`load`] and [`load_with`] (which opens files through a problem's
//! [`Files`] policy), the `map` field's parsing in `problem/json.rs` (and a builder method), and
//! a [`MapKind`] if its vertices have a notation of their own.

pub mod explicit;
pub mod files;
pub mod grid;
#[cfg(feature = "osm")]
pub mod osm;
#[cfg(feature = "ros")]
pub mod ros;
pub mod vertex;

pub use vertex::{Resolved, SnapError, Snapper, VertexRef};

pub use crate::maps::files::open_input;
pub(crate) use crate::maps::files::open_path;

use crate::graph::{Graph, VertexId};
use crate::maps::files::{Files, NoFiles, Opened};
use crate::{Error, Result};
use std::path::Path;

/// Largest number of grid cells a map may have (2^22 = 2048 × 2048, so that an all-free
/// 8-connected map with its graph fits in about 2 GB): larger files are refused
/// before anything is allocated for them.
pub const MAX_CELLS: usize = 1 << 22;
/// Largest number of vertices of a non-grid map (explicit graphs; OSM maps, also after
/// `spacing` densification): 2^23, so that the worst case of each fits in about 2 GB
/// (`docs/LIMITS.md`, "Size limits"). Grids are bounded by [`MAX_CELLS`].
pub const MAX_VERTICES: usize = 1 << 23;

/// A loaded map: the free-space graph and how its vertices are named.
#[derive(Debug, Clone)]
pub struct Map {
    /// The free space `G = (V, E)`.
    pub graph: Graph,
    /// What kind of map this is, with the data needed for its vertex notation.
    pub kind: MapKind,
}

/// The kind of a map and its notation data.
#[derive(Debug, Clone)]
pub enum MapKind {
    /// A grid (MovingAI, inline or ROS occupancy).
    Grid(grid::GridInfo),
    /// An explicit graph: vertices are named by id.
    Explicit,
    /// A geographic graph (OpenStreetMap): vertices are named `[lon, lat]`.
    Geo(GeoInfo),
}

/// The equirectangular projection of a geographic map: local planar metres about a centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoInfo {
    /// Longitude of the projection centre, degrees.
    pub lon0: f64,
    /// Latitude of the projection centre, degrees.
    pub lat0: f64,
}

/// Mean Earth radius in metres (IUGG), used for great-circle lengths and the local projection.
pub const EARTH_RADIUS_M: f64 = 6_371_008.8;

impl GeoInfo {
    /// Projects `[lon, lat]` (degrees) to local metres `[x, y]` (x east, y north).
    ///
    /// ```
    /// let g = ksurv::maps::GeoInfo { lon0: 7.42, lat0: 43.73 };
    /// let [x, y] = g.project([7.42, 43.73]);
    /// assert!(x.abs() < 1e-9 && y.abs() < 1e-9);
    /// let back = g.unproject(g.project([7.43, 43.74]));
    /// assert!((back[0] - 7.43).abs() < 1e-12 && (back[1] - 43.74).abs() < 1e-12);
    /// ```
    pub fn project(&self, lonlat: [f64; 2]) -> [f64; 2] {
        let k = EARTH_RADIUS_M * std::f64::consts::PI / 180.0;
        [
            (lonlat[0] - self.lon0) * k * self.lat0.to_radians().cos(),
            (lonlat[1] - self.lat0) * k,
        ]
    }

    /// Inverse of [`GeoInfo::project`].
    pub fn unproject(&self, xy: [f64; 2]) -> [f64; 2] {
        let k = EARTH_RADIUS_M * std::f64::consts::PI / 180.0;
        [
            self.lon0 + xy[0] / (k * self.lat0.to_radians().cos()),
            self.lat0 + xy[1] / k,
        ]
    }
}

/// Great-circle (haversine) distance in metres between two `[lon, lat]` points in degrees.
///
/// ```
/// let d = ksurv::maps::haversine_m([0.0, 0.0], [0.0, 1.0]);
/// assert!((d - 111_195.08).abs() < 1.0);
/// ```
pub fn haversine_m(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (la1, la2) = (a[1].to_radians(), b[1].to_radians());
    let dla = la2 - la1;
    let dlo = (b[0] - a[0]).to_radians();
    let h = (dla / 2.0).sin().powi(2) + la1.cos() * la2.cos() * (dlo / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_M * h.sqrt().min(1.0).asin()
}

/// Where a map comes from, as named in a problem file's `map` object.
///
/// Paths are used as they are by [`load`]; [`load_with`] passes them to a [`Files`] as the
/// names a problem file writes (relative to its folder).
#[derive(Debug, Clone, PartialEq)]
pub enum MapSource {
    /// A MovingAI `.map` file.
    MovingAi {
        /// Path of the file.
        path: std::path::PathBuf,
        /// 4 or 8.
        neighborhood: u8,
    },
    /// An inline grid, one string per row.
    Grid {
        /// The rows.
        rows: Vec<String>,
        /// 4 or 8.
        neighborhood: u8,
    },
    /// A ROS `map_server` YAML file.
    #[cfg(feature = "ros")]
    Ros {
        /// Path of the YAML file.
        path: std::path::PathBuf,
        /// 4 or 8.
        neighborhood: u8,
    },
    /// An OpenStreetMap file (`.osm`, `.osm.gz`, `.osm.pbf`).
    #[cfg(feature = "osm")]
    Osm {
        /// Path of the file.
        path: std::path::PathBuf,
        /// Densification spacing in metres.
        spacing: Option<f64>,
        /// Components of fewer OSM nodes are dropped, except the largest
        /// ([`osm::DEFAULT_MIN_COMPONENT`] in problem files; 0 or 1 keeps all).
        min_component: usize,
    },
    /// An explicit graph.
    Graph(explicit::GraphSpec),
}

/// Loads a map, reading its files from disk at their paths. `file` names the problem file for
/// error messages.
pub fn load(source: &MapSource, file: &str) -> Result<Map> {
    match source {
        MapSource::MovingAi { path, neighborhood } => grid::load_movingai(path, *neighborhood),
        #[cfg(feature = "ros")]
        MapSource::Ros { path, neighborhood } => ros::load_ros(path, *neighborhood),
        #[cfg(feature = "osm")]
        MapSource::Osm {
            path,
            spacing,
            min_component,
        } => osm::load_osm_with(path, *spacing, *min_component),
        inline => load_with(inline, &NoFiles, file),
    }
}

/// Loads a map, opening the files it names through `files`: a source's paths are the names
/// as a problem file writes them (`map.movingai`, `map.ros`, `map.osm`; a ROS image is named
/// relative to its YAML's name), and `file` names the problem file for error messages.
///
/// ```
/// use ksurv::maps::{self, MapSource};
/// let source = MapSource::MovingAi { path: "a.map".into(), neighborhood: 4 };
/// let e = maps::load_with(&source, &ksurv::maps::files::NoFiles, "request").unwrap_err();
/// assert!(e.to_string().starts_with("request: map.movingai: names the file `a.map`"), "{e}");
/// ```
pub fn load_with(source: &MapSource, files: &dyn Files, file: &str) -> Result<Map> {
    let name = |path: &std::path::Path, field: &str| -> Result<String> {
        path.to_str()
            .map(str::to_string)
            .ok_or_else(|| Error::input(file, field, "the file name is not UTF-8"))
    };
    match source {
        MapSource::MovingAi { path, neighborhood } => {
            let field = "map.movingai";
            let opened = files.open(&name(path, field)?, file, field)?;
            grid::read_movingai(opened, *neighborhood)
        }
        MapSource::Grid { rows, neighborhood } => {
            grid::from_rows(rows, *neighborhood, file, "map.grid")
        }
        #[cfg(feature = "ros")]
        MapSource::Ros { path, neighborhood } => {
            let field = "map.ros";
            let yaml = name(path, field)?;
            let opened = files.open(&yaml, file, field)?;
            ros::read_ros(opened, *neighborhood, |image, label| {
                files.open(&crate::maps::files::sibling(&yaml, image), label, "image")
            })
        }
        #[cfg(feature = "osm")]
        MapSource::Osm {
            path,
            spacing,
            min_component,
        } => {
            let field = "map.osm";
            let opened = files.open(&name(path, field)?, file, field)?;
            osm::read_osm_file(opened, path, *spacing, *min_component)
        }
        MapSource::Graph(spec) => explicit::build(spec, file),
    }
}

/// Snap tolerance of an OSM map without a spacing, in metres; see [`snap_tolerance`].
pub const DEFAULT_SNAP_TOLERANCE_M: f64 = 50.0;

/// How far (map units, metres) a snapped endpoint may move before ksurv notes it, and how much
/// farther than the nearest vertex a component's nearest vertex may be for [`Snapper::pair`] to
/// use it: the spacing on OSM maps ([`DEFAULT_SNAP_TOLERANCE_M`] without one), one cell on ROS
/// maps; `None` on maps that do not snap.
pub fn snap_tolerance(source: &MapSource, map: &Map) -> Option<f64> {
    match (source, &map.kind) {
        #[cfg(feature = "osm")]
        (MapSource::Osm { spacing, .. }, _) => Some(spacing.unwrap_or(DEFAULT_SNAP_TOLERANCE_M)),
        (_, MapKind::Geo(_)) => Some(DEFAULT_SNAP_TOLERANCE_M),
        (_, MapKind::Grid(g)) if map.snaps() => Some(g.cell_size()),
        _ => None,
    }
}

/// The vertex nearest to `xy` (ties: the smallest id); `None` on an empty graph.
///
/// Complexity: `O(|V|)`.
pub fn nearest_vertex(graph: &Graph, xy: [f64; 2]) -> Option<VertexId> {
    let mut best: Option<(f64, VertexId)> = None;
    for (i, c) in graph.coords().iter().enumerate() {
        let d = (c[0] - xy[0]).powi(2) + (c[1] - xy[1]).powi(2);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, i as VertexId));
        }
    }
    best.map(|b| b.1)
}

/// The error of an input past its size limit.
pub(crate) fn too_large(label: &str, limit: u64) -> Error {
    Error::input(label, "", format!("too large: more than {limit} bytes"))
}

/// A reader that fails once more than `limit` bytes have passed, and remembers it (so that
/// the caller can give [`too_large`] rather than the error a parser made of it).
#[cfg(feature = "osm")]
pub(crate) struct Limited<R> {
    inner: std::io::Take<R>,
    limit: u64,
    /// Set once the limit was passed.
    pub over: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

#[cfg(feature = "osm")]
impl<R: std::io::Read> Limited<R> {
    /// Reads at most `limit` bytes of `inner`.
    pub(crate) fn new(inner: R, limit: u64) -> Limited<R> {
        Limited {
            inner: inner.take(limit.saturating_add(1)),
            limit,
            over: Default::default(),
        }
    }
}

#[cfg(feature = "osm")]
impl<R: std::io::Read> std::io::Read for Limited<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if self.inner.limit() == 0 && n > 0 {
            self.over.store(true, std::sync::atomic::Ordering::Relaxed);
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("too large: more than {} bytes", self.limit),
            ));
        }
        Ok(n)
    }
}

/// Reads a whole input file (see [`open_input`]) of at most `limit` bytes, whatever its type:
/// a longer one is refused (`too large: more than N bytes`) after reading `limit + 1` bytes.
pub fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>> {
    read_opened(open_path(path)?, limit)
}

/// Reads the whole of an opened file of at most `limit` bytes, as [`read_limited`].
pub(crate) fn read_opened(opened: Opened, limit: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    let Opened { reader, label, len } = opened;
    let hint = len.unwrap_or(0).min(limit);
    let mut bytes = Vec::with_capacity(hint as usize + 1);
    reader
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(&label, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(&label, limit));
    }
    Ok(bytes)
}
