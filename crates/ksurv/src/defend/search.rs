//! The placement search: greedy with re-planning, swaps, the double oracle and, for tiny
//! instances, the exhaustive search; then the reported plans and the output object.
//!
//! The search keeps every attacker response found (a [`Scorer`] each) and judges a placement by
//! the most any of them reaches against it, exactly. That is a lower bound on the attacker's
//! best answer, and once the attacker has answered the placement itself it is the attacker's
//! answer or better. The final placement is the best of those the attacker has answered.

use super::baselines;
use super::oracle::{Attacker, Certified, Plan, Tracker};
use super::report::{Baseline, Baselines, DefenceMethod, DefencePhase, DefenceReport};
use super::score::Scorer;
use super::{site_notation, Defence, DefendOptions, Defended, SearchMode};
use super::{CERTIFY_VERTICES, DEFAULT_NODE_LIMIT, EXHAUSTIVE_MAX, EXHAUSTIVE_VERTICES};
use crate::eval::{evaluate, Method};
use crate::graph::VertexId;
use crate::plan::exact::{ExactOptions, MAX_SEARCH_PATHS};
use crate::problem::Problem;
use crate::progress::{Progress, Stage};
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::time::{Duration, Instant};

/// Most double-oracle rounds.
const MAX_ROUNDS: usize = 40;
/// Where a response's scorer declined, the sites scored per step (best by proxy).
const SHORTLIST: usize = 12;
/// Most placements the forced exhaustive search visits.
const FORCED_MAX: u64 = 1_000_000;
/// Shares of the time limit for the certification of the chosen defence and of each baseline.
const FINAL_SHARE: f64 = 0.1;
const BASELINE_SHARE: f64 = 0.025;
/// Values within this of each other are equal.
const EPS: f64 = 1e-12;

/// The search's state: the attacker and the responses kept.
struct Game<'a> {
    att: Attacker<'a>,
    pool: Vec<Scorer>,
    budget: usize,
    /// Values of declined scorers, by response and placement.
    direct: HashMap<(usize, Vec<usize>), f64>,
    rng: ChaCha8Rng,
}

