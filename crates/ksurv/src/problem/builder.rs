//! Building a problem in code: [`ProblemBuilder`] goes from a map, a trap model, robots and `k`
//! to a validated [`Problem`] in one chained call, with vertices named by [`VertexRef`].
//!
//! Nothing is checked until [`ProblemBuilder::build`], which reports the first problem as an
//! [`Error::Input`] naming the field as a problem file would (`map.grid[2]`, `traps.p`,
//! `robots[0].goal`, `k`).

use super::{robot_of, Problem, TrapSpec, MAX_ROBOTS};
use crate::graph::VertexId;
use crate::maps::explicit::GraphSpec;
use crate::maps::grid::{GridFrame, Neighborhood};
use crate::maps::{self, Map, MapKind, MapSource, VertexRef};
use crate::traps::hazard::{Hazard, Profile};
use crate::{Error, Result};
use std::path::Path;

/// The default name of a built problem in error messages ([`ProblemBuilder::label`]).
pub const DEFAULT_LABEL: &str = "<code>";

/// A problem under construction; see [`Problem::builder`].
///
/// ```
/// use ksurv::maps::{grid::Neighborhood, VertexRef};
/// use ksurv::Problem;
/// let problem = Problem::builder()
///     .grid(&["....", ".@@.", "...."], Neighborhood::Four)
///     .disc_traps(1.5, 0.05)
///     .robots(2, (0, 1), (3, 1))
///     .robot(VertexRef::World(0.2, 0.1), VertexRef::Id(6))
///     .k(2)
///     .build()
///     .unwrap();
/// assert_eq!((problem.n(), problem.k), (3, 2));
/// assert_eq!(problem.robots[2].start, 0);
///
/// let err = Problem::builder()
///     .grid(&["..", ".@"], Neighborhood::Four)
///     .disc_traps(1.0, 0.1)
///     .robots(1, (0, 0), (1, 1))
///     .build();
/// assert_eq!(err.unwrap_err().to_string(), "<code>: robots[0].goal: cell [1, 1] is blocked, not a free vertex");
/// ```
#[derive(Debug, Clone, Default)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct ProblemBuilder {
    label: Option<String>,
    map: Option<MapChoice>,
    traps: Option<TrapChoice>,
    robots: Vec<(usize, VertexRef, VertexRef)>,
    k: Option<usize>,
}

#[derive(Debug, Clone)]
enum MapChoice {
    Source(MapSource),
    Map(Box<Map>),
}

/// A list of `(vertices, p)` shapes with their vertices not yet resolved.
type Shapes = Vec<(Vec<VertexRef>, f64)>;

#[derive(Debug, Clone)]
enum TrapChoice {
    Disc {
        radius: f64,
        p: f64,
    },
    VariableDisc {
        mean_radius: f64,
        p: f64,
    },
    Fixed(Shapes),
    Variable(Vec<Shapes>),
    HazardField {
        p: f64,
        lethality: Profile,
    },
    Risk {
        presence: Vec<f64>,
        width: usize,
        lethality: Profile,
    },
}

impl Problem {
    /// Starts building a problem in code; see [`ProblemBuilder`].
    pub fn builder() -> ProblemBuilder {
        ProblemBuilder::default()
    }
}

impl ProblemBuilder {
    /// Names the problem in error messages (default [`DEFAULT_LABEL`]).
    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// The map: a grid given as rows of MovingAI characters (`.`, `G`, `S` free, anything
    /// else blocked); cell `(x, y)` is column `x` of row `y`, from the top-left.
    pub fn grid<S: AsRef<str>>(self, rows: &[S], neighborhood: Neighborhood) -> Self {
        self.source(MapSource::Grid {
            rows: rows.iter().map(|r| r.as_ref().to_string()).collect(),
            neighborhood: neighborhood.degree(),
        })
    }

    /// The map: a MovingAI `.map` file.
    pub fn movingai(self, path: impl AsRef<Path>, neighborhood: Neighborhood) -> Self {
        self.source(MapSource::MovingAi {
            path: path.as_ref().to_path_buf(),
            neighborhood: neighborhood.degree(),
        })
    }

    /// The map: a ROS `map_server` YAML file and its image; vertices are named in world
    /// metres ([`VertexRef::World`]) or by cell.
    #[cfg(feature = "ros")]
    pub fn ros(self, path: impl AsRef<Path>, neighborhood: Neighborhood) -> Self {
        self.source(MapSource::Ros {
            path: path.as_ref().to_path_buf(),
            neighborhood: neighborhood.degree(),
        })
    }

    /// The map: an OpenStreetMap file (`.osm`, `.osm.gz`, `.osm.pbf`), densified every
    /// `spacing` metres when given, without components of fewer than
    /// [`DEFAULT_MIN_COMPONENT`](maps::osm::DEFAULT_MIN_COMPONENT) OSM nodes (but the
    /// largest); vertices are named by [`VertexRef::LonLat`].
    #[cfg(feature = "osm")]
    pub fn osm(self, path: impl AsRef<Path>, spacing: Option<f64>) -> Self {
        self.source(MapSource::Osm {
            path: path.as_ref().to_path_buf(),
            spacing,
            min_component: maps::osm::DEFAULT_MIN_COMPONENT,
        })
    }

