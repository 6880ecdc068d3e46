//! A kSP instance `(G, M, {(s_i, g_i)}, k)`: [`Problem`], what it is made of, and how its paths
//! are checked.
//!
//! A problem comes from a problem file ([`Problem::from_file`], parsed in [`json`]; the files
//! it names are opened through a [`Files`] policy, in [`files`]), from code
//! ([`Problem::builder`], in [`builder`]) or from its parts ([`Problem::new`]). Its methods plan
//! ([`Problem::plan`], [`Problem::solve`]) and evaluate ([`Problem::evaluate`]).

pub mod builder;
/// Where the files a problem names are read from (the map loaders' [`crate::maps::files`]).
pub use crate::maps::files;
mod hazards;
pub mod json;
pub mod paths;
pub(crate) mod strict;

pub use builder::ProblemBuilder;
pub use files::{Disk, Files, NoFiles, Opened, Within};
pub use hazards::parse_profile;
pub use paths::MAX_PATH_VERTICES;
pub use strict::{parse_json, read_json};

use crate::eval::{self, Evaluation, Method};
use crate::graph::VertexId;
use crate::maps::{Map, Resolved, VertexRef};
use crate::plan::exact::{self, ExactOptions, ExactOutcome};
use crate::plan::heuristic::{self, HeuristicOptions, PlanOutcome};
use crate::progress::Progress;
use crate::traps::hazard::{Hazard, Profile};
use crate::traps::{self, FixedTraps, TrapModel, VariableDisc, VariableTraps};
use crate::{Error, Result};

/// Largest accepted JSON file parsed whole (a problem file, a line of `bench --jsonl`), in
/// bytes: 64 MiB. Parsed, a file of small numbers takes up to about 32 times its size (a
/// `serde_json::Value` of 32 bytes per two-byte `0,`, and a list's spare capacity), so this
/// keeps a hostile file near 2 GB. Paths and plan files are streamed and may be larger
/// ([`paths`]).
pub const MAX_JSON_BYTES: u64 = 1 << 26;
/// Most robots a problem may have.
pub const MAX_ROBOTS: usize = 1_000_000;

/// One robot's start and goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Robot {
    /// Start vertex.
    pub start: VertexId,
    /// Goal vertex.
    pub goal: VertexId,
}

/// How far snapping moved one robot's endpoints, in metres (OSM: great-circle; ROS: world).
/// `None` for an endpoint that was not snapped (given as a vertex id).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Snap {
    /// Distance from the given start to the start vertex.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_m: Option<f64>,
    /// Distance from the given goal to the goal vertex.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_m: Option<f64>,
}

/// The robot of a resolved start and goal, and how far they were snapped (in metres, rounded to
/// the millimetre).
fn robot_of([s, g]: [Resolved; 2]) -> (Robot, Snap) {
    let mm = |d: Option<f64>| d.map(|d| (d * 1e3).round() / 1e3);
    (
        Robot {
            start: s.vertex,
            goal: g.vertex,
        },
        Snap {
            start_m: mm(s.moved),
            goal_m: mm(g.moved),
        },
    )
}

/// The trap model as written in the problem file (before it is bound to the map).
#[derive(Debug, Clone, PartialEq)]
pub enum TrapSpec {
    /// Uniform fixed r-disc.
    Disc {
        /// Radius in map units.
        radius: f64,
        /// Probability of each centre.
        p: f64,
    },
    /// Variable disc with geometric radius.
    VariableDisc {
        /// Mean radius.
        mean_radius: f64,
        /// Probability of each centre.
        p: f64,
    },
    /// Explicit fixed traps `(vertices, p)`.
    Fixed(Vec<(Vec<VertexId>, f64)>),
    /// Explicit variable traps, each a list of `(vertices, p)` shapes.
    Variable(Vec<Vec<(Vec<VertexId>, f64)>>),
    /// Every vertex the centre of a hazard of presence `p` and one lethality profile
    /// (docs/FORMATS.md; a `step` profile of peak 1 is exactly [`TrapSpec::Disc`]).
    HazardDisc {
        /// Presence of each hazard.
        p: f64,
        /// The lethality profile.
        lethality: Profile,
    },
    /// Hazards at given points, in map coordinates (the `hazards`, `raster` and `geojson`
    /// models, resolved).
    Hazards {
        /// The distinct profiles.
        profiles: Vec<Profile>,
        /// The hazards; their profile ids index `profiles`.
        hazards: Vec<Hazard>,
    },
    /// Several models, all independent.
    List(Vec<TrapSpec>),
}

