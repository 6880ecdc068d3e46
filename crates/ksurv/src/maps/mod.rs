//! Maps: every input format becomes one [`Map`], a [`Graph`] plus what is needed to read and
//! write vertices in the map's own notation (grid cells, world metres, `[lon, lat]`).
//!
//! Each format lives in its own file and only produces a `Map`; the core (traps, evaluation,
//! planning) sees nothing but the graph. Adding a reader means adding a file here and one arm in
//! [`load`].

pub mod explicit;
pub mod grid;
pub mod osm;
pub mod ros;

use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use serde_json::Value;
use std::path::Path;

/// Largest number of grid cells a map may have (about 67 million): larger files are refused
/// before anything is allocated for them.
pub const MAX_CELLS: usize = 1 << 26;
/// Largest number of vertices of any map.
pub const MAX_VERTICES: usize = 1 << 25;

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
    Ros {
        /// Path of the YAML file.
        path: std::path::PathBuf,
        /// 4 or 8.
        neighborhood: u8,
    },
    /// An OpenStreetMap file (`.osm`, `.osm.gz`, `.osm.pbf`).
    Osm {
        /// Path of the file.
        path: std::path::PathBuf,
        /// Densification spacing in metres.
        spacing: Option<f64>,
    },
    /// An explicit graph.
    Graph(explicit::GraphSpec),
}

/// Loads a map. `file` names the problem file for error messages.
pub fn load(source: &MapSource, file: &str) -> Result<Map> {
    match source {
        MapSource::MovingAi { path, neighborhood } => grid::load_movingai(path, *neighborhood),
        MapSource::Grid { rows, neighborhood } => {
            grid::from_rows(rows, *neighborhood, file, "map.grid")
        }
        MapSource::Ros { path, neighborhood } => ros::load_ros(path, *neighborhood),
        MapSource::Osm { path, spacing } => osm::load_osm(path, *spacing),
        MapSource::Graph(spec) => explicit::build(spec, file),
    }
}

impl Map {
    /// Resolves a vertex written in the map's own notation (see SPEC section 3).
    ///
    /// An integer is a vertex id on every map. `[x, y]` is a cell on grids (it must be free),
    /// world metres on ROS maps (nearest free cell), `[lon, lat]` on OSM maps (nearest vertex).
    /// The error message does not name the file; callers add it.
    ///
    /// ```
    /// use ksurv::maps::{grid, Map};
    /// let map = grid::from_rows(&["..@".to_string(), "...".to_string()], 4, "x", "grid").unwrap();
    /// assert_eq!(map.resolve_vertex(&serde_json::json!([1, 1])), Ok(3));
    /// assert!(map.resolve_vertex(&serde_json::json!([2, 0])).is_err());
    /// assert_eq!(map.resolve_vertex(&serde_json::json!(4)), Ok(4));
    /// ```
    pub fn resolve_vertex(&self, v: &Value) -> std::result::Result<VertexId, String> {
        let n = self.graph.num_vertices();
        if let Some(id) = v.as_u64() {
            return if (id as usize) < n {
                Ok(id as VertexId)
            } else {
                Err(format!(
                    "vertex id {id} is out of range (the map has {n} vertices)"
                ))
            };
        }
        if v.is_number() {
            return Err(format!("vertex {v} is not a non-negative integer id"));
        }
        let pair = v
            .as_array()
            .filter(|a| a.len() == 2)
            .and_then(|a| Some([a[0].as_f64()?, a[1].as_f64()?]))
            .ok_or_else(|| format!("vertex {v} is neither an id nor a coordinate pair [x, y]"))?;
        if !pair[0].is_finite() || !pair[1].is_finite() {
            return Err(format!("vertex {v} has a non-finite coordinate"));
        }
        match &self.kind {
            MapKind::Grid(info) => info.resolve(pair, &self.graph),
            MapKind::Explicit => Err(format!("vertex {v}: explicit graphs name vertices by id")),
            MapKind::Geo(geo) => nearest_vertex(&self.graph, geo.project(pair))
                .ok_or_else(|| "the map has no vertices".to_string()),
        }
    }

    /// The map-notation name of vertex `v`, as written in output `coords`.
    pub fn vertex_notation(&self, v: VertexId) -> [f64; 2] {
        match &self.kind {
            MapKind::Geo(geo) => geo.unproject(self.graph.coord(v)),
            _ => self.graph.coord(v),
        }
    }

    /// `true` for grid maps.
    pub fn grid(&self) -> Option<&grid::GridInfo> {
        match &self.kind {
            MapKind::Grid(g) => Some(g),
            _ => None,
        }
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

/// Reads a whole file, refusing files larger than `limit` bytes before reading them.
pub(crate) fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let label = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Error::io(&label, e))?;
    if meta.len() > limit {
        return Err(Error::input(
            &label,
            "",
            format!(
                "file of {} bytes is too large to be a map (limit {limit})",
                meta.len()
            ),
        ));
    }
    std::fs::read(path).map_err(|e| Error::io(&label, e))
}
