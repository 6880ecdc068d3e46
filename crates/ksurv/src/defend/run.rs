//! One run of [`defend`](super::defend): the undefended plan and the baselines (the first
//! attacker responses), the search phases under the time limit, then the reported plans,
//! certified by the complete search where it applies, and the output object.

use super::baselines;
use super::oracle::{Attacker, Plan, Tracker};
use super::report::{Baseline, Baselines, DefenceMethod, DefencePhase, DefenceReport};
use super::search::{binomial, Game, Tried, Window, EPS};
use super::{site_notation, Defence, DefendOptions, Defended, SearchMode};
use super::{CERTIFY_VERTICES, DEFAULT_NODE_LIMIT, EXHAUSTIVE_MAX, EXHAUSTIVE_VERTICES};
use crate::graph::VertexId;
use crate::plan::exact::{ExactOptions, MAX_SEARCH_PATHS};
use crate::problem::Problem;
use crate::progress::{Progress, Stage};
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::time::{Duration, Instant};

/// Most search nodes the automatic mode's exhaustive search spends, all searches together.
const EXHAUSTIVE_NODES: u64 = 5_000_000;
/// Most placements the forced exhaustive search visits.
const FORCED_MAX: u64 = 1_000_000;
/// Shares of the time limit for the certification of the chosen defence and of each baseline.
const FINAL_SHARE: f64 = 0.1;
const BASELINE_SHARE: f64 = 0.025;
/// Under a time limit, a certification with less time than this is not started.
const MIN_CERTIFY: Duration = Duration::from_millis(20);
/// The undefended plans' share of the time limit.
const UNDEFENDED_SHARE: f64 = 0.25;

/// The reported plans and certifications after the search, each given its share of the time
/// left (in proportion to its weight among those still to come) as the tracker's deadline.
struct Schedule {
    end: Option<Instant>,
    /// The weights of the steps to come, in order (expected seconds).
    weights: Vec<Duration>,
}

impl Schedule {
    /// Starts the next step: sets its deadline and returns its time (`None`: no time limit).
    fn next(&mut self, t: &Tracker) -> Option<Duration> {
        let end = self.end?;
        let total: Duration = self.weights.iter().sum();
        let w = if self.weights.is_empty() {
            Duration::ZERO
        } else {
            self.weights.remove(0)
        };
        let left = end.saturating_duration_since(Instant::now());
        let slot = if total.is_zero() {
            left
        } else {
            left.mul_f64(w.as_secs_f64() / total.as_secs_f64())
        };
        t.deadline(Some(Instant::now() + slot));
        Some(slot)
    }
}

/// A plan's weight: the expected plan time, or nothing for a plan already made.
fn weight(costs: bool, estimate: Duration) -> Duration {
    if costs {
        estimate
    } else {
        Duration::ZERO
    }
}

fn phase(phases: &mut Vec<DefencePhase>, name: &str, since: Instant, value: Option<f64>) {
    phases.push(DefencePhase {
        name: name.into(),
        ms: (since.elapsed().as_secs_f64() * 1e6).round() / 1e3,
        attacker_survivability: value,
    });
}