impl TrapSpec {
    /// Binds the spec to a map. Errors as [`FixedTraps::new`] and [`VariableTraps::new`] do
    /// ([`Problem::new`] checks the spec first, with the problem file's field names).
    pub fn build(&self, map: &Map) -> Result<TrapModel> {
        let n = map.graph.num_vertices();
        Ok(match self {
            TrapSpec::Disc { radius, p } => {
                TrapModel::Fixed(traps::disc::build_disc(map, *radius, *p))
            }
            TrapSpec::VariableDisc { mean_radius, p } => TrapModel::VariableDisc(VariableDisc {
                p: *p,
                mean_radius: *mean_radius,
            }),
            TrapSpec::Fixed(t) => TrapModel::Fixed(FixedTraps::new(t.clone(), n)?),
            TrapSpec::Variable(t) => TrapModel::Variable(VariableTraps::new(t.clone(), n)?),
            TrapSpec::HazardDisc { p, lethality } => match lethality.step_radius() {
                Some(radius) if lethality.is_hard() => {
                    TrapModel::Fixed(traps::disc::build_disc(map, radius, *p))
                }
                _ => traps::composite::hazard_disc(map, *p, lethality),
            },
            TrapSpec::Hazards { profiles, hazards } => {
                traps::composite::hazards(map, profiles.clone(), hazards.clone())?
            }
            TrapSpec::List(specs) => {
                traps::composite::list(specs.iter().map(|s| s.build(map)).collect::<Result<_>>()?)
            }
        })
    }

    /// The disc radius, for disc models.
    pub fn radius(&self) -> Option<f64> {
        match self {
            TrapSpec::Disc { radius, .. } => Some(*radius),
            TrapSpec::VariableDisc { mean_radius, .. } => Some(*mean_radius),
            TrapSpec::HazardDisc { lethality, .. } => Some(lethality.reach()),
            _ => None,
        }
    }
}

/// A complete kSP instance `(G, M, {(s_i, g_i)}, k)`.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The map and its graph `G`.
    pub map: Map,
    /// The trap model as written.
    pub trap_spec: TrapSpec,
    /// The trap model bound to the map.
    pub traps: TrapModel,
    /// The robots, in order.
    pub robots: Vec<Robot>,
    /// The survivability parameter.
    pub k: usize,
    /// Where the problem came from, for error messages.
    pub file: String,
    /// Per robot, how far its endpoints were snapped (empty unless coordinates were snapped on
    /// an OSM or ROS map).
    pub snaps: Vec<Snap>,
    /// The map's snap tolerance ([`maps::snap_tolerance`](crate::maps::snap_tolerance)), on maps that snap.
    pub snap_tolerance: Option<f64>,
}

impl Problem {
    /// Assembles and validates a problem built in code.
    ///
    /// ```
    /// use ksurv::problem::{Problem, Robot, TrapSpec};
    /// let map = ksurv::maps::grid::from_rows(&["...".into(), "...".into()], 4, "code", "grid").unwrap();
    /// let p = Problem::new(map, TrapSpec::Disc { radius: 1.0, p: 0.1 }, vec![Robot { start: 0, goal: 5 }; 2], 1, "code").unwrap();
    /// assert_eq!(p.robots.len(), 2);
    /// ```
    pub fn new(
        map: Map,
        trap_spec: TrapSpec,
        robots: Vec<Robot>,
        k: usize,
        file: &str,
    ) -> Result<Problem> {
        if robots.is_empty() {
            return Err(Error::input(
                file,
                "robots",
                "there must be at least one robot",
            ));
        }
        if k < 1 || k > robots.len() {
            return Err(Error::input(
                file,
                "k",
                format!(
                    "k = {k} is outside 1..{} (n = {})",
                    robots.len(),
                    robots.len()
                ),
            ));
        }
        let nv = map.graph.num_vertices();
        let comps = map.graph.components();
        for (i, r) in robots.iter().enumerate() {
            for (name, v) in [("start", r.start), ("goal", r.goal)] {
                if v as usize >= nv {
                    return Err(Error::input(
                        file,
                        format!("robots[{i}].{name}"),
                        format!("vertex {v} is out of range"),
                    ));
                }
            }
            if comps[r.start as usize] != comps[r.goal as usize] {
                return Err(Error::input(
                    file,
                    format!("robots[{i}].goal"),
                    format!(
                        "goal vertex {} is unreachable from start vertex {} (different components)",
                        r.goal, r.start
                    ),
                ));
            }
        }
        validate_traps(&trap_spec, nv, file, "traps")?;
        if let Some((radius, field)) = disc_radius(&trap_spec, "traps") {
            let size = traps::disc::membership_estimate(&map, radius) / nv.max(1) as f64;
            if size > traps::disc::MAX_DISC_SIZE as f64 {
                return Err(Error::input(
                    file,
                    field,
                    format!(
                        "radius {radius} makes each disc hold about {size:.3e} vertices, over the limit of {}",
                        traps::disc::MAX_DISC_SIZE
                    ),
                ));
            }
        }
        let traps = trap_spec.build(&map)?;
        Ok(Problem {
            map,
            trap_spec,
            traps,
            robots,
            k,
            file: file.to_string(),
            snaps: Vec::new(),
            snap_tolerance: None,
        })
    }

