//! Exact scoring of placements against fixed attacker paths, without re-evaluating the map.
//!
//! Fix the attacker's paths and group its robots by route (identical vertex sets), route `c`
//! carrying `w_c` robots. For a set `U` of robots let `F(U) = Pr(every robot of U survives)`.
//! Möbius inversion over the survivor set gives
//!
//! `Survive_k = Σ_U F(U) · c(|U|)`, with `c(u) = Σ_{t=k}^{u} C(u, t) (−1)^{u−t} = (−1)^{u−k} C(u−1, k−1)`
//! for `u ≥ k` and `0` below.
//!
//! `F(U)` depends only on how many robots of each route `U` holds (robots of a route are
//! exchangeable), a point `u` of the lattice `∏ [0, w_c]`, and placed hazards are independent
//! of each other and of the problem's own traps, so
//!
//! `F_S(u) = F_0(u) · ∏_{s ∈ S} (1 − p + p ∏_c (1 − ℓ_{s,c})^{u_c})`,
//!
//! with `ℓ_{s,c}` the lethality of a hazard at site `s` at route `c`'s closest approach
//! (docs/FORMATS.md) and `F_0` the problem's own traps ([`Model::all_survive`] of the routes' forbidden
//! sets). The coefficient of a point is `∏_c C(w_c, u_c) · c(|u|)`. When every hazard and trap
//! is hard (the problem has no soft hazard and the placed one is a `step` of peak 1) the robots
//! of a route share their fate and the lattice shrinks to the `2^m` sets of routes, with the
//! Möbius transform of `[robots on R ≥ k]` as coefficients.
//!
//! So a placement's exact `Survive_k` against the paths costs `O(|S| · L)` for `L` lattice
//! points, after an `O(L)` evaluation of `F_0` per response. The sums alternate in sign; the
//! scorer checks its empty placement against the exact evaluator and declines (returns `None`
//! from [`Scorer::value`]) when they differ by more than `1e-9`, or when the lattice has more
//! than [`MAX_LATTICE`] points (or, off the hard case, the team more than 64 robots).
//!
//! [`Model::all_survive`]: crate::traps::Model::all_survive

use super::DefenceHazard;
use crate::eval::{self, Method};
use crate::graph::VertexId;
use crate::problem::Problem;
use crate::traps::disc::SpatialHash;
use crate::traps::Forbid;
use crate::Result;
use std::collections::HashMap;
use std::sync::Arc;

/// Most lattice points a [`Scorer`] holds.
pub const MAX_LATTICE: usize = 1 << 12;

/// Most entries of the per-site factor tables (beyond, factors are computed as needed).
const MAX_TABLE: usize = 1 << 22;

/// Exact `Survive_k` of fixed paths under any placement of one kind of hazard at candidate
/// sites (module doc).
#[derive(Debug, Clone)]
pub struct Scorer {
    /// The paths scored.
    pub paths: Vec<Vec<VertexId>>,
    /// Robots per distinct route.
    pub weights: Vec<usize>,
    /// `Survive_k` of the paths under the problem's own traps (exact evaluator).
    pub undefended: f64,
    p: f64,
    /// Per lattice point (those of non-zero coefficient): robots alive per route.
    counts: Vec<u16>,
    /// Per lattice point: `F_0(u) · coefficient(u)`; empty when the scorer declined.
    base: Vec<f64>,
    /// Per site: `1 − ℓ` per route, or `None` when the site reaches no route.
    escape: Vec<Option<Box<[f64]>>>,
    /// Per site: its factor at each lattice point (when the tables fit).
    table: Vec<Option<Box<[f64]>>>,
}

