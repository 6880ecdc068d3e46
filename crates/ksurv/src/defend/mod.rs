//! The reverse problem: place defences (hazards) that minimise the best
//! `Survive_k` a team can reach.
//!
//! A problem file may carry a `"defence"` block: a budget `B`, candidate sites and one kind of
//! hazard (`p` and a lethality profile). The defender places at most `B` such hazards at sites;
//! the attacker knows the defence (where each hazard is and its `p`, not which are present) and
//! answers with its best plan. The defender minimises that answer. This is a Stackelberg game
//! whose inner problem (kSP) is already NP-hard, so the defence is found by search against an
//! attacker *oracle*, the planner itself:
//!
//! * **The attacker** (`oracle.rs`) is `ksurv plan` on the defended problem ([`defended`]: the
//!   original with one `hazards` model appended), with the given seed and options, so that its
//!   answer can be re-checked by anyone. Where the complete search (paper section V.A) applies
//!   it also certifies the answer: a proven optimum, or a proven upper bound.
//! * **Exact scoring** ([`Scorer`]): the survivor events of fixed attacker paths factor over
//!   independent traps and hazards, so a placement's exact `Survive_k` against known paths costs
//!   `O(|S| · L)` for a lattice of `L` survivor counts, without re-evaluating the map. Thousands
//!   of sites are scored against many responses for the price of one plan.
//! * **Search** (`search.rs`, run in order by `run.rs`): greedy placement that re-plans the
//!   attacker against the few best sites of each step, swaps, and a double oracle: keep every
//!   attacker response found so far, place against all of them (minimise the maximum of their
//!   exact `Survive_k`), ask the attacker for its best response to that placement, and repeat
//!   until the attacker finds nothing better than the responses kept. Tiny instances are
//!   solved by exhaustive search over placements, each against the complete search, which
//!   proves the optimum. The defence is never worse, by the responses kept, than a baseline:
//!   the baselines' placements compete with the search's. A placement whose every hazard meets
//!   every route with lethality 1 (about a start or a goal, on a corridor) is proven optimal:
//!   against it the attacker keeps `(1 − p)^B` times its undefended optimum, the least any
//!   placement allows, as with probability `(1 − p)^B` no hazard is present; it wins ties.
//! * **Baselines** (`baselines.rs`), judged by the same attacker: random placements, sites
//!   spread along the undefended shortest route, and the undefended plan's most used vertices.
//!
//! Progress goes to a [`Progress`] sink with the stages read as: `generation`, the undefended
//! plan and the baselines; `selection`, the greedy placement; `improvement`, swaps and the
//! double oracle; `search`, exhaustive search and the attacker's certification. `best` is the
//! defence's value so far; a `false` answer stops the search with the best defence so far.

mod baselines;
mod build;
mod oracle;
mod parse;
mod report;
mod run;
mod score;
mod search;
#[cfg(test)]
mod tests;

pub use build::{candidate_sites, defended, defended_json, hazard_at, profile_json, site_notation};
pub use parse::{parse_defence, take_defence};
pub use report::{Baseline, Baselines, DefenceMethod, DefencePhase, DefenceReport};
pub use score::{Scorer, MAX_LATTICE};

use crate::graph::VertexId;
use crate::plan::heuristic::HeuristicOptions;
use crate::problem::Problem;
use crate::progress::Progress;
use crate::traps::hazard::Profile;
use crate::{Error, Result};
use std::time::Duration;

/// Where the defender may place hazards.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Sites {
    /// Every vertex that is no robot's start or goal.
    All,
    /// These vertices (distinct).
    List(Vec<VertexId>),
}

/// The hazard the defender places at each chosen site: present with probability `p`, with a
/// lethality profile (docs/FORMATS.md).
#[derive(Debug, Clone, PartialEq)]
pub struct DefenceHazard {
    /// Presence probability, in `[0, 1]`.
    pub p: f64,
    /// Lethality as a function of the closest approach.
    pub lethality: Profile,
}

/// A problem file's `defence` block.
#[derive(Debug, Clone, PartialEq)]
pub struct Defence {
    /// Most hazards placed (at least 1; more than the sites places one at every site).
    pub budget: usize,
    /// Candidate sites.
    pub sites: Sites,
    /// The hazard placed at each chosen site.
    pub hazard: DefenceHazard,
}

/// How the placement is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SearchMode {
    /// Greedy, swaps and the double oracle; then, on tiny instances (at most
    /// [`EXHAUSTIVE_MAX`] placements on a map of at most [`EXHAUSTIVE_VERTICES`] vertices), the
    /// exhaustive search that proves the optimum.
    #[default]
    Auto,
    /// Greedy with re-planning only.
    Greedy,
    /// Greedy, swaps and the double oracle, never exhaustive.
    DoubleOracle,
    /// Auto, with the exhaustive search forced whatever the instance's size (it still stops
    /// at the time limit).
    Exhaustive,
}

impl SearchMode {
    /// The mode's name in the output's `method` block.
    pub fn name(&self) -> &'static str {
        match self {
            SearchMode::Auto => "auto",
            SearchMode::Greedy => "greedy",
            SearchMode::DoubleOracle => "double-oracle",
            SearchMode::Exhaustive => "exhaustive",
        }
    }
}

