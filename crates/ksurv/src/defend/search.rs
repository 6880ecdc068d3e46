//! The placement search: greedy with re-planning, swaps, the double oracle and, for tiny
//! instances, the exhaustive search (run in order by `run.rs`).
//!
//! The search keeps every attacker response found (a [`Scorer`] each) and judges a placement by
//! the most any of them reaches against it, exactly. That is a lower bound on the attacker's
//! best answer, and once the attacker has answered the placement itself it is the attacker's
//! answer or better. The final placement is the best of those the attacker has answered.

use super::oracle::{Attacker, Tracker};
use super::score::Scorer;
use crate::eval::{evaluate, Method};
use crate::graph::VertexId;
use crate::plan::exact::ExactOptions;
use crate::progress::Stage;
use crate::Result;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::time::{Duration, Instant};

/// Most double-oracle rounds.
const MAX_ROUNDS: usize = 40;
/// Random starts of the swaps per double-oracle round.
const RESTARTS: usize = 3;
/// Up to this many placements, each double-oracle round minimises over all of them.
const INNER_ALL: u64 = 5_000;
/// Where a response's scorer declined, the sites scored per step (best by proxy).
const SHORTLIST: usize = 12;
/// Values within this of each other are equal.
pub(super) const EPS: f64 = 1e-12;

/// The search's state: the attacker and the responses kept.
pub(super) struct Game<'a> {
    pub att: Attacker<'a>,
    pub pool: Vec<Scorer>,
    pub budget: usize,
    /// Values of declined scorers, by response and placement.
    pub direct: HashMap<(usize, Vec<usize>), f64>,
    /// The complete search's node limit where it answers with the plans (tiny maps).
    pub exact_responses: Option<u64>,
    /// Under a time limit: when the search may run, and what it keeps back for the reported
    /// plans.
    pub end: Option<Window>,
    /// The first estimate of an attacker plan's time; the longest plan seen replaces it when
    /// longer.
    pub plan_time: Duration,
    pub rng: ChaCha8Rng,
}

/// The search's share of a time limit.
#[derive(Debug, Clone, Copy)]
pub(super) struct Window {
    /// When the search started.
    pub start: Instant,
    /// The end of the time limit.
    pub end: Instant,
    /// Attacker plans the output still needs after the search.
    pub plans: u32,
    /// Time the certifications after the search take.
    pub certify: Duration,
}

/// Most of the search's window kept back for the reported plans: the search always has the
/// rest, and the reported plans are cut to fit when they would take longer.
const MAX_RESERVE: f64 = 0.7;