impl Scorer {
    /// Prepares the scoring of `paths` (one per robot of `problem`, valid) against hazards of
    /// kind `hazard` at `sites`.
    ///
    /// Errors as [`eval::evaluate`] does.
    ///
    /// Complexity: `O(Σ |P_c| · h)` for the lethalities (`h` sites within the profile's reach of
    /// a vertex) plus `L` evaluations of `F_0`.
    pub fn new(
        problem: &Problem,
        paths: &[Vec<VertexId>],
        sites: &[VertexId],
        hazard: &DefenceHazard,
    ) -> Result<Scorer> {
        let graph = &problem.map.graph;
        let k = problem.k;
        // Distinct routes by vertex set.
        let mut index: HashMap<Vec<VertexId>, usize> = HashMap::new();
        let mut routes: Vec<Vec<VertexId>> = Vec::new();
        let mut weights: Vec<usize> = Vec::new();
        for p in paths {
            let mut key = p.clone();
            key.sort_unstable();
            key.dedup();
            let c = *index.entry(key).or_insert_with(|| {
                routes.push(p.clone());
                weights.push(0);
                routes.len() - 1
            });
            weights[c] += 1;
        }
        let m = routes.len();
        let escape = lethalities(problem, &routes, sites, hazard);
        let undefended = eval::evaluate(&problem.traps, graph, paths, k, Method::Exact)?;
        let exact = undefended.evaluator.is_exact();
        let undefended = undefended.survive_k(k);
        let mut s = Scorer {
            paths: paths.to_vec(),
            weights: weights.clone(),
            undefended,
            p: hazard.p,
            counts: Vec::new(),
            base: Vec::new(),
            escape,
            table: Vec::new(),
        };
        let soft_traps = problem
            .traps
            .composite()
            .is_some_and(|c| !c.field.is_empty());
        let hard = hazard.lethality.is_hard() && !soft_traps;
        let Some(points) = lattice(&weights, k, hard) else {
            return Ok(s);
        };
        if !exact {
            return Ok(s);
        }
        let forbids: Vec<Arc<Forbid>> = eval::forbids(&problem.traps, graph, &routes);
        let model = problem.traps.model();
        let mut sets: Vec<&Forbid> = Vec::new();
        for (u, coef) in points {
            sets.clear();
            for c in 0..m {
                for _ in 0..u[c] {
                    sets.push(&forbids[c]);
                }
            }
            s.base.push(model.all_survive(&sets) * coef);
            s.counts.extend(u.iter().map(|&x| x as u16));
        }
        let check: f64 = s.base.iter().sum();
        if (check - undefended).abs() > 1e-9 {
            s.base.clear();
            s.counts.clear();
            return Ok(s);
        }
        let points = s.base.len();
        let reached = s.escape.iter().filter(|e| e.is_some()).count();
        if reached.saturating_mul(points) <= MAX_TABLE {
            let mut table = Vec::with_capacity(s.escape.len());
            for site in 0..s.escape.len() {
                table.push(s.escape[site].as_ref().map(|_| {
                    (0..points)
                        .map(|pt| s.factor(site, pt))
                        .collect::<Box<[f64]>>()
                }));
            }
            s.table = table;
        }
        Ok(s)
    }

    /// Does the scorer compute exact values ([`Scorer::value`] is `Some`)?
    pub fn exact(&self) -> bool {
        !self.base.is_empty()
    }

    /// Does a hazard at site `site` (an index into the sites given to [`Scorer::new`]) reach
    /// any of the paths?
    pub fn reaches(&self, site: usize) -> bool {
        self.escape[site].is_some()
    }

    /// The expected number of robots a present hazard at `site` would hit, were the hits
    /// alone: `p · Σ_c w_c ℓ_{s,c}` (a ranking where the scorer declined).
    pub fn proxy(&self, site: usize) -> f64 {
        self.escape[site].as_ref().map_or(0.0, |e| {
            e.iter()
                .zip(&self.weights)
                .map(|(q, &w)| self.p * (1.0 - q) * w as f64)
                .sum()
        })
    }

    /// Exact `Survive_k` of the paths with a hazard at each site of `placement` (indices into
    /// the sites), or `None` when the scorer declined (module doc).
    ///
    /// Complexity: `O(|S| · L)`.
    pub fn value(&self, placement: &[usize]) -> Option<f64> {
        self.exact()
            .then(|| self.partial(placement).iter().sum::<f64>().clamp(0.0, 1.0))
    }

    /// The terms of [`Scorer::value`] per lattice point, for scoring one more site against many
    /// ([`Scorer::with_site`]); empty when the scorer declined.
    pub fn partial(&self, placement: &[usize]) -> Vec<f64> {
        let mut out = self.base.clone();
        for &s in placement {
            self.apply(s, &mut out);
        }
        out
    }

    /// `Survive_k` with the placement of `partial` and one more hazard at `site`.
    ///
    /// Complexity: `O(L)`, `O(1)` for a site that reaches no path.
    pub fn with_site(&self, partial: &[f64], site: usize) -> f64 {
        let sum: f64 = if self.escape[site].is_none() {
            partial.iter().sum()
        } else if let Some(Some(t)) = self.table.get(site) {
            partial.iter().zip(t.iter()).map(|(a, b)| a * b).sum()
        } else {
            (0..partial.len())
                .map(|pt| partial[pt] * self.factor(site, pt))
                .sum()
        };
        sum.clamp(0.0, 1.0)
    }

    /// Multiplies `terms` by site `s`'s factors.
    fn apply(&self, s: usize, terms: &mut [f64]) {
        if self.escape[s].is_none() {
            return;
        }
        if let Some(Some(t)) = self.table.get(s) {
            terms.iter_mut().zip(t.iter()).for_each(|(a, b)| *a *= b);
        } else {
            for (pt, a) in terms.iter_mut().enumerate() {
                *a *= self.factor(s, pt);
            }
        }
    }