    /// The map: an explicit graph of vertex coordinates and undirected edges, each as long as
    /// the distance of its endpoints.
    pub fn graph(self, vertices: Vec<[f64; 2]>, edges: &[(VertexId, VertexId)]) -> Self {
        self.source(MapSource::Graph(GraphSpec {
            vertices,
            edges: edges
                .iter()
                .map(|&(u, v)| (u64::from(u), u64::from(v), None))
                .collect(),
        }))
    }

    /// The map, from any source a problem file can name (with all its options).
    pub fn source(mut self, source: MapSource) -> Self {
        self.map = Some(MapChoice::Source(source));
        self
    }

    /// The map, already loaded.
    pub fn map(mut self, map: Map) -> Self {
        self.map = Some(MapChoice::Map(Box::new(map)));
        self
    }

    /// The trap model: the uniform `disc` model, a disc of `radius` (map units) about every
    /// vertex, each present with probability `p`.
    pub fn disc_traps(mut self, radius: f64, p: f64) -> Self {
        self.traps = Some(TrapChoice::Disc { radius, p });
        self
    }

    /// The trap model: `variable-disc`, every vertex a centre with probability `p` and a
    /// geometric radius of mean `mean_radius`.
    pub fn variable_disc_traps(mut self, mean_radius: f64, p: f64) -> Self {
        self.traps = Some(TrapChoice::VariableDisc { mean_radius, p });
        self
    }

    /// The trap model: a hazard of presence `p` and profile `lethality` about every vertex
    /// (docs/FORMATS.md; the `disc` model with a `lethality`).
    pub fn hazard_field(mut self, p: f64, lethality: Profile) -> Self {
        self.traps = Some(TrapChoice::HazardField { p, lethality });
        self
    }

    /// The trap model: a risk map on a grid, one presence probability per cell (row-major,
    /// `width` columns, row 0 at the top; obstacles included), each cell of positive presence
    /// a hazard at its centre with profile `lethality` (the `raster` model, from numbers).
    pub fn risk_grid(mut self, presence: Vec<f64>, width: usize, lethality: Profile) -> Self {
        self.traps = Some(TrapChoice::Risk {
            presence,
            width,
            lethality,
        });
        self
    }

    /// The trap model: independent fixed traps, each a set of vertices and its probability.
    /// On cell grids, blocked cells in a trap are dropped (only its free cells matter).
    pub fn fixed_traps<V: Into<VertexRef>>(
        mut self,
        traps: impl IntoIterator<Item = (Vec<V>, f64)>,
    ) -> Self {
        self.traps = Some(TrapChoice::Fixed(traps.into_iter().map(refs).collect()));
        self
    }

    /// The trap model: independent variable traps, each a list of exclusive `(vertices, p)`
    /// shapes whose probabilities sum to at most 1.
    pub fn variable_traps<V: Into<VertexRef>>(
        mut self,
        traps: impl IntoIterator<Item = Vec<(Vec<V>, f64)>>,
    ) -> Self {
        let traps = traps
            .into_iter()
            .map(|shapes| shapes.into_iter().map(refs).collect())
            .collect();
        self.traps = Some(TrapChoice::Variable(traps));
        self
    }

    /// Adds `count` robots, all from `start` to `goal`.
    pub fn robots(
        mut self,
        count: usize,
        start: impl Into<VertexRef>,
        goal: impl Into<VertexRef>,
    ) -> Self {
        self.robots.push((count, start.into(), goal.into()));
        self
    }

    /// Adds one robot from `start` to `goal`.
    pub fn robot(self, start: impl Into<VertexRef>, goal: impl Into<VertexRef>) -> Self {
        self.robots(1, start, goal)
    }

    /// The survivability parameter: plans maximise the probability that at least `k` robots
    /// arrive (default 1).
    pub fn k(mut self, k: usize) -> Self {
        self.k = Some(k);
        self
    }

