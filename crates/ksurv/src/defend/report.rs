//! The output object of a defence (`ksurv defend`): the chosen sites, the attacker's answer as
//! `ksurv plan` prints it, the undefended value, the baselines and how the search went.

use crate::report::Report;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A baseline placement and the attacker's answer to it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Baseline {
    /// The sites, in the map's notation, ascending by vertex id.
    pub sites: Vec<Value>,
    /// The attacker's `Survive_k` against them.
    pub attacker_survivability: f64,
    /// The complete search's proven bound on the attacker's optimum, or `null`.
    pub attacker_upper_bound: Option<f64>,
    /// Random baseline only: the attacker's value against each draw (the best draw, the one
    /// that leaves the attacker least, is reported above).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub draws: Option<Vec<f64>>,
    /// Did the time limit cut the attacker's plan against it short, or leave no time for one?
    /// `attacker_survivability` is then the most that any attacker response found during the
    /// run (the cut plan among them) reaches against the sites.
    pub stopped_early: bool,
}

/// The three baselines.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Baselines {
    /// Random placements (seeded).
    pub random: Baseline,
    /// Sites spread along the undefended shortest route.
    #[serde(rename = "shortest-path")]
    pub shortest_path: Baseline,
    /// Sites on the undefended plan's most used vertices.
    #[serde(rename = "plan-routes")]
    pub plan_routes: Baseline,
}

/// One phase of the run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DefencePhase {
    /// `undefended`, `baselines`, `greedy`, `swaps`, `double-oracle`, `exhaustive` or `final`.
    pub name: String,
    /// Wall-clock milliseconds.
    pub ms: f64,
    /// The best defence's value after the phase (the most the kept attacker responses reach
    /// against it), where there is one.
    pub attacker_survivability: Option<f64>,
}

/// How the defence was found. Fields are written in alphabetical order.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DefenceMethod {
    /// The `ksurv plan` flags that reproduce `attacker` on the defended problem.
    pub attacker_plan: String,
    /// The most any attacker response found during the search reaches against the chosen
    /// sites (at least `attacker_survivability` up to rounding, and more where an earlier
    /// response beats the reported plan).
    pub best_known_response: f64,
    /// `(1 − p)^B · undefended_survivability`: with probability `(1 − p)^B` no placed hazard
    /// is present, so the undefended plan keeps at least this against any placement, and no
    /// defence holds the attacker's optimum below it.
    pub floor: f64,
    /// Which search found the chosen sites: `greedy`, `swaps`, `double-oracle`,
    /// `exhaustive`, `blocking` (sites whose every hazard meets every route with lethality 1:
    /// proven optimal, they win ties), or a baseline's name where no search beat it.
    pub found_by: String,
    /// The complete search's node limit per certification, where it ran.
    pub node_limit: Option<u64>,
    /// `defence`.
    pub name: String,
    /// The phases, in order.
    pub phases: Vec<DefencePhase>,
    /// Attacker plans made.
    pub plans: usize,
    /// Sites re-planned against per greedy step.
    pub replan: usize,
    /// Distinct attacker responses kept.
    pub responses: usize,
    /// Double-oracle rounds.
    pub rounds: usize,
    /// The search mode asked for: `auto`, `greedy`, `double-oracle` or `exhaustive`.
    pub search: String,
    /// The attacker's seed (also the random baseline's).
    pub seed: u64,
    /// Did the time limit or a stop cut a phase short?
    pub stopped_early: bool,
    /// The defender's time limit in seconds, or `null`.
    pub time_limit: Option<f64>,
}

/// The output object of a defence.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DefenceReport {
    /// The budget `B` asked for.
    pub budget: usize,
    /// The chosen sites, in the map's notation, ascending by vertex id (the order of the
    /// hazards appended to the defended problem).
    pub sites: Vec<Value>,
    /// `ksurv plan`'s output on the defended problem (with the flags of
    /// `method.attacker_plan`).
    pub attacker: Report,
    /// `attacker.survivability`.
    pub attacker_survivability: f64,
    /// The complete search's proven bound on the attacker's optimum against the chosen sites
    /// (equal to `attacker_survivability` where it proved the optimum), or `null`.
    pub attacker_upper_bound: Option<f64>,
    /// The attacker's `Survive_k` on the problem without the defence.
    pub undefended_survivability: f64,
    /// The baselines, judged by the same attacker.
    pub baselines: Baselines,
    /// `true` only when both the placement and the attacker's answer are proven optimal (the
    /// exhaustive search over placements, each against the complete search).
    pub optimal: bool,
    /// How the defence was found.
    pub method: DefenceMethod,
}

impl DefenceReport {
    /// Pretty JSON with a trailing newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("reports serialise");
        s.push('\n');
        s
    }
}