    /// Number of robots `n`.
    pub fn n(&self) -> usize {
        self.robots.len()
    }

    /// Plans paths maximising `Survive_k` with the heuristic planner (the paper's Algorithm 1,
    /// [`heuristic::plan`]); the plan's evaluation is exact.
    ///
    /// ```
    /// use ksurv::{PlanOptions, Problem};
    /// let problem = ksurv::paper::environment(1, 3, 1);
    /// let plan = problem.plan(&PlanOptions { candidates: 10, ..Default::default() }).unwrap();
    /// assert_eq!(plan.paths.len(), 3);
    /// ```
    ///
    /// Errors for invalid options ([`HeuristicOptions::validate`]) and as [`heuristic::plan`]
    /// does.
    pub fn plan(&self, opts: &HeuristicOptions) -> Result<PlanOutcome> {
        opts.validate()?;
        heuristic::plan(self, self.k, opts)
    }

    /// [`Problem::plan`], reporting to `progress` (a `false` answer stops the plan early, with
    /// the best plan so far).
    pub fn plan_with_progress(
        &self,
        opts: &HeuristicOptions,
        progress: &dyn Progress,
    ) -> Result<PlanOutcome> {
        opts.validate()?;
        heuristic::plan_with_progress(self, self.k, opts, progress)
    }

    /// Finds an optimal plan with the complete search ([`exact::solve`]), or under a limit the
    /// best plan found and a proven upper bound.
    pub fn solve(&self, opts: &ExactOptions) -> Result<ExactOutcome> {
        exact::solve(self, self.k, opts, None)
    }

    /// A path named vertex by vertex (cells, ids or points, resolved by [`Map::vertex`]); the
    /// error's field is `path[j]`. It is not checked against a robot: [`Problem::evaluate`]
    /// does that.
    ///
    /// ```
    /// use ksurv::{Neighborhood, Problem};
    /// let problem = Problem::builder()
    ///     .grid(&["...", ".@."], Neighborhood::Four)
    ///     .disc_traps(1.0, 0.1)
    ///     .robots(1, (0, 1), (2, 1))
    ///     .build()
    ///     .unwrap();
    /// assert_eq!(problem.path([(0, 1), (0, 0), (1, 0), (2, 0), (2, 1)]).unwrap(), vec![3, 0, 1, 2, 4]);
    /// assert!(problem.path([(1, 1)]).is_err());
    /// ```
    pub fn path<V: Into<VertexRef>>(
        &self,
        vertices: impl IntoIterator<Item = V>,
    ) -> Result<Vec<VertexId>> {
        vertices
            .into_iter()
            .enumerate()
            .map(|(j, v)| {
                self.map
                    .vertex(v.into())
                    .map_err(|m| Error::input(&self.file, format!("path[{j}]"), m))
            })
            .collect()
    }