impl Game<'_> {
    /// Keeps a response (once).
    fn add(&mut self, paths: &[Vec<VertexId>]) -> Result<()> {
        if !self.pool.iter().any(|s| s.paths == paths) {
            let a = &self.att;
            self.pool
                .push(Scorer::new(a.problem, paths, a.sites, a.hazard)?);
        }
        Ok(())
    }

    /// The attacker's (search) answer to a placement, kept; returns the placement's value.
    fn respond(&mut self, placement: &[usize]) -> Result<f64> {
        let plan = self.att.plan(placement, false)?;
        self.add(&plan.paths)?;
        self.objective(placement)
    }

    /// Response `r`'s exact `Survive_k` against a placement.
    fn value(&mut self, r: usize, placement: &[usize]) -> Result<f64> {
        if let Some(v) = self.pool[r].value(placement) {
            return Ok(v);
        }
        let mut key = placement.to_vec();
        key.sort_unstable();
        if let Some(&v) = self.direct.get(&(r, key.clone())) {
            return Ok(v);
        }
        let p = self.att.problem_for(&key)?;
        let ev = evaluate(
            &p.traps,
            &p.map.graph,
            &self.pool[r].paths,
            p.k,
            Method::Exact,
        )?;
        let v = ev.survive_k(p.k);
        self.direct.insert((r, key), v);
        Ok(v)
    }

    /// The most any kept response reaches against a placement.
    fn objective(&mut self, placement: &[usize]) -> Result<f64> {
        let mut best = 0.0f64;
        for r in 0..self.pool.len() {
            best = best.max(self.value(r, placement)?);
        }
        Ok(best)
    }

    /// [`Game::objective`] of `base` plus each candidate.
    fn scan(&mut self, base: &[usize], cand: &[usize]) -> Result<Vec<f64>> {
        let mut out = vec![0.0f64; cand.len()];
        for r in 0..self.pool.len() {
            if self.pool[r].exact() {
                let s = &self.pool[r];
                let partial = s.partial(base);
                for (o, &v) in out.iter_mut().zip(cand) {
                    *o = o.max(s.with_site(&partial, v));
                }
            } else {
                for (i, &v) in cand.iter().enumerate() {
                    let mut p = base.to_vec();
                    p.push(v);
                    out[i] = out[i].max(self.value(r, &p)?);
                }
            }
        }
        Ok(out)
    }

    /// The sites worth adding to a placement that holds `exclude`: those that reach a kept
    /// response (and one that reaches none, to fill the budget); where a scorer declined, the
    /// [`SHORTLIST`] best by proxy.
    fn candidates(&self, exclude: &[usize]) -> Vec<usize> {
        let n = self.att.sites.len();
        let mut used = vec![false; n];
        exclude.iter().for_each(|&s| used[s] = true);
        let free = (0..n).filter(|&s| !used[s]);
        if self.pool.iter().all(Scorer::exact) {
            let (reach, none): (Vec<usize>, Vec<usize>) =
                free.partition(|&s| self.pool.iter().any(|r| r.reaches(s)));
            return reach.into_iter().chain(none.first().copied()).collect();
        }
        let mut scored: Vec<(f64, usize)> = free
            .map(|s| (self.pool.iter().map(|r| r.proxy(s)).sum(), s))
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        scored.into_iter().take(SHORTLIST).map(|x| x.1).collect()
    }

    /// Fills `s` up to the budget, each step the site of least objective, re-planning the
    /// attacker against the `replan` best first.
    fn greedy(&mut self, mut s: Vec<usize>, replan: usize, t: &Tracker) -> Result<Vec<usize>> {
        while s.len() < self.budget {
            if replan > 0 {
                t.stage(Stage::Selection, Some(s.len() as f64 / self.budget as f64));
            }
            let cand = self.candidates(&s);
            let vals = self.scan(&s, &cand)?;
            let mut order: Vec<usize> = (0..cand.len()).collect();
            order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]).then(cand[a].cmp(&cand[b])));
            let top: Vec<usize> = order.iter().take(replan.max(1)).map(|&i| cand[i]).collect();
            if replan > 0 {
                for &v in &top {
                    if !t.go_on() {
                        break;
                    }
                    let mut next = s.clone();
                    next.push(v);
                    self.respond(&next)?;
                }
            }
            // With the responses just found.
            let mut best = (f64::INFINITY, top[0]);
            for &v in &top {
                let mut next = s.clone();
                next.push(v);
                let x = self.objective(&next)?;
                if x < best.0 - EPS {
                    best = (x, v);
                }
            }
            s.push(best.1);
        }
        Ok(s)
    }

    /// Best-improvement swaps (one site out, one in) on the objective, to a local minimum.
    /// Returns whether `s` changed.
    fn swaps(&mut self, s: &mut [usize], t: &Tracker) -> Result<bool> {
        let mut changed = false;
        for _ in 0..1000 {
            if !t.go_on() {
                break;
            }
            let cur = self.objective(s)?;
            let cand = self.candidates(s);
            let mut best: Option<(f64, usize, usize)> = None;
            for i in 0..s.len() {
                let rest: Vec<usize> = (0..s.len()).filter(|&j| j != i).map(|j| s[j]).collect();
                let vals = self.scan(&rest, &cand)?;
                for (j, &x) in vals.iter().enumerate() {
                    if x < cur - EPS && best.is_none_or(|b| x < b.0) {
                        best = Some((x, i, cand[j]));
                    }
                }
            }
            let Some((_, i, v)) = best else { break };
            s[i] = v;
            changed = true;
        }
        Ok(changed)
    }

    /// The double oracle (module doc); `tried` holds the placements the attacker answered.
    fn double_oracle(&mut self, tried: &mut Tried, t: &Tracker) -> Result<usize> {
        let mut rounds = 0;
        while rounds < MAX_ROUNDS {
            t.stage(Stage::Improvement, Some(rounds as f64 / MAX_ROUNDS as f64));
            if !t.go_on() {
                break;
            }
            rounds += 1;
            // Place against every kept response: from the best so far, from the greedy on the
            // objective, and from a random placement, each improved by swaps.
            let (incumbent, _) = self.best_of(tried)?;
            let n = self.att.sites.len();
            let random = rand::seq::index::sample(&mut self.rng, n, self.budget).into_vec();
            let fresh = self.greedy(Vec::new(), 0, t)?;
            let mut best: Option<(f64, Vec<usize>)> = None;
            for mut c in [incumbent, fresh, random] {
                self.swaps(&mut c, t)?;
                c.sort_unstable();
                let x = self.objective(&c)?;
                if best.as_ref().is_none_or(|b| x < b.0 - EPS) {
                    best = Some((x, c));
                }
            }
            let Some((before, c)) = best else { break };
            if self.att.planned(&c, false) {
                break; // the attacker's answer to it is kept: nothing new to learn
            }
            let after = self.respond(&c)?;
            tried.push(c, "double-oracle");
            t.best(self.best_of(tried)?.1);
            if after <= before + EPS {
                break; // the attacker found nothing better than the responses kept
            }
        }
        Ok(rounds)
    }

    /// The tried placement of least objective.
    fn best_of(&mut self, tried: &Tried) -> Result<(Vec<usize>, f64)> {
        let mut best: Option<(Vec<usize>, f64)> = None;
        for c in &tried.list {
            let x = self.objective(c)?;
            if best.as_ref().is_none_or(|b| x < b.1 - EPS) {
                best = Some((c.clone(), x));
            }
        }
        Ok(best.expect("the greedy placement is tried first"))
    }

    /// The kept response that reaches most against a placement.
    fn strongest(&mut self, placement: &[usize]) -> Result<Vec<Vec<VertexId>>> {
        let mut best = (f64::NEG_INFINITY, 0);
        for r in 0..self.pool.len() {
            let x = self.value(r, placement)?;
            if x > best.0 {
                best = (x, r);
            }
        }
        Ok(self.pool[best.1].paths.clone())
    }

    /// Every placement of `budget` sites against the complete search, best lower bound first,
    /// pruning those whose kept responses already reach the best proven value. Returns the best
    /// placement, its attacker optimum and whether every search proved its optimum; `None` where
    /// the complete search does not apply.
    fn exhaustive(
        &mut self,
        incumbent: &[usize],
        eo: &ExactOptions,
        t: &Tracker,
    ) -> Result<Option<(Vec<usize>, f64, bool)>> {
        let mut all = Vec::new();
        combinations(self.att.sites.len(), self.budget, &mut |c| {
            all.push(c.to_vec())
        });
        let mut lbs = Vec::with_capacity(all.len());
        for c in &all {
            lbs.push(self.objective(c)?);
        }
        let mut order: Vec<usize> = (0..all.len()).collect();
        order.sort_by(|&a, &b| lbs[a].total_cmp(&lbs[b]).then(a.cmp(&b)));
        let mut incumbent = incumbent.to_vec();
        incumbent.sort_unstable();
        let paths = self.strongest(&incumbent)?;
        let Some(out) = self.att.solve(&incumbent, &paths, eo)? else {
            return Ok(None);
        };
        self.add(&out.paths)?;
        let mut proven = out.optimal;
        let mut best = (incumbent, out.survivability);
        for (i, &a) in order.iter().enumerate() {
            t.stage(Stage::Search, Some(i as f64 / order.len() as f64));
            if lbs[a] >= best.1 - EPS {
                break; // sorted: every later placement is pruned too
            }
            if all[a] == best.0 || self.objective(&all[a])? >= best.1 - EPS {
                continue;
            }
            if !t.go_on() {
                proven = false;
                break;
            }
            let paths = self.strongest(&all[a])?;
            let Some(out) = self.att.solve(&all[a], &paths, eo)? else {
                return Ok(None);
            };
            self.add(&out.paths)?;
            proven &= out.optimal;
            if out.survivability < best.1 - EPS {
                best = (all[a].clone(), out.survivability);
            }
        }
        Ok(Some((best.0, best.1, proven)))
    }
}

