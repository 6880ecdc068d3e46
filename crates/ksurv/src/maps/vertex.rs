//! Naming vertices: a map's own notation (JSON values of the problem files),
//! the typed [`VertexRef`] of code, and the joint snapping of a robot's start and goal.

use super::{grid, haversine_m, nearest_vertex, Map, MapKind};
use crate::graph::VertexId;
use serde_json::Value;

/// A vertex named in code, resolved against a map by [`Map::vertex`] (or, for a robot's start
/// and goal, by [`Snapper::pair_refs`]).
///
/// Integers convert to [`VertexRef::Id`] and `(usize, usize)` pairs to [`VertexRef::Cell`]:
///
/// ```
/// use ksurv::maps::VertexRef;
/// assert_eq!(VertexRef::from(3), VertexRef::Id(3));
/// assert_eq!(VertexRef::from((2, 1)), VertexRef::Cell(2, 1));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VertexRef {
    /// A vertex id, on every map.
    Id(VertexId),
    /// The grid cell in column `x`, row `y` from the top-left, which must be free. Grid maps
    /// only (MovingAI, inline and ROS occupancy grids).
    Cell(usize, usize),
    /// A point in the graph's own coordinates (grid cells, ROS world metres, an explicit
    /// graph's coordinates, local metres of an OSM map): its nearest vertex. On maps that snap
    /// ([`Map::snaps`]), a robot's start and goal snap jointly, as [`Snapper`] describes.
    World(f64, f64),
    /// `(longitude, latitude)` in degrees, on OSM maps only: the nearest vertex (snapped like
    /// [`VertexRef::World`]).
    LonLat(f64, f64),
}

impl From<VertexId> for VertexRef {
    fn from(v: VertexId) -> Self {
        VertexRef::Id(v)
    }
}

impl From<(usize, usize)> for VertexRef {
    fn from((x, y): (usize, usize)) -> Self {
        VertexRef::Cell(x, y)
    }
}

impl std::fmt::Display for VertexRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VertexRef::Id(v) => write!(f, "vertex {v}"),
            VertexRef::Cell(x, y) => write!(f, "cell [{x}, {y}]"),
            VertexRef::World(x, y) => write!(f, "point [{x}, {y}]"),
            VertexRef::LonLat(lon, lat) => write!(f, "[lon, lat] [{lon}, {lat}]"),
        }
    }
}