    /// Evaluates one path per robot ([`eval::evaluate`]), after checking each against its
    /// robot ([`Problem::check_path`]; the error's field is `paths[i]`).
    ///
    /// ```
    /// use ksurv::{Method, Neighborhood, Problem};
    /// let problem = Problem::builder()
    ///     .grid(&["..."], Neighborhood::Four)
    ///     .fixed_traps([(vec![(1, 0)], 0.5)])
    ///     .robots(2, (0, 0), (2, 0))
    ///     .build()
    ///     .unwrap();
    /// let e = problem.evaluate(&[vec![0, 1, 2], vec![0, 1, 2]], Method::Exact).unwrap();
    /// assert_eq!(e.distribution, vec![0.5, 0.0, 0.5]);
    /// let err = problem.evaluate(&[vec![0, 2], vec![0, 1, 2]], Method::Exact).unwrap_err();
    /// assert_eq!(err.to_string(), "<code>: paths[0]: vertices 0 and 2 (positions 0 and 1) are not adjacent");
    /// ```
    pub fn evaluate(&self, paths: &[Vec<VertexId>], method: Method) -> Result<Evaluation> {
        if paths.len() != self.n() {
            return Err(Error::input(
                &self.file,
                "paths",
                format!(
                    "has {} paths, the problem has {} robots",
                    paths.len(),
                    self.n()
                ),
            ));
        }
        for (i, p) in paths.iter().enumerate() {
            self.check_path(i, p)
                .map_err(|e| Error::input(&self.file, format!("paths[{i}]"), e))?;
        }
        eval::evaluate(&self.traps, &self.map.graph, paths, self.k, method)
    }

    /// Checks that `path` is a walk of `G` from robot `i`'s start to its goal.
    ///
    /// ```
    /// use ksurv::problem::{PathError, Problem};
    /// use ksurv::maps::grid::Neighborhood;
    /// let problem = Problem::builder()
    ///     .grid(&["...", "..."], Neighborhood::Four)
    ///     .disc_traps(1.0, 0.1)
    ///     .robots(1, (0, 0), (2, 0))
    ///     .build()
    ///     .unwrap();
    /// assert_eq!(problem.check_path(0, &[0, 1, 2]), Ok(()));
    /// assert_eq!(problem.check_path(0, &[0, 2]), Err(PathError::NotAdjacent { at: 0, from: 0, to: 2 }));
    /// assert_eq!(problem.check_path(1, &[0]), Err(PathError::NoSuchRobot { robot: 1, robots: 1 }));
    /// ```
    pub fn check_path(&self, i: usize, path: &[VertexId]) -> std::result::Result<(), PathError> {
        let Some(r) = self.robots.get(i) else {
            return Err(PathError::NoSuchRobot {
                robot: i,
                robots: self.n(),
            });
        };
        let (Some(&first), Some(&last)) = (path.first(), path.last()) else {
            return Err(PathError::Empty);
        };
        if first != r.start {
            return Err(PathError::WrongStart {
                robot: i,
                first,
                start: r.start,
            });
        }
        if last != r.goal {
            return Err(PathError::WrongGoal {
                robot: i,
                last,
                goal: r.goal,
            });
        }
        for (at, w) in path.windows(2).enumerate() {
            if self.map.graph.edge_length(w[0], w[1]).is_none() {
                return Err(PathError::NotAdjacent {
                    at,
                    from: w[0],
                    to: w[1],
                });
            }
        }
        Ok(())
    }
}

/// Why a path is not a valid path of its robot ([`Problem::check_path`]). The messages are the
/// ones ksurv prints after the file and field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    /// The robot index is not one of the problem's robots.
    #[error("robot {robot} does not exist (the problem has {robots} robots)")]
    NoSuchRobot {
        /// The index given.
        robot: usize,
        /// The number of robots.
        robots: usize,
    },
    /// The path has no vertex.
    #[error("the path is empty")]
    Empty,
    /// The path does not start at the robot's start.
    #[error("starts at vertex {first}, robot {robot} starts at vertex {start}")]
    WrongStart {
        /// The robot.
        robot: usize,
        /// The path's first vertex.
        first: VertexId,
        /// The robot's start.
        start: VertexId,
    },
    /// The path does not end at the robot's goal.
    #[error("ends at vertex {last}, robot {robot}'s goal is vertex {goal}")]
    WrongGoal {
        /// The robot.
        robot: usize,
        /// The path's last vertex.
        last: VertexId,
        /// The robot's goal.
        goal: VertexId,
    },
    /// Two consecutive vertices (positions `at` and `at + 1`) are not joined by an edge.
    #[error("vertices {from} and {to} (positions {at} and {}) are not adjacent", at + 1)]
    NotAdjacent {
        /// Position of `from` in the path.
        at: usize,
        /// The vertex at `at`.
        from: VertexId,
        /// The vertex at `at + 1`.
        to: VertexId,
    },
}