/// The whole run of [`super::defend`], with the sites already resolved.
pub(super) fn run(
    problem: &Problem,
    defence: &Defence,
    sites: &[VertexId],
    opts: &DefendOptions,
    progress: &dyn Progress,
) -> Result<Defended> {
    let started = Instant::now();
    let tracker = Tracker::new(progress, problem.n());
    let t = &tracker;
    let budget = defence.budget.min(sites.len());
    let nv = problem.map.graph.num_vertices();
    let count = binomial(sites.len(), budget);
    let exhaustive = match opts.search {
        SearchMode::Exhaustive if count > FORCED_MAX => {
            return Err(Error::Limit(format!(
            "the exhaustive search would visit {count} placements, over the limit of {FORCED_MAX}"
        )))
        }
        SearchMode::Exhaustive => true,
        SearchMode::Auto => {
            count <= EXHAUSTIVE_MAX && nv <= EXHAUSTIVE_VERTICES && problem.n() <= MAX_SEARCH_PATHS
        }
        _ => false,
    };
    let certify = (problem.n() <= MAX_SEARCH_PATHS
        && (opts.node_limit.is_some() || opts.time_limit.is_some() || nv <= CERTIFY_VERTICES))
        .then(|| opts.node_limit.unwrap_or(DEFAULT_NODE_LIMIT));
    let att = Attacker::new(problem, sites, &defence.hazard, opts.attacker, t);
    let mut g = Game {
        att,
        pool: Vec::new(),
        budget,
        direct: HashMap::new(),
        exact_responses: certify.filter(|_| nv <= EXHAUSTIVE_VERTICES),
        end: None,
        plan_time: Duration::ZERO,
        rng: ChaCha8Rng::seed_from_u64(opts.attacker.seed.wrapping_add(0x5eed)),
    };
    let mut phases = Vec::new();
    let limit = opts.time_limit;
    let end = limit.map(|l| started + l);

    // The undefended problem and the baselines, whose answers are the first responses. Under
    // a time limit the undefended plans have a share of it.
    let since = Instant::now();
    t.stage(Stage::Generation, None);
    t.deadline(limit.map(|l| started + l.mul_f64(UNDEFENDED_SHARE)));
    let undefended = g.att.plan(&[], true)?;
    g.add(&undefended.paths)?;
    let search_plan = g.att.plan(&[], false)?;
    g.add(&search_plan.paths)?;
    t.deadline(None);
    phase(&mut phases, "undefended", since, Some(undefended.value));
    let base = baselines::placements(
        problem,
        sites,
        budget,
        &undefended.paths,
        opts.attacker.seed,
        opts.random_draws,
    );
    let listed: Vec<Vec<usize>> = base
        .random
        .iter()
        .chain([&base.shortest, &base.routes])
        .cloned()
        .collect();
    let labels: Vec<&'static str> = base
        .random
        .iter()
        .map(|_| "random")
        .chain(["shortest-path", "plan-routes"])
        .collect();
    // Their answers are responses for the search, and they are placements the attacker has
    // answered: the defence is the best of the search's and theirs. Under a time limit they
    // come after the search, with the time kept back for them.
    let least_plan = Duration::from_secs_f64(undefended.ms / 1e3);
    let certify_time = |share: f64| match (certify, limit) {
        (Some(_), Some(l)) => l.mul_f64(share),
        _ => Duration::ZERO,
    };
    let mut sched = Schedule {
        end,
        weights: Vec::new(),
    };
    let plan_baselines = |g: &mut Game,
                          phases: &mut Vec<DefencePhase>,
                          tried: &mut Tried,
                          sched: &mut Schedule|
     -> Result<Vec<Option<std::rc::Rc<Plan>>>> {
        let since = Instant::now();
        t.stage(Stage::Generation, None);
        let mut plans = Vec::with_capacity(listed.len());
        for (p, label) in listed.iter().zip(&labels) {
            // A share shorter than the undefended plan took cannot hold a plan: none is made.
            let slot = sched.next(t);
            if slot.is_some_and(|s| s < least_plan) && !g.att.planned(p, true) {
                plans.push(None);
                continue;
            }
            let plan = g.att.plan(p, true)?;
            g.add(&plan.paths)?;
            tried.push(p.clone(), label);
            plans.push(Some(plan));
        }
        phase(phases, "baselines", since, None);
        Ok(plans)
    };
    let mut tried = Tried::default();
    let mut base_plans = Vec::new();
    if limit.is_none() {
        base_plans = plan_baselines(&mut g, &mut phases, &mut tried, &mut sched)?;
    }

    // The search, within the time left after what the reported plans need: the chosen
    // defence's and the baselines', at the expected plan time (at first three times the
    // undefended plan's: the hazards' evaluation is slower), and the certifications'.
    g.plan_time = Duration::from_secs_f64(undefended.ms.max(search_plan.ms) / 1e3) * 3;
    let certs = certify_time(FINAL_SHARE) + certify_time(BASELINE_SHARE) * 3;
    if let Some(end) = end {
        g.end = Some(Window {
            start: Instant::now().min(end),
            end,
            plans: 1 + listed.len() as u32,
            certify: certs,
        });
        g.refresh_deadline();
    }
    let since = Instant::now();
    let greedy = g.greedy(Vec::new(), opts.replan, t)?;
    if t.go_on() {
        g.respond(&greedy)?;
    }
    tried.push(greedy.clone(), "greedy");
    t.best(g.best_of(&tried)?.1);
    phase(&mut phases, "greedy", since, Some(g.best_of(&tried)?.1));
    let mut rounds = 0;
    if opts.search != SearchMode::Greedy {
        let since = Instant::now();
        t.stage(Stage::Improvement, None);
        let mut s = greedy.clone();
        if g.swaps(&mut s, t)? && t.go_on() {
            g.respond(&s)?;
            tried.push(s, "swaps");
        }
        phase(&mut phases, "swaps", since, Some(g.best_of(&tried)?.1));
        let since = Instant::now();
        rounds = g.double_oracle(&mut tried, t)?;
        phase(
            &mut phases,
            "double-oracle",
            since,
            Some(g.best_of(&tried)?.1),
        );
    }
    // The sites that hit every response, where each of their hazards blocks every route: the
    // placement is then proven optimal (`Game::blocks`), and it wins ties.
    let common = g.common();
    if g.blocks(&common) {
        let mut c = common;
        c.sort_unstable();
        tried.push(c.clone(), "blocking");
        tried.blocking = Some(c);
    }
    let (mut best, mut best_value) = g.best_of(&tried)?;
    let mut proven = false;
    if exhaustive {
        let since = Instant::now();
        // Its best starts at `best` and changes only for a strictly better placement. The
        // automatic mode stops it after EXHAUSTIVE_NODES nodes in all.
        let node_limit = opts.node_limit.unwrap_or(DEFAULT_NODE_LIMIT);
        let max_nodes = (opts.search == SearchMode::Auto).then_some(EXHAUSTIVE_NODES);
        if let Some((c, v, pr)) = g.exhaustive(&best, node_limit, max_nodes, t)? {
            tried.push(c.clone(), "exhaustive");
            best = c;
            best_value = v;
            proven = pr;
        }
        phase(&mut phases, "exhaustive", since, Some(best_value));
    }

    // The reported plans, certified where the complete search applies. Under a time limit
    // each has its share of what is left, in proportion to what it is expected to take.
    t.deadline(None);
    let estimate = g.plan_estimate();
    if limit.is_some() {
        sched.weights = listed
            .iter()
            .map(|p| weight(!g.att.planned(p, true), estimate))
            .collect();
        base_plans = plan_baselines(&mut g, &mut phases, &mut tried, &mut sched)?;
        if !proven {
            (best, best_value) = g.best_of(&tried)?;
        }
    }
    let since = Instant::now();
    t.stage(Stage::Search, None);
    // Under a time limit, a certification with too little time is not started.
    let eo = |slot: Option<Duration>| {
        certify
            .filter(|_| slot.is_none_or(|s| s >= MIN_CERTIFY))
            .map(|n| ExactOptions {
                node_limit: Some(n),
                time_limit: slot,
            })
    };
    let listed_plan = listed
        .iter()
        .position(|p| *p == best)
        .and_then(|i| base_plans[i].clone());
    let final_cost = listed_plan.is_none() && !g.att.planned(&best, true);
    // The defence's own plan weighs double: it is the one the output is about.
    sched.weights = vec![
        weight(final_cost, estimate) * 2,
        certify_time(FINAL_SHARE),
        certify_time(BASELINE_SHARE),
        certify_time(BASELINE_SHARE),
        certify_time(BASELINE_SHARE),
    ];
    sched.next(t);
    let fin = match listed_plan {
        Some(p) => p,
        None => g.att.plan(&best, true)?,
    };
    g.add(&fin.paths)?;
    let slot = sched.next(t);
    let cert = g.att.certify(&best, &fin, eo(slot).as_ref())?;
    g.add(&cert.paths)?;
    // A baseline whose plan the time limit cut short, or left no time for, is judged by the
    // strongest attacker response found (its own cut plan among them).
    let mut judge = |g: &mut Game, p: &[usize], plan: Option<&Plan>| -> Result<Baseline> {
        let slot = sched.next(t);
        let sites = notation(problem, &g.att.vertices(p));
        let Some(plan) = plan else {
            return Ok(Baseline {
                sites,
                attacker_survivability: g.objective(p)?,
                attacker_upper_bound: None,
                draws: None,
                stopped_early: true,
            });
        };
        let c = g.att.certify(p, plan, eo(slot).as_ref())?;
        let known = if plan.cut { g.objective(p)? } else { 0.0 };
        Ok(Baseline {
            sites,
            attacker_survivability: c.report.survivability.max(known),
            attacker_upper_bound: c.upper,
            draws: None,
            stopped_early: plan.cut,
        })
    };
    let value = |g: &mut Game, i: usize| -> Result<f64> {
        match &base_plans[i] {
            Some(p) if !p.cut => Ok(p.value),
            _ => g.objective(&listed[i]),
        }
    };
    let nr = base.random.len();
    let mut draws = Vec::new();
    let mut pick: Option<(f64, usize)> = None;
    for i in 0..nr {
        let v = value(&mut g, i)?;
        draws.push(v);
        if pick.is_none_or(|b| v < b.0 - EPS) {
            pick = Some((v, i));
        }
    }
    let (_, ri) = pick.expect("at least one random draw");
    let mut random = judge(&mut g, &base.random[ri], base_plans[ri].as_deref())?;
    random.draws = Some(draws);
    let shortest_path = judge(&mut g, &base.shortest, base_plans[nr].as_deref())?;
    let plan_routes = judge(&mut g, &base.routes, base_plans[nr + 1].as_deref())?;
    t.deadline(None);
    let best_known = g.objective(&best)?;
    phase(&mut phases, "final", since, Some(cert.report.survivability));

    let vertices = g.att.vertices(&best);
    let attacker_value = cert.report.survivability;
    let optimal =
        proven && cert.optimal && (attacker_value - best_value).abs() <= 1e-9 && t.cuts() == 0;
    let report = DefenceReport {
        budget: defence.budget,
        sites: notation(problem, &vertices),
        attacker_survivability: attacker_value,
        attacker_upper_bound: cert.upper,
        undefended_survivability: undefended.value,
        baselines: Baselines {
            random,
            shortest_path,
            plan_routes,
        },
        optimal,
        method: DefenceMethod {
            attacker_plan: cert.flags.clone(),
            best_known_response: best_known.max(attacker_value),
            floor: (1.0 - defence.hazard.p).powi(budget as i32) * undefended.value,
            found_by: tried
                .found_by
                .get(&best)
                .copied()
                .unwrap_or("greedy")
                .into(),
            node_limit: certify,
            name: "defence".into(),
            phases,
            plans: g.att.plans,
            replan: opts.replan,
            responses: g.pool.len(),
            rounds,
            search: opts.search.name().into(),
            seed: opts.attacker.seed,
            stopped_early: t.cuts() > 0,
            time_limit: opts.time_limit.map(|l| l.as_secs_f64()),
        },
        attacker: cert.report,
    };
    Ok(Defended {
        problem: g.att.problem_for(&best)?,
        sites: vertices,
        paths: cert.paths,
        undefended: undefended.paths.clone(),
        report,
    })
}

fn notation(problem: &Problem, vertices: &[VertexId]) -> Vec<serde_json::Value> {
    vertices
        .iter()
        .map(|&v| site_notation(&problem.map, v))
        .collect()
}
