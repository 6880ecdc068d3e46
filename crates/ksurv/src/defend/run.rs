//! One run of [`defend`](super::defend): the undefended plan and the baselines (the first
//! attacker responses), the search phases under the time limit, then the reported plans,
//! certified by the complete search where it applies, and the output object.

use super::baselines;
use super::oracle::{Attacker, Certified, Plan, Tracker};
use super::report::{Baseline, Baselines, DefenceMethod, DefencePhase, DefenceReport};
use super::search::{binomial, Game, Tried, EPS};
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

    // The undefended problem and the baselines, whose answers are the first responses.
    let since = Instant::now();
    t.stage(Stage::Generation, None);
    let undefended = g.att.plan(&[], true)?;
    g.add(&undefended.paths)?;
    let search_plan = g.att.plan(&[], false)?;
    g.add(&search_plan.paths)?;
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
    let plan_baselines =
        |g: &mut Game, phases: &mut Vec<DefencePhase>, tried: &mut Tried| -> Result<()> {
            let since = Instant::now();
            t.stage(Stage::Generation, None);
            for (p, label) in listed.iter().zip(&labels) {
                let plan = g.att.plan(p, true)?;
                g.add(&plan.paths)?;
                tried.push(p.clone(), label);
            }
            phase(phases, "baselines", since, None);
            Ok(())
        };
    let mut tried = Tried::default();
    if opts.time_limit.is_none() {
        plan_baselines(&mut g, &mut phases, &mut tried)?;
    }

    // The search, within the time left after what the reported plans need: the chosen
    // defence's and the baselines', at the longest plan time seen (at first twice the
    // undefended plan's, as the hazards slow plans down), and the certifications' shares.
    g.plan_time = Duration::from_secs_f64(undefended.ms.max(search_plan.ms) / 1e3) * 2;
    if let Some(limit) = opts.time_limit {
        let shares = if certify.is_some() {
            FINAL_SHARE + 3.0 * BASELINE_SHARE
        } else {
            0.0
        };
        let plans = 1 + listed.len() as u32;
        g.end = Some((started + limit, plans, limit.mul_f64(shares)));
        g.refresh_deadline();
    }
    let since = Instant::now();
    let greedy = g.greedy(Vec::new(), opts.replan, t)?;
    g.respond(&greedy)?;
    tried.push(greedy.clone(), "greedy");
    t.best(g.best_of(&tried)?.1);
    phase(&mut phases, "greedy", since, Some(g.best_of(&tried)?.1));
    let mut rounds = 0;
    if opts.search != SearchMode::Greedy {
        let since = Instant::now();
        t.stage(Stage::Improvement, None);
        let mut s = greedy.clone();
        if g.swaps(&mut s, t)? {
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

    // The reported plans, certified where the complete search applies.
    t.deadline(None);
    if opts.time_limit.is_some() {
        plan_baselines(&mut g, &mut phases, &mut tried)?;
        if !proven {
            (best, best_value) = g.best_of(&tried)?;
        }
    }
    let since = Instant::now();
    t.stage(Stage::Search, None);
    let eo = |share: f64| {
        certify.map(|n| ExactOptions {
            node_limit: Some(n),
            time_limit: opts.time_limit.map(|l| l.mul_f64(share)),
        })
    };
    let fin = g.att.plan(&best, true)?;
    g.add(&fin.paths)?;
    let cert = g.att.certify(&best, &fin, eo(FINAL_SHARE).as_ref())?;
    g.add(&cert.paths)?;
    let judge = |g: &mut Game, p: &[usize], plan: &Plan| -> Result<(Certified, Baseline)> {
        let c = g.att.certify(p, plan, eo(BASELINE_SHARE).as_ref())?;
        let b = Baseline {
            sites: notation(problem, &g.att.vertices(p)),
            attacker_survivability: c.report.survivability,
            attacker_upper_bound: c.upper,
            draws: None,
        };
        Ok((c, b))
    };
    let mut draws = Vec::new();
    let mut pick: Option<(f64, Vec<usize>, std::rc::Rc<Plan>)> = None;
    for p in &base.random {
        let plan = g.att.plan(p, true)?;
        draws.push(plan.value);
        if pick.as_ref().is_none_or(|b| plan.value < b.0 - EPS) {
            pick = Some((plan.value, p.clone(), plan));
        }
    }
    let (_, rp, rplan) = pick.expect("at least one random draw");
    let (_, mut random) = judge(&mut g, &rp, &rplan)?;
    random.draws = Some(draws);
    let plan = g.att.plan(&base.shortest, true)?;
    let (_, shortest_path) = judge(&mut g, &base.shortest, &plan)?;
    let plan = g.att.plan(&base.routes, true)?;
    let (_, plan_routes) = judge(&mut g, &base.routes, &plan)?;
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
        report,
    })
}

fn notation(problem: &Problem, vertices: &[VertexId]) -> Vec<serde_json::Value> {
    vertices
        .iter()
        .map(|&v| site_notation(&problem.map, v))
        .collect()
}
