//! The plan / evaluation output object of SPEC section 3.
//!
//! Field order follows the SPEC. Every number in it is derived from the paths, except the
//! phases' `ms`, which are wall-clock timings and the only part that differs between runs.

use crate::eval::Evaluation;
use crate::graph::VertexId;
use crate::problem::{Problem, Snap};
use serde::Serialize;

/// One path of a report.
#[derive(Debug, Clone, Serialize, PartialEq)]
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

/// One phase of a planner run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Phase {
    /// `generation`, `selection`, `replacement`, `improvement`, or `search`.
    pub name: String,
    /// Wall-clock milliseconds.
    pub ms: f64,
    /// `Survive_k` at the end of the phase (`null` when there is no n-set yet).
    pub survivability: Option<f64>,
}

/// The output object of `plan` and `eval`.
#[derive(Debug, Clone, Serialize, PartialEq)]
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
    /// Planner settings (plan only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<serde_json::Value>,
    /// Planner phases (plan only).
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
    /// The evaluator that produced them: `subset-transform`, `window-sweep`,
    /// `inclusion-exclusion` or `monte-carlo`.
    pub evaluator: &'static str,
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
            evaluator: eval.evaluator.name(),
        }
    }

    /// Pretty JSON with a trailing newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("reports serialise");
        s.push('\n');
        s
    }
}
