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

/// Largest number of grid cells a map may have (2^22 = 2048 × 2048, so that an all-free
/// 8-connected map with its graph fits in about 2 GB): larger files are refused
/// before anything is allocated for them.
pub const MAX_CELLS: usize = 1 << 22;
/// Largest number of vertices of a non-grid map (explicit graphs; OSM maps, also after
/// `spacing` densification): 2^23, so that the worst case of each fits in about 2 GB (README,
/// "Limits"). Grids are bounded by [`MAX_CELLS`].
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
        /// Components of fewer OSM nodes are dropped, except the largest
        /// ([`osm::DEFAULT_MIN_COMPONENT`] in problem files; 0 or 1 keeps all).
        min_component: usize,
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
        MapSource::Osm {
            path,
            spacing,
            min_component,
        } => osm::load_osm_with(path, *spacing, *min_component),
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
        let pair = coordinate_pair(v)?;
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

    /// Does this map snap coordinates to the nearest vertex (OSM `[lon, lat]`, ROS world
    /// metres)?
    pub fn snaps(&self) -> bool {
        match &self.kind {
            MapKind::Geo(_) => true,
            MapKind::Grid(g) => matches!(g.frame, grid::GridFrame::World { .. }),
            MapKind::Explicit => false,
        }
    }

    /// A resolver of start/goal pairs; see [`Snapper`].
    pub fn snapper(&self, tolerance: f64) -> Snapper<'_> {
        let comp = if self.snaps() {
            self.graph.components()
        } else {
            Vec::new()
        };
        let components = comp.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
        Snapper {
            map: self,
            comp,
            components,
            tolerance,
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

/// `[x, y]` of a vertex written as a coordinate pair, or why it is not one.
fn coordinate_pair(v: &Value) -> std::result::Result<[f64; 2], String> {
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
    Ok(pair)
}

/// Snap tolerance of an OSM map without a spacing, in metres; see [`snap_tolerance`].
pub const DEFAULT_SNAP_TOLERANCE_M: f64 = 50.0;

/// How far (map units, metres) a snapped endpoint may move before ksurv notes it, and how much
/// farther than the nearest vertex a component's nearest vertex may be for [`Snapper::pair`] to
/// use it: the spacing on OSM maps ([`DEFAULT_SNAP_TOLERANCE_M`] without one), one cell on ROS
/// maps; `None` on maps that do not snap.
pub fn snap_tolerance(source: &MapSource, map: &Map) -> Option<f64> {
    match (source, &map.kind) {
        (MapSource::Osm { spacing, .. }, _) => Some(spacing.unwrap_or(DEFAULT_SNAP_TOLERANCE_M)),
        (_, MapKind::Grid(g)) if map.snaps() => Some(g.cell_size()),
        _ => None,
    }
}

/// A start or goal resolved by [`Snapper::pair`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    /// The vertex.
    pub vertex: VertexId,
    /// How far the given coordinates are from the vertex, when they were snapped: great-circle
    /// metres on OSM maps, world metres on ROS maps.
    pub moved: Option<f64>,
}

/// Resolves a robot's start and goal together, so that both snap into one connected component.
///
/// Each endpoint given as coordinates on a snapping map ([`Map::snaps`]) has, in every
/// component, a nearest vertex. A component *serves* the endpoint when that vertex is at most
/// `tolerance` farther than the endpoint's nearest vertex in the whole map; an endpoint given
/// as an id (or a grid cell) is served only by its own component. Among the components serving
/// both endpoints, the one with the smallest sum of the two snap distances is used (ties: the
/// smallest component label); this is the plain nearest-vertex snap whenever both nearest
/// vertices are already connected. When no component serves both, the endpoints snap to their
/// nearest vertices and the problem reports the goal as unreachable.
///
/// Complexity: `O(|V|)` per pair, after `O(|V| + |E|)` for the components.
#[derive(Debug, Clone)]
pub struct Snapper<'a> {
    map: &'a Map,
    comp: Vec<u32>,
    components: usize,
    tolerance: f64,
}