impl Map {
    /// Resolves a vertex written in the map's own notation (see docs/FORMATS.md).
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
        if let Some(id) = v.as_u64() {
            return self.vertex_id(id);
        }
        let pair = coordinate_pair(v)?;
        match &self.kind {
            MapKind::Grid(info) => match info.frame {
                grid::GridFrame::Cells => info.resolve_cell(pair),
                grid::GridFrame::World { .. } => self.nearest(pair),
            },
            MapKind::Explicit => Err(format!("vertex {v}: explicit graphs name vertices by id")),
            MapKind::Geo(geo) => self.nearest(geo.project(pair)),
        }
    }

    /// Resolves a typed vertex reference; the error message does not name the file.
    ///
    /// ```
    /// use ksurv::maps::{grid, VertexRef};
    /// let map = grid::from_rows(&["..@".to_string(), "...".to_string()], 4, "x", "grid").unwrap();
    /// assert_eq!(map.vertex(VertexRef::Cell(1, 1)), Ok(3));
    /// assert_eq!(map.vertex(VertexRef::World(0.9, 1.2)), Ok(3));
    /// assert_eq!(map.vertex((2, 0).into()).unwrap_err(), "cell [2, 0] is blocked, not a free vertex");
    /// assert!(map.vertex(VertexRef::LonLat(7.4, 43.7)).is_err());
    /// ```
    pub fn vertex(&self, v: VertexRef) -> std::result::Result<VertexId, String> {
        match v {
            VertexRef::Id(id) => self.vertex_id(id.into()),
            VertexRef::Cell(x, y) => match &self.kind {
                MapKind::Grid(info) => info.cell_vertex(x, y),
                _ => Err(format!("{v}: only grid maps have cells")),
            },
            VertexRef::World(x, y) => self.nearest(finite(v, [x, y])?),
            VertexRef::LonLat(lon, lat) => match &self.kind {
                MapKind::Geo(geo) => self.nearest(geo.project(finite(v, [lon, lat])?)),
                _ => Err(format!(
                    "{v}: only OSM maps name vertices by longitude and latitude"
                )),
            },
        }
    }

    fn vertex_id(&self, id: u64) -> std::result::Result<VertexId, String> {
        let n = self.graph.num_vertices();
        if (id as usize) < n {
            Ok(id as VertexId)
        } else {
            Err(format!(
                "vertex id {id} is out of range (the map has {n} vertices)"
            ))
        }
    }

    /// The vertex nearest to graph coordinates `xy`.
    fn nearest(&self, xy: [f64; 2]) -> std::result::Result<VertexId, String> {
        nearest_vertex(&self.graph, xy).ok_or_else(|| match self.kind {
            MapKind::Grid(_) => "the map has no free cell".to_string(),
            _ => "the map has no vertices".to_string(),
        })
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

/// `xy`, or why `v` is not a finite point.
fn finite(v: VertexRef, xy: [f64; 2]) -> std::result::Result<[f64; 2], String> {
    if xy[0].is_finite() && xy[1].is_finite() {
        Ok(xy)
    } else {
        Err(format!("{v} has a non-finite coordinate"))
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

/// A start or goal resolved by [`Snapper::pair`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    /// The vertex.
    pub vertex: VertexId,
    /// How far the given coordinates are from the vertex, when they were snapped: great-circle
    /// metres on OSM maps, world metres on ROS maps.
    pub moved: Option<f64>,
}

/// One endpoint before snapping: a vertex already, or a point in the map's notation.
#[derive(Debug, Clone, Copy)]
enum Endpoint {
    Fixed(VertexId),
    Point([f64; 2]),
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

/// The error of [`Snapper::pair`]: which endpoint (0: start, 1: goal) and what is wrong.
pub type SnapError = (usize, String);

impl Snapper<'_> {
    /// Resolves `[start, goal]` written in the map's notation; an error says which (0: start,
    /// 1: goal) and what is wrong.
    pub fn pair(
        &self,
        start: &Value,
        goal: &Value,
    ) -> std::result::Result<[Resolved; 2], SnapError> {
        let fixed = |i: usize, v: &Value| self.map.resolve_vertex(v).map_err(|m| (i, m));
        let point = |i: usize, v: &Value| {
            if !(self.map.snaps() && v.is_array()) {
                return Ok(None);
            }
            let pair = coordinate_pair(v).map_err(|m| (i, m))?;
            self.nonempty(i)?;
            Ok(Some(pair))
        };
        let (ps, pg) = (point(0, start)?, point(1, goal)?);
        let s = match ps {
            Some(p) => Endpoint::Point(p),
            None => Endpoint::Fixed(fixed(0, start)?),
        };
        let g = match pg {
            Some(p) => Endpoint::Point(p),
            None => Endpoint::Fixed(fixed(1, goal)?),
        };
        Ok(self.endpoints(s, g))
    }

    /// Resolves typed `[start, goal]` references; points ([`VertexRef::World`],
    /// [`VertexRef::LonLat`]) snap jointly on maps that snap, as [`Snapper::pair`] does.
    ///
    /// ```
    /// use ksurv::maps::{grid, VertexRef};
    /// let map = grid::from_rows(&["...".to_string()], 4, "x", "grid").unwrap();
    /// let [s, g] = map.snapper(0.0).pair_refs(VertexRef::Cell(0, 0), VertexRef::Id(2)).unwrap();
    /// assert_eq!((s.vertex, g.vertex, s.moved), (0, 2, None));
    /// ```
    pub fn pair_refs(
        &self,
        start: VertexRef,
        goal: VertexRef,
    ) -> std::result::Result<[Resolved; 2], SnapError> {
        let endpoint = |i: usize, v: VertexRef| -> std::result::Result<Endpoint, SnapError> {
            let point = match (v, &self.map.kind) {
                (VertexRef::World(x, y), MapKind::Geo(geo)) => {
                    Some(geo.unproject(finite(v, [x, y]).map_err(|m| (i, m))?))
                }
                (VertexRef::LonLat(x, y), MapKind::Geo(_)) | (VertexRef::World(x, y), _)
                    if self.map.snaps() =>
                {
                    Some(finite(v, [x, y]).map_err(|m| (i, m))?)
                }
                _ => None,
            };
            match point {
                Some(p) => {
                    self.nonempty(i)?;
                    Ok(Endpoint::Point(p))
                }
                None => Ok(Endpoint::Fixed(self.map.vertex(v).map_err(|m| (i, m))?)),
            }
        };
        let s = endpoint(0, start)?;
        let g = endpoint(1, goal)?;
        Ok(self.endpoints(s, g))
    }

    fn nonempty(&self, i: usize) -> std::result::Result<(), SnapError> {
        if self.map.graph.num_vertices() == 0 {
            return Err((i, "the map has no vertices".to_string()));
        }
        Ok(())
    }

    /// The joint snap of two endpoints (see the type's documentation).
    fn endpoints(&self, start: Endpoint, goal: Endpoint) -> [Resolved; 2] {
        let (s, g) = match (start, goal) {
            (Endpoint::Fixed(s), Endpoint::Fixed(g)) => {
                return [s, g].map(|vertex| Resolved {
                    vertex,
                    moved: None,
                })
            }
            other => other,
        };
        // Per component: squared distance and vertex of the nearest vertex to each endpoint.
        let table = |e: Endpoint| {
            let mut t = vec![(f64::INFINITY, VertexId::MAX); self.components];
            match e {
                Endpoint::Fixed(v) => t[self.comp[v as usize] as usize] = (0.0, v),
                Endpoint::Point(p) => {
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
            t
        };
        let (ts, tg) = (table(s), table(g));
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
        let resolved = |e: Endpoint, v: VertexId| Resolved {
            vertex: v,
            moved: match e {
                Endpoint::Point(p) => Some(self.distance(p, v)),
                Endpoint::Fixed(_) => None,
            },
        };
        [resolved(s, ts[cs].1), resolved(g, tg[cg].1)]
    }

    /// Graph coordinates of a point in the map's notation.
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