/// The placements the attacker has answered, and which phase found each first.
#[derive(Default)]
struct Tried {
    list: Vec<Vec<usize>>,
    found_by: HashMap<Vec<usize>, &'static str>,
}

impl Tried {
    fn push(&mut self, mut c: Vec<usize>, by: &'static str) {
        c.sort_unstable();
        if !self.found_by.contains_key(&c) {
            self.found_by.insert(c.clone(), by);
            self.list.push(c);
        }
    }
}

/// Calls `f` with every `k`-subset of `0..n`, in lexicographic order.
fn combinations(n: usize, k: usize, f: &mut dyn FnMut(&[usize])) {
    let mut c: Vec<usize> = (0..k).collect();
    if k > n {
        return;
    }
    loop {
        f(&c);
        let Some(i) = (0..k).rev().find(|&i| c[i] < n - k + i) else {
            return;
        };
        c[i] += 1;
        for j in i + 1..k {
            c[j] = c[j - 1] + 1;
        }
    }
}

/// `C(n, k)`, saturating.
fn binomial(n: usize, k: usize) -> u64 {
    let mut r: u128 = 1;
    for i in 0..k.min(n - k.min(n)) {
        r = r * (n - i) as u128 / (i + 1) as u128;
        if r > u64::MAX as u128 {
            return u64::MAX;
        }
    }
    r as u64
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
    let since = Instant::now();
    let base = baselines::placements(
        problem,
        sites,
        budget,
        &undefended.paths,
        opts.attacker.seed,
        opts.random_draws,
    );
    let listed: Vec<&Vec<usize>> = base
        .random
        .iter()
        .chain([&base.shortest, &base.routes])
        .collect();
    for p in &listed {
        let plan = g.att.plan(p, true)?;
        g.add(&plan.paths)?;
    }
    phase(&mut phases, "baselines", since, None);

    // The search, within the time left after what the reported plans need.
    let plan_time = Duration::from_secs_f64(undefended.ms.max(search_plan.ms) / 1e3);
    if let Some(limit) = opts.time_limit {
        let shares = if certify.is_some() {
            FINAL_SHARE + 3.0 * BASELINE_SHARE
        } else {
            0.0
        };
        let reserve = plan_time * 2 + limit.mul_f64(shares);
        let end = started + limit;
        t.deadline(Some(
            end.checked_sub(reserve)
                .unwrap_or(started)
                .max(Instant::now()),
        ));
    }
    let mut tried = Tried::default();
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
        let eo = ExactOptions {
            node_limit: Some(opts.node_limit.unwrap_or(DEFAULT_NODE_LIMIT)),
            time_limit: t.remaining(),
        };
        // Its best starts at `best` and changes only for a strictly better placement.
        if let Some((c, v, pr)) = g.exhaustive(&best, &eo, t)? {
            tried.push(c.clone(), "exhaustive");
            best = c;
            best_value = v;
            proven = pr;
        }
        phase(&mut phases, "exhaustive", since, Some(best_value));
    }

    // The reported plans, certified where the complete search applies.
    let since = Instant::now();
    t.deadline(None);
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