impl Game<'_> {
    /// Keeps a response (once).
    pub(super) fn add(&mut self, paths: &[Vec<VertexId>]) -> Result<()> {
        if !self.pool.iter().any(|s| s.paths == paths) {
            let a = &self.att;
            self.pool
                .push(Scorer::new(a.problem, paths, a.sites, a.hazard)?);
        }
        Ok(())
    }

    /// The attacker's (search) answer to a placement, kept; returns the placement's value.
    ///
    /// On tiny maps (`exact_responses`) the complete search, seeded with the plan, answers
    /// too: its plan is the attacker's true best response where it proves the optimum.
    pub(super) fn respond(&mut self, placement: &[usize]) -> Result<f64> {
        let plan = self.att.plan(placement, false)?;
        self.refresh_deadline();
        self.add(&plan.paths)?;
        if let Some(n) = self.exact_responses {
            let eo = ExactOptions {
                node_limit: Some(n),
                time_limit: self.att.tracker.remaining(),
            };
            if let Some(out) = self.att.solve(placement, &plan.paths, &eo)? {
                self.add(&out.paths)?;
            }
        }
        self.objective(placement)
    }

    /// The time an attacker plan is expected to take: the longest seen, or the first estimate.
    pub(super) fn plan_estimate(&self) -> Duration {
        self.plan_time.max(self.att.longest)
    }

    /// Sets the search's deadline: the end of the time limit, less the time the reported plans
    /// will take at [`Game::plan_estimate`] and the certifications' time, but never less than
    /// `1 − MAX_RESERVE` of the search's window.
    pub(super) fn refresh_deadline(&self) {
        if let Some(w) = self.end {
            let window = w.end.saturating_duration_since(w.start);
            let reserve =
                (self.plan_estimate() * w.plans + w.certify).min(window.mul_f64(MAX_RESERVE));
            self.att.tracker.deadline(Some(w.end - reserve));
        }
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
    pub(super) fn objective(&mut self, placement: &[usize]) -> Result<f64> {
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

    /// The `budget` sites that hit the least-hit kept response hardest (most by
    /// [`Scorer::proxy`], then most over all responses): sites every route passes, such as
    /// those about a start or a goal or on a corridor, which single swaps away from a
    /// placement that several responses each evade in a different place do not reach.
    pub(super) fn common(&self) -> Vec<usize> {
        let mut scored: Vec<(f64, f64, usize)> = (0..self.att.sites.len())
            .map(|s| {
                let hits = self.pool.iter().map(|r| r.proxy(s));
                let least = hits.clone().fold(f64::INFINITY, f64::min);
                (least, hits.sum(), s)
            })
            .collect();
        scored.sort_by(|a, b| {
            b.0.total_cmp(&a.0)
                .then(b.1.total_cmp(&a.1))
                .then(a.2.cmp(&b.2))
        });
        let mut out: Vec<usize> = scored.iter().take(self.budget).map(|x| x.2).collect();
        out.sort_unstable();
        out
    }

    /// Does every hazard of the placement meet every robot's every route with lethality 1 (the
    /// vertices within its sure-kill distance separate the robot's start from its goal)? Then
    /// with probability `1 − (1 − p)^B` a hazard is present and no robot survives, so the
    /// attacker's optimum against it is `(1 − p)^B` times the undefended optimum: the least any
    /// placement of `B` hazards allows, as with probability `(1 − p)^B` none is present.
    ///
    /// Complexity: `O(B · pairs · (V + E))`.
    pub(super) fn blocks(&self, placement: &[usize]) -> bool {
        let problem = self.att.problem;
        let g = &problem.map.graph;
        let lethality = &self.att.hazard.lethality;
        let mut pairs: Vec<(VertexId, VertexId)> =
            problem.robots.iter().map(|r| (r.start, r.goal)).collect();
        pairs.sort_unstable();
        pairs.dedup();
        let mut seen = vec![false; g.num_vertices()];
        placement.len() == self.budget
            && placement.iter().all(|&s| {
                let c = g.coord(self.att.sites[s]);
                let sure = |v: VertexId| {
                    let p = g.coord(v);
                    lethality.lethality((p[0] - c[0]).hypot(p[1] - c[1])) >= 1.0
                };
                pairs.iter().all(|&(a, b)| {
                    if sure(a) || sure(b) {
                        return true;
                    }
                    seen.iter_mut().for_each(|x| *x = false);
                    seen[a as usize] = true;
                    let mut stack = vec![a];
                    while let Some(v) = stack.pop() {
                        if v == b {
                            return false;
                        }
                        for &w in g.neighbors(v) {
                            if !seen[w as usize] && !sure(w) {
                                seen[w as usize] = true;
                                stack.push(w);
                            }
                        }
                    }
                    true
                })
            })
    }

    /// Fills `s` up to the budget, each step the site of least objective, re-planning the
    /// attacker against the `replan` best first.
    pub(super) fn greedy(
        &mut self,
        mut s: Vec<usize>,
        replan: usize,
        t: &Tracker,
    ) -> Result<Vec<usize>> {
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
    pub(super) fn swaps(&mut self, s: &mut [usize], t: &Tracker) -> Result<bool> {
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
    pub(super) fn double_oracle(&mut self, tried: &mut Tried, t: &Tracker) -> Result<usize> {
        let mut rounds = 0;
        while rounds < MAX_ROUNDS {
            t.stage(Stage::Improvement, Some(rounds as f64 / MAX_ROUNDS as f64));
            if !t.go_on() {
                break;
            }
            rounds += 1;
            // Place against every kept response: over every placement where they are few,
            // else from the best so far, from the greedy on the objective, from the sites
            // that hit every response ([`Game::common`]) and from random placements, each
            // improved by swaps.
            let (incumbent, _) = self.best_of(tried)?;
            let n = self.att.sites.len();
            let mut best: Option<(f64, Vec<usize>)> = None;
            if binomial(n, self.budget) <= INNER_ALL {
                let mut all = Vec::new();
                combinations(n, self.budget, &mut |c| all.push(c.to_vec()));
                for c in all {
                    let x = self.objective(&c)?;
                    if best.as_ref().is_none_or(|b| x < b.0 - EPS) {
                        best = Some((x, c));
                    }
                }
            } else {
                let mut starts = vec![incumbent, self.greedy(Vec::new(), 0, t)?, self.common()];
                for _ in 0..RESTARTS {
                    starts.push(rand::seq::index::sample(&mut self.rng, n, self.budget).into_vec());
                }
                for mut c in starts {
                    self.swaps(&mut c, t)?;
                    c.sort_unstable();
                    let x = self.objective(&c)?;
                    if best.as_ref().is_none_or(|b| x < b.0 - EPS) {
                        best = Some((x, c));
                    }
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

    /// The tried placement of least objective; on a tie, one that [`Game::blocks`] every
    /// route, as it is proven optimal.
    pub(super) fn best_of(&mut self, tried: &Tried) -> Result<(Vec<usize>, f64)> {
        let mut best: Option<(Vec<usize>, f64)> = None;
        for c in &tried.list {
            let x = self.objective(c)?;
            let blocking = tried.blocking.as_ref() == Some(c);
            if best
                .as_ref()
                .is_none_or(|b| x < b.1 - EPS || (blocking && x <= b.1 + EPS))
            {
                best = Some((c.clone(), x));
            }
        }
        Ok(best.expect("a placement is tried before the first call"))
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

    /// Every placement of `budget` sites against the complete search (`node_limit` nodes each,
    /// within the time left), best lower bound first, pruning those whose kept responses
    /// already reach the best proven value; it stops once its searches have used `max_nodes`.
    /// Returns the best placement, its attacker optimum and whether every search proved its
    /// optimum; `None` where the complete search does not apply.
    pub(super) fn exhaustive(
        &mut self,
        incumbent: &[usize],
        node_limit: u64,
        max_nodes: Option<u64>,
        t: &Tracker,
    ) -> Result<Option<(Vec<usize>, f64, bool)>> {
        let eo = |t: &Tracker| ExactOptions {
            node_limit: Some(node_limit),
            time_limit: t.remaining(),
        };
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
        let Some(out) = self.att.solve(&incumbent, &paths, &eo(t))? else {
            return Ok(None);
        };
        self.add(&out.paths)?;
        let mut proven = out.optimal;
        let mut nodes = out.nodes;
        let mut best = (incumbent, out.survivability);
        for (i, &a) in order.iter().enumerate() {
            t.stage(Stage::Search, Some(i as f64 / order.len() as f64));
            if lbs[a] >= best.1 - EPS {
                break; // sorted: every later placement is pruned too
            }
            if all[a] == best.0 || self.objective(&all[a])? >= best.1 - EPS {
                continue;
            }
            if !t.go_on() || max_nodes.is_some_and(|m| nodes > m) {
                proven = false;
                break;
            }
            let paths = self.strongest(&all[a])?;
            let Some(out) = self.att.solve(&all[a], &paths, &eo(t))? else {
                return Ok(None);
            };
            self.add(&out.paths)?;
            proven &= out.optimal;
            nodes += out.nodes;
            if out.survivability < best.1 - EPS {
                best = (all[a].clone(), out.survivability);
            }
        }
        Ok(Some((best.0, best.1, proven)))
    }
}

/// The placements the attacker has answered, and which phase found each first.
#[derive(Default)]
pub(super) struct Tried {
    pub list: Vec<Vec<usize>>,
    pub found_by: HashMap<Vec<usize>, &'static str>,
    /// A tried placement that blocks every route ([`Game::blocks`]), sorted.
    pub blocking: Option<Vec<usize>>,
}

impl Tried {
    pub(super) fn push(&mut self, mut c: Vec<usize>, by: &'static str) {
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
pub(super) fn binomial(n: usize, k: usize) -> u64 {
    let mut r: u128 = 1;
    for i in 0..k.min(n - k.min(n)) {
        r = r * (n - i) as u128 / (i + 1) as u128;
        if r > u64::MAX as u128 {
            return u64::MAX;
        }
    }
    r as u64
}