/// Most placements the automatic mode searches exhaustively.
pub const EXHAUSTIVE_MAX: u64 = 2_000;
/// Largest map (in vertices) the automatic mode searches exhaustively.
pub const EXHAUSTIVE_VERTICES: usize = 64;
/// Largest map (in vertices) on which the attacker's plan is certified by the complete search
/// without a time limit or a node limit being asked for.
pub const CERTIFY_VERTICES: usize = 400;
/// The complete search's node limit per certification when none is given.
pub const DEFAULT_NODE_LIMIT: u64 = 200_000;

/// Options of [`defend`].
#[derive(Debug, Clone, PartialEq)]
pub struct DefendOptions {
    /// The attacker: `ksurv plan`'s options. Its seed also seeds the random baseline and the
    /// search's restarts. Its `time_limit`, if any, applies to the plans the output reports
    /// (the chosen defence's, the baselines', the undefended one); the search's own re-plans
    /// run without it.
    pub attacker: HeuristicOptions,
    /// The defender's anytime budget for the whole run, reported plans included (see
    /// [`defend`]).
    pub time_limit: Option<Duration>,
    /// The complete search's node limit for each certification; `None`:
    /// [`DEFAULT_NODE_LIMIT`], and certification only on maps of at most
    /// [`CERTIFY_VERTICES`] vertices or under a time limit.
    pub node_limit: Option<u64>,
    /// Sites re-planned against per greedy step (the best ones by exact score), at least 1.
    pub replan: usize,
    /// How the placement is searched.
    pub search: SearchMode,
    /// Random placements drawn for the random baseline (the best one is reported), at least 1.
    pub random_draws: usize,
}

impl Default for DefendOptions {
    fn default() -> Self {
        DefendOptions {
            attacker: HeuristicOptions::default(),
            time_limit: None,
            node_limit: None,
            replan: 4,
            search: SearchMode::Auto,
            random_draws: 3,
        }
    }
}

/// A defence and the attacker's answer to it.
#[derive(Debug, Clone)]
pub struct Defended {
    /// The chosen sites, ascending by vertex id (the order of the appended hazards).
    pub sites: Vec<VertexId>,
    /// The defended problem ([`defended`] of the chosen sites).
    pub problem: Problem,
    /// The attacker's paths against it.
    pub paths: Vec<Vec<VertexId>>,
    /// The attacker's paths on the problem without the defence (`undefended_survivability`).
    pub undefended: Vec<Vec<VertexId>>,
    /// The output object.
    pub report: DefenceReport,
}

/// Finds a placement of at most `defence.budget` hazards at the candidate sites that minimises
/// the attacker's best `Survive_k` (at `problem.k`), and reports it with the attacker's answer,
/// the undefended value and the baselines (module doc).
///
/// Under `opts.time_limit` the run is anytime and ends within the limit (up to the last
/// check of the clock): the undefended plans have a quarter of it; the search stops at a
/// deadline that keeps back the time of the plans still to report (at the longest plan time
/// seen) and of their certifications, but never more than 70% of what is left; then the
/// baselines' plans, the chosen defence's plan and the certifications share the rest, each in
/// proportion to what it is expected to take. A plan that its share cuts short is the
/// attacker's best plan so far, and its report says `stopped_early` (as `ksurv plan
/// --time-limit` reports one), so on a map where one plan takes a good part of the limit the
/// reported answers are weaker than the full attacker's.
///
/// Errors: as [`candidate_sites`] (no site), [`defended`] and the planners do; options out of
/// range (`replan` or `random_draws` 0, a budget of 0).
///
/// Complexity: a few dozen attacker plans (about `B · replan` for the greedy, one per double
/// oracle round, five for the baselines and the undefended problem) plus the exact scoring,
/// `O(|sites| · B² · R · L)` per swap round for `R` kept responses.
///
/// ```
/// use ksurv::defend::{defend, Defence, DefenceHazard, DefendOptions, Sites};
/// use ksurv::traps::hazard::Profile;
/// // Two corridors from 0 to 3; one hazard of p = 0.5 on either middle vertex.
/// let json = serde_json::json!({
///     "map": {"graph": {"vertices": [[0, 0], [1, 1], [1, -1], [2, 0]], "edges": [[0, 1], [1, 3], [0, 2], [2, 3]]}},
///     "traps": {"model": "fixed", "traps": []},
///     "robots": {"count": 1, "start": 0, "goal": 3},
///     "k": 1
/// });
/// let problem = ksurv::Problem::from_json(&json, std::path::Path::new("."), "doc")?;
/// let defence = Defence {
///     budget: 2,
///     sites: Sites::All,
///     hazard: DefenceHazard { p: 0.5, lethality: Profile::step(0.5) },
/// };
/// let out = defend(&problem, &defence, &DefendOptions::default(), &ksurv::progress::Silent)?;
/// assert_eq!(out.sites, vec![1, 2]);
/// assert!((out.report.attacker_survivability - 0.5).abs() < 1e-12);
/// assert!(out.report.optimal);
/// # Ok::<(), ksurv::Error>(())
/// ```
pub fn defend(
    problem: &Problem,
    defence: &Defence,
    opts: &DefendOptions,
    progress: &dyn Progress,
) -> Result<Defended> {
    if defence.budget == 0 {
        return Err(Error::input("<options>", "budget", "must be at least 1"));
    }
    for (name, v) in [("replan", opts.replan), ("random_draws", opts.random_draws)] {
        if v == 0 {
            return Err(Error::input("<options>", name, "must be at least 1"));
        }
    }
    opts.attacker.validate()?;
    let sites = candidate_sites(problem, &defence.sites)?;
    run::run(problem, defence, &sites, opts, progress)
}