impl Snapper<'_> {
    /// Resolves `[start, goal]`; an error says which (0: start, 1: goal) and what is wrong.
    pub fn pair(
        &self,
        start: &Value,
        goal: &Value,
    ) -> std::result::Result<[Resolved; 2], (usize, String)> {
        let fixed = |i: usize, v: &Value| {
            self.map
                .resolve_vertex(v)
                .map(|vertex| Resolved {
                    vertex,
                    moved: None,
                })
                .map_err(|m| (i, m))
        };
        let point = |i: usize, v: &Value| {
            if !(self.map.snaps() && v.is_array()) {
                return Ok(None);
            }
            let pair = coordinate_pair(v).map_err(|m| (i, m))?;
            if self.map.graph.num_vertices() == 0 {
                return Err((i, "the map has no vertices".to_string()));
            }
            Ok(Some(pair))
        };
        let (ps, pg) = (point(0, start)?, point(1, goal)?);
        if ps.is_none() && pg.is_none() {
            return Ok([fixed(0, start)?, fixed(1, goal)?]);
        }
        // Per component: squared distance and vertex of the nearest vertex to each endpoint.
        let table = |i: usize, v: &Value, p: Option<[f64; 2]>| -> std::result::Result<_, _> {
            let mut t = vec![(f64::INFINITY, VertexId::MAX); self.components];
            match p {
                None => {
                    let r = fixed(i, v)?;
                    t[self.comp[r.vertex as usize] as usize] = (0.0, r.vertex);
                }
                Some(p) => {
                    let xy = self.project(p);
                    for (u, c) in self.map.graph.coords().iter().enumerate() {
                        let d = (c[0] - xy[0]).powi(2) + (c[1] - xy[1]).powi(2);
                        let best = &mut t[self.comp[u] as usize];
                        if d < best.0 {
                            *best = (d, u as VertexId);
                        }
                    }
                }
            }
            Ok(t)
        };
        let (ts, tg) = (table(0, start, ps)?, table(1, goal, pg)?);
        let nearest = |t: &[(f64, VertexId)]| {
            (0..t.len())
                .min_by(|&a, &b| t[a].0.total_cmp(&t[b].0).then(t[a].1.cmp(&t[b].1)))
                .unwrap_or(0)
        };
        let (ns, ng) = (nearest(&ts), nearest(&tg));
        let serves = |t: &[(f64, VertexId)], n: usize, c: usize| {
            t[c].0.is_finite() && t[c].0.sqrt() <= t[n].0.sqrt() + self.tolerance
        };
        let joint = (ns != ng).then(|| {
            (0..self.components)
                .filter(|&c| serves(&ts, ns, c) && serves(&tg, ng, c))
                .min_by(|&a, &b| {
                    let sum = |c: usize| ts[c].0.sqrt() + tg[c].0.sqrt();
                    sum(a).total_cmp(&sum(b))
                })
        });
        let (cs, cg) = match joint {
            None => (ns, ns),
            Some(None) => (ns, ng),
            Some(Some(c)) => (c, c),
        };
        let resolved = |p: Option<[f64; 2]>, v: VertexId| Resolved {
            vertex: v,
            moved: p.map(|p| self.distance(p, v)),
        };
        Ok([resolved(ps, ts[cs].1), resolved(pg, tg[cg].1)])
    }

    fn project(&self, p: [f64; 2]) -> [f64; 2] {
        match &self.map.kind {
            MapKind::Geo(geo) => geo.project(p),
            _ => p,
        }
    }

    /// Distance from the given coordinates to vertex `v`: great-circle metres on OSM maps.
    fn distance(&self, p: [f64; 2], v: VertexId) -> f64 {
        match &self.map.kind {
            MapKind::Geo(_) => haversine_m(p, self.map.vertex_notation(v)),
            _ => {
                let c = self.map.graph.coord(v);
                ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt()
            }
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

/// Opens an input file, refusing what is no file or could wait forever: a directory, a socket,
/// a block device and a named pipe (FIFO), which blocks until some writer opens it. Pipes are
/// read only through the process's own descriptors (`/dev/stdin`, `/dev/fd/N`,
/// `/proc/self/fd/N`), which are already open. Regular files and character devices are read,
/// through [`Limited`] or [`read_limited`], never past their limit.
pub fn open_input(path: &Path) -> Result<std::fs::File> {
    let label = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Error::io(&label, e))?;
    let kind = meta.file_type();
    if kind.is_dir() {
        return Err(Error::input(&label, "", "is a directory, not a file"));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let own = ["/dev/stdin", "/dev/fd/", "/proc/self/fd/"]
            .iter()
            .any(|p| label.starts_with(p));
        if kind.is_fifo() && !own {
            return Err(Error::input(
                &label,
                "",
                "not a regular file: a named pipe (FIFO), which could wait forever for a writer (pipe it into /dev/stdin instead)",
            ));
        }
        if kind.is_socket() || kind.is_block_device() {
            return Err(Error::input(&label, "", "not a regular file"));
        }
    }
    std::fs::File::open(path).map_err(|e| Error::io(&label, e))
}

/// The error of an input past its size limit.
pub(crate) fn too_large(label: &str, limit: u64) -> Error {
    Error::input(label, "", format!("too large: more than {limit} bytes"))
}

/// A reader that fails once more than `limit` bytes have passed, and remembers it (so that
/// the caller can give [`too_large`] rather than the error a parser made of it).
pub(crate) struct Limited<R> {
    inner: std::io::Take<R>,
    limit: u64,
    /// Set once the limit was passed.
    pub over: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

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
/// a longer one is refused with [`too_large`] after reading `limit + 1` bytes.
pub fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    let label = path.display().to_string();
    let file = open_input(path)?;
    let hint = file.metadata().map(|m| m.len()).unwrap_or(0).min(limit);
    let mut bytes = Vec::with_capacity(hint as usize + 1);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(&label, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(&label, limit));
    }
    Ok(bytes)
}