/// The radius of every model that puts a disc about each vertex, and its field, for the
/// disc-size limit (the first one over it is reported).
fn disc_radius(spec: &TrapSpec, at: &str) -> Option<(f64, String)> {
    match spec {
        TrapSpec::Disc { radius, .. } => Some((*radius, format!("{at}.radius"))),
        TrapSpec::HazardDisc { lethality, .. } => {
            Some((lethality.reach(), format!("{at}.lethality.radius")))
        }
        TrapSpec::List(specs) => specs
            .iter()
            .enumerate()
            .filter_map(|(i, s)| disc_radius(s, &format!("{at}[{i}]")))
            .max_by(|a, b| a.0.total_cmp(&b.0)),
        _ => None,
    }
}

/// Checks a spec's values; `at` is its field (`traps`, or `traps[i]` in a list).
fn validate_traps(spec: &TrapSpec, nv: usize, file: &str, at: &str) -> Result<()> {
    let check_p = |p: f64, field: &str| {
        if !(0.0..=1.0).contains(&p) {
            return Err(Error::input(
                file,
                field,
                format!("probability {p} is outside [0, 1]"),
            ));
        }
        Ok(())
    };
    let check_ids = |vs: &[VertexId], field: &str| match vs.iter().find(|&&v| v as usize >= nv) {
        Some(v) => Err(Error::input(
            file,
            field,
            format!("vertex id {v} is out of range"),
        )),
        None => Ok(()),
    };
    match spec {
        TrapSpec::Disc { radius: r, p } | TrapSpec::VariableDisc { mean_radius: r, p } => {
            if !(r.is_finite() && *r >= 0.0) {
                return Err(Error::input(
                    file,
                    format!("{at}.radius"),
                    format!("radius {r} must be a finite non-negative number"),
                ));
            }
            check_p(*p, &format!("{at}.p"))
        }
        TrapSpec::Fixed(ts) => ts.iter().enumerate().try_for_each(|(i, (vs, p))| {
            check_p(*p, &format!("{at}.traps[{i}].p"))?;
            check_ids(vs, &format!("{at}.traps[{i}].vertices"))
        }),
        TrapSpec::Variable(ts) => ts.iter().enumerate().try_for_each(|(i, shapes)| {
            for (j, (vs, p)) in shapes.iter().enumerate() {
                check_p(*p, &format!("{at}.traps[{i}].shapes[{j}].p"))?;
                check_ids(vs, &format!("{at}.traps[{i}].shapes[{j}].vertices"))?;
            }
            let sum: f64 = shapes.iter().map(|s| s.1).sum();
            if sum > 1.0 + 1e-12 {
                return Err(Error::input(
                    file,
                    format!("{at}.traps[{i}].shapes"),
                    format!("shape probabilities sum to {sum}, over 1"),
                ));
            }
            Ok(())
        }),
        TrapSpec::HazardDisc { p, lethality } => {
            check_p(*p, &format!("{at}.p"))?;
            check_profile(lethality, file, &format!("{at}.lethality"))
        }
        TrapSpec::Hazards { profiles, hazards } => {
            for (i, pr) in profiles.iter().enumerate() {
                check_profile(pr, file, &format!("{at}.profiles[{i}]"))?;
            }
            for (i, h) in hazards.iter().enumerate() {
                check_p(h.p, &format!("{at}.hazards[{i}].p"))?;
                if !(h.at.iter().all(|x| x.is_finite())) {
                    return Err(Error::input(
                        file,
                        format!("{at}.hazards[{i}].at"),
                        "must be a finite point",
                    ));
                }
                if h.profile as usize >= profiles.len() {
                    return Err(Error::input(
                        file,
                        format!("{at}.hazards[{i}]"),
                        format!("profile {} is out of range", h.profile),
                    ));
                }
            }
            Ok(())
        }
        TrapSpec::List(specs) => {
            if specs.is_empty() {
                return Err(Error::input(file, at, "a list of models must not be empty"));
            }
            specs.iter().enumerate().try_for_each(|(i, s)| {
                if matches!(s, TrapSpec::List(_)) {
                    return Err(Error::input(
                        file,
                        format!("{at}[{i}]"),
                        "a list of models may not hold another list",
                    ));
                }
                validate_traps(s, nv, file, &format!("{at}[{i}]"))
            })
        }
    }
}

/// A profile's parameters, with the profile's field in the error.
fn check_profile(p: &Profile, file: &str, field: &str) -> Result<()> {
    p.check()
        .map_err(|(key, m)| Error::input(file, format!("{field}.{key}"), m))
}
