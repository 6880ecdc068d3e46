//! The plan / evaluation output object of docs/FORMATS.md.
//!
//! Field order follows docs/FORMATS.md. Every number in it is derived from the paths, except the
//! phases' `ms`, which are wall-clock timings and the only part that differs between runs.

use crate::eval::Evaluation;
use crate::graph::VertexId;
use crate::problem::{Problem, Snap};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// One path of a report.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PathReport {
    /// Robot index.
    pub robot: usize,
    /// Vertex ids.
    pub vertices: Vec<VertexId>,
    /// The vertices in map notation (`[x, y]` cells, world metres, or `[lon, lat]`).
    pub coords: Vec<[f64; 2]>,
    /// Sum of edge lengths.
    pub length: f64,
    /// `Pr(P)`: probability that this path alone is not blocked.
    pub survival: f64,
    /// How far the robot's start and goal coordinates were snapped (OSM and ROS maps only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snap: Option<Snap>,
}

/// The `method` block of a report: how the paths were found (or, for a timed Monte Carlo
/// estimate, how it was drawn). Fields are written in alphabetical order.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum MethodReport {
    /// The heuristic planner (`name: "heuristic"`).
    Heuristic(HeuristicMethod),
    /// The complete search, seeded with the heuristic (`name: "exact"`).
    Exact(ExactMethod),
    /// A Monte Carlo estimate under a time limit (`name: "monte-carlo"`), asked for or the
    /// default method's fallback.
    MonteCarlo(MonteCarloMethod),
    /// The default evaluation under a time limit, when an exact evaluator fitted in it
    /// (`name: "exact"`).
    Evaluation(EvalMethod),
}

impl MethodReport {
    /// Did a time limit cut the run short? (`false` when there was none.)
    pub fn stopped_early(&self) -> bool {
        match self {
            MethodReport::Heuristic(h) => h.stopped_early.unwrap_or(false),
            MethodReport::Exact(e) => e.stopped_early,
            MethodReport::MonteCarlo(m) => m.stopped_early,
            MethodReport::Evaluation(e) => e.stopped_early,
        }
    }
}

/// The heuristic planner's settings.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct HeuristicMethod {
    /// Candidate paths `w`.
    pub candidates: usize,
    /// The generator's name.
    pub generate: Cow<'static, str>,
    /// `joint` or `paper`.
    pub improve: Cow<'static, str>,
    /// Local maxima `T`.
    pub local_maxima: usize,
    /// Most distinct routes.
    pub max_routes: usize,
    /// `heuristic`.
    pub name: Cow<'static, str>,
    /// The penalty generator's edge-length factor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub penalty_factor: Option<f64>,
    /// Random seed.
    pub seed: u64,
    /// The selector's name.
    pub select: Cow<'static, str>,
    /// With a time limit: did it cut the plan short?
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped_early: Option<bool>,
    /// The time limit in seconds, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_limit: Option<f64>,
    /// The longest subpath (in vertices) one shortening move replaces.
    pub window: usize,
}

/// The complete search's settings and size.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ExactMethod {
    /// The heuristic that planned the incumbent.
    pub incumbent: HeuristicMethod,
    /// `exact`.
    pub name: Cow<'static, str>,
    /// The node limit, or `null`.
    pub node_limit: Option<u64>,
    /// Search nodes generated.
    pub nodes: u64,
    /// Did a limit stop the search before it proved the optimum?
    pub stopped_early: bool,
    /// The time limit in seconds, or `null`.
    pub time_limit: Option<f64>,
}

/// A timed Monte Carlo estimate.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct MonteCarloMethod {
    /// `monte-carlo`.
    pub name: Cow<'static, str>,
    /// Samples drawn.
    pub samples: u64,
    /// Samples asked for.
    pub samples_requested: u64,
    /// Random seed.
    pub seed: u64,
    /// Did the time limit stop it before `samples_requested`?
    pub stopped_early: bool,
    /// The time limit in seconds.
    pub time_limit: f64,
}

/// The default evaluation under a time limit, evaluated exactly.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct EvalMethod {
    /// `exact`.
    pub name: Cow<'static, str>,
    /// Always `false`: an exact evaluator runs only when its estimated time fits the limit.
    pub stopped_early: bool,
    /// The time limit in seconds.
    pub time_limit: f64,
}

/// One phase of a planner run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Phase {
    /// `load` (reading the problem and binding its map and traps, before any time limit
    /// starts), then `generation`, `selection`, `replacement`, `improvement`, or `heuristic`
    /// and `search`; for an evaluation under a time limit, `load` and `evaluation`.
    pub name: String,
    /// Wall-clock milliseconds.
    pub ms: f64,
    /// `Survive_k` at the end of the phase (`null` when there is no n-set yet).
    pub survivability: Option<f64>,
}

/// The output object of `plan` and `eval`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Report {
    /// Survivability parameter.
    pub k: usize,
    /// Number of robots.
    pub n: usize,
    /// `Survive_k` of the paths.
    pub survivability: f64,
    /// Monte Carlo only: 95% Wilson interval.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confidence_interval: Option<[f64; 2]>,
    /// `d[j]`, `j = 0..=n`.
    pub distribution: Vec<f64>,
    /// The paths.
    pub paths: Vec<PathReport>,
    /// Planner settings (plan, and `eval` under a time limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<MethodReport>,
    /// Planner phases (plan, and `eval` under a time limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phases: Option<Vec<Phase>>,
    /// `true` only when a complete method proved the optimum.
    pub optimal: bool,
    /// Complete method only: proven upper bound on the optimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_bound: Option<f64>,
    /// Are `survivability` and `distribution` exact? (`false`: a Monte Carlo estimate, with its
    /// `confidence_interval`.)
    pub exact: bool,
    /// The evaluator that produced them: `subset-transform`, `window-sweep`, `lattice`,
    /// `inclusion-exclusion` or `monte-carlo`.
    pub evaluator: Cow<'static, str>,
}

impl Report {
    /// Builds the report of `paths` from their evaluation.
    pub fn new(problem: &Problem, k: usize, paths: &[Vec<VertexId>], eval: &Evaluation) -> Report {
        let paths = paths
            .iter()
            .enumerate()
            .map(|(i, p)| PathReport {
                robot: i,
                vertices: p.clone(),
                coords: p.iter().map(|&v| problem.map.vertex_notation(v)).collect(),
                length: problem.map.graph.walk_length(p).unwrap_or(f64::NAN),
                survival: eval.survival[i],
                snap: problem.snaps.get(i).copied(),
            })
            .collect();
        Report {
            k,
            n: problem.n(),
            survivability: eval.survive_k(k),
            confidence_interval: eval.confidence_interval,
            distribution: eval.distribution.clone(),
            paths,
            method: None,
            phases: None,
            optimal: false,
            upper_bound: None,
            exact: eval.evaluator.is_exact(),
            evaluator: eval.evaluator.name().into(),
        }
    }

    /// Pretty JSON with a trailing newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("reports serialise");
        s.push('\n');
        s
    }
}