    /// Loads the map, resolves every vertex and validates the problem as
    /// [`Problem::from_json`] does. A map and a trap model are required; `k` is 1 unless
    /// given.
    pub fn build(self) -> Result<Problem> {
        let file = self.label.as_deref().unwrap_or(DEFAULT_LABEL);
        let (map, tolerance) = match self.map {
            None => return Err(Error::input(file, "map", "no map was given")),
            Some(MapChoice::Source(source)) => {
                let map = maps::load(&source, file)?;
                let tolerance = maps::snap_tolerance(&source, &map);
                (map, tolerance)
            }
            Some(MapChoice::Map(map)) => {
                let tolerance = match &map.kind {
                    MapKind::Geo(_) => Some(maps::DEFAULT_SNAP_TOLERANCE_M),
                    MapKind::Grid(g) if map.snaps() => Some(g.cell_size()),
                    _ => None,
                };
                (*map, tolerance)
            }
        };
        let trap_spec = match self.traps {
            None => return Err(Error::input(file, "traps", "no trap model was given")),
            Some(TrapChoice::Disc { radius, p }) => TrapSpec::Disc { radius, p },
            Some(TrapChoice::VariableDisc { mean_radius, p }) => {
                TrapSpec::VariableDisc { mean_radius, p }
            }
            Some(TrapChoice::Fixed(traps)) => TrapSpec::Fixed(
                traps
                    .iter()
                    .enumerate()
                    .map(|(i, t)| shape(&map, t, file, &format!("traps.traps[{i}]")))
                    .collect::<Result<_>>()?,
            ),
            Some(TrapChoice::HazardField { p, lethality }) => TrapSpec::HazardDisc { p, lethality },
            Some(TrapChoice::Risk {
                presence,
                width,
                lethality,
            }) => risk_spec(&map, &presence, width, lethality, file)?,
            Some(TrapChoice::Variable(traps)) => TrapSpec::Variable(
                traps
                    .iter()
                    .enumerate()
                    .map(|(i, shapes)| {
                        shapes
                            .iter()
                            .enumerate()
                            .map(|(j, t)| {
                                shape(&map, t, file, &format!("traps.traps[{i}].shapes[{j}]"))
                            })
                            .collect()
                    })
                    .collect::<Result<_>>()?,
            ),
        };
        let total = self
            .robots
            .iter()
            .try_fold(0usize, |a, r| a.checked_add(r.0))
            .filter(|&t| t <= MAX_ROBOTS)
            .ok_or_else(|| {
                Error::input(
                    file,
                    "robots",
                    format!("more than {MAX_ROBOTS} robots exceed the limit"),
                )
            })?;
        let snapper = map.snapper(tolerance.unwrap_or(0.0));
        let (mut robots, mut snaps) = (Vec::with_capacity(total), Vec::with_capacity(total));
        let mut first = 0;
        for &(count, start, goal) in &self.robots {
            let pair = snapper.pair_refs(start, goal).map_err(|(i, m)| {
                let end = ["start", "goal"][i];
                Error::input(file, format!("robots[{first}].{end}"), m)
            })?;
            let (robot, snap) = robot_of(pair);
            robots.extend(std::iter::repeat_n(robot, count));
            snaps.extend(std::iter::repeat_n(snap, count));
            first += count;
        }
        drop(snapper);
        let mut problem = Problem::new(map, trap_spec, robots, self.k.unwrap_or(1), file)?;
        if snaps
            .iter()
            .any(|s| s.start_m.is_some() || s.goal_m.is_some())
        {
            problem.snaps = snaps;
        }
        problem.snap_tolerance = tolerance;
        Ok(problem)
    }
}

fn refs<V: Into<VertexRef>>((vs, p): (Vec<V>, f64)) -> (Vec<VertexRef>, f64) {
    (vs.into_iter().map(Into::into).collect(), p)
}

/// Resolves a trap's vertices; on cell grids, blocked cells inside the grid are dropped.
fn shape(
    map: &Map,
    (vs, p): &(Vec<VertexRef>, f64),
    file: &str,
    field: &str,
) -> Result<(Vec<VertexId>, f64)> {
    let blocked = |v: &VertexRef| match (v, &map.kind) {
        (VertexRef::Cell(x, y), MapKind::Grid(info)) => {
            info.frame == GridFrame::Cells
                && *x < info.width
                && *y < info.height
                && !info.passable(*x, *y)
        }
        _ => false,
    };
    let ids = vs
        .iter()
        .enumerate()
        .filter(|(_, v)| !blocked(v))
        .map(|(j, v)| {
            map.vertex(*v)
                .map_err(|m| Error::input(file, format!("{field}.vertices[{j}]"), m))
        })
        .collect::<Result<_>>()?;
    Ok((ids, *p))
}

/// The hazards of a risk grid: one per cell of positive presence, at the cell's centre.
fn risk_spec(
    map: &Map,
    presence: &[f64],
    width: usize,
    lethality: Profile,
    file: &str,
) -> Result<TrapSpec> {
    let MapKind::Grid(g) = &map.kind else {
        return Err(Error::input(
            file,
            "traps.risk",
            "a risk grid needs a grid map",
        ));
    };
    let height = presence.len() / width.max(1);
    if (width, height) != (g.width, g.height) || width * height != presence.len() {
        return Err(Error::input(
            file,
            "traps.risk",
            format!(
                "{} values in rows of {width}, the map is {}x{} cells (one value per cell)",
                presence.len(),
                g.width,
                g.height
            ),
        ));
    }
    let mut hazards = Vec::new();
    for (i, &p) in presence.iter().enumerate() {
        if !(0.0..=1.0).contains(&p) {
            let (x, y) = (i % width, i / width);
            return Err(Error::input(
                file,
                format!("traps.risk[{y}][{x}]"),
                format!("{p} is not a probability in [0, 1]"),
            ));
        }
        if p > 0.0 {
            hazards.push(Hazard {
                at: g.cell_coord(i % width, i / width),
                p,
                profile: 0,
            });
        }
    }
    Ok(TrapSpec::Hazards {
        profiles: vec![lethality],
        hazards,
    })
}