    /// `1 − p + p ∏_c (1 − ℓ_{s,c})^{u_c}` at lattice point `pt`.
    fn factor(&self, s: usize, pt: usize) -> f64 {
        let Some(e) = &self.escape[s] else { return 1.0 };
        let m = self.weights.len();
        let u = &self.counts[pt * m..(pt + 1) * m];
        let mut all = 1.0;
        for c in 0..m {
            if u[c] > 0 && e[c] < 1.0 {
                all *= e[c].powi(i32::from(u[c]));
            }
        }
        1.0 - self.p + self.p * all
    }
}

/// Per site, `1 − ℓ` of a hazard there at each route's closest approach (`None` when it
/// reaches no route). The distances are computed as the hazard field computes them.
fn lethalities(
    problem: &Problem,
    routes: &[Vec<VertexId>],
    sites: &[VertexId],
    hazard: &DefenceHazard,
) -> Vec<Option<Box<[f64]>>> {
    let graph = &problem.map.graph;
    let m = routes.len();
    let centres: Vec<[f64; 2]> = sites.iter().map(|&v| graph.coord(v)).collect();
    let reach = hazard.lethality.reach();
    let hash = SpatialHash::new(&centres, reach.max(1e-6));
    let mut out: Vec<Option<Box<[f64]>>> = vec![None; sites.len()];
    let mut best = vec![f64::INFINITY; sites.len()];
    let mut touched: Vec<u32> = Vec::new();
    for (c, route) in routes.iter().enumerate() {
        for &v in route {
            let xy = graph.coord(v);
            hash.for_each_within(&centres, xy, reach, |s| {
                let at = centres[s as usize];
                let d2 = (at[0] - xy[0]).powi(2) + (at[1] - xy[1]).powi(2);
                let b = &mut best[s as usize];
                if *b == f64::INFINITY {
                    touched.push(s);
                }
                if d2 < *b {
                    *b = d2;
                }
            });
        }
        for s in touched.drain(..) {
            let d = std::mem::replace(&mut best[s as usize], f64::INFINITY).sqrt();
            let l = hazard.lethality.lethality(d);
            if l > 0.0 {
                let e = out[s as usize].get_or_insert_with(|| vec![1.0; m].into_boxed_slice());
                e[c] = 1.0 - l;
            }
        }
    }
    out
}

/// The lattice points of non-zero coefficient with their coefficients: sets of routes
/// (`hard`) or robots alive per route; `None` past [`MAX_LATTICE`] points.
fn lattice(weights: &[usize], k: usize, hard: bool) -> Option<Vec<(Vec<usize>, f64)>> {
    let m = weights.len();
    if hard {
        if m > 12 || (1usize << m) > MAX_LATTICE {
            return None;
        }
        // Möbius transform of [robots on R ≥ k].
        let mut g: Vec<f64> = (0..1usize << m)
            .map(|r| {
                let w: usize = (0..m).filter(|c| r >> c & 1 == 1).map(|c| weights[c]).sum();
                f64::from(u8::from(w >= k))
            })
            .collect();
        for c in 0..m {
            for r in 0..1usize << m {
                if r >> c & 1 == 1 {
                    g[r] -= g[r ^ (1 << c)];
                }
            }
        }
        return Some(
            (0..1usize << m)
                .filter(|&r| g[r] != 0.0)
                .map(|r| ((0..m).map(|c| r >> c & 1).collect(), g[r]))
                .collect(),
        );
    }
    let n: usize = weights.iter().sum();
    if n > 64 {
        return None;
    }
    let mut size = 1usize;
    for &w in weights {
        size = size.checked_mul(w + 1).filter(|&s| s <= MAX_LATTICE)?;
    }
    let binom = binomials(n);
    let mut out = Vec::new();
    let mut u = vec![0usize; m];
    for _ in 0..size {
        let total: usize = u.iter().sum();
        if total >= k {
            let sign = if (total - k).is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            let mut coef = sign * binom[total - 1][k - 1];
            for c in 0..m {
                coef *= binom[weights[c]][u[c]];
            }
            out.push((u.clone(), coef));
        }
        // Next point, mixed radix.
        for c in 0..m {
            u[c] += 1;
            if u[c] <= weights[c] {
                break;
            }
            u[c] = 0;
        }
    }
    Some(out)
}

/// Pascal's triangle up to row `n`, as floats.
fn binomials(n: usize) -> Vec<Vec<f64>> {
    let mut rows: Vec<Vec<f64>> = vec![vec![1.0]];
    for i in 1..=n {
        let prev = &rows[i - 1];
        let mut row = vec![1.0; i + 1];
        for j in 1..i {
            row[j] = prev[j - 1] + prev[j];
        }
        rows.push(row);
    }
    rows
}
