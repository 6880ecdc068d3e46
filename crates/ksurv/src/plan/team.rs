//! One team's run of the heuristic after generation: selection of each pair's routes (weighted
//! slots when the robots outnumber the routes), replacement and improvement, optionally seeded
//! with an earlier plan; and replacement alone from a given plan.

use super::heuristic::{ms, HeuristicOptions};
use super::improve::{Candidate, Improver};
use super::pool::selection_forbids;
use super::select::{select, Selector};
use crate::graph::VertexId;
use crate::problem::Problem;
use crate::progress::{Progress, Stage, Update};
use crate::traps::Forbid;
use crate::Result;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::time::Instant;

/// What one team's selection and local search share.
pub(super) struct Team<'a> {
    pub(super) problem: &'a Problem,
    pub(super) k: usize,
    pub(super) opts: &'a HeuristicOptions,
    pub(super) candidates: &'a [Vec<Candidate>],
    pub(super) matrices: Option<&'a [Vec<f64>]>,
    /// The safest-route table, when the map has one ([`super::safest::planner_table`]).
    pub(super) safest: Option<&'a super::safest::ArcTraps>,
    pub(super) deadline: Option<Instant>,
    pub(super) progress: &'a dyn Progress,
}

/// One team's plan and its phases.
pub(super) struct TeamRun {
    pub(super) paths: Vec<Vec<VertexId>>,
    /// `Survive_k` of `paths`.
    pub(super) value: f64,
    pub(super) sel_ms: f64,
    pub(super) sel_value: f64,
    pub(super) rep_ms: f64,
    pub(super) rep_value: f64,
    pub(super) imp_ms: f64,
    pub(super) evaluations: u64,
    pub(super) stopped_early: bool,
}

impl Team<'_> {
    /// Selection, replacement and improvement for the robots `pair_of` (each robot's pair).
    /// `seed`, a plan for the first robots of the team, extended to the whole team (each extra
    /// robot on its pair's most used route, or its pair's first candidate), replaces the
    /// selection when it scores higher.
    pub(super) fn run(&self, pair_of: &[usize], seed: Option<&[Vec<VertexId>]>) -> Result<TeamRun> {
        let (problem, opts, k) = (self.problem, self.opts, self.k);
        let g = &problem.map.graph;
        let n = pair_of.len();
        let t1 = Instant::now();
        // Every pair needs a route of its own.
        let pairs = {
            let mut p = pair_of.to_vec();
            p.sort_unstable();
            p.dedup();
            p.len()
        };
        let max_routes = opts.max_routes.max(pairs);
        let weighted = n > max_routes;
        let routes = route_shares(pair_of, self.candidates.len(), max_routes);
        // Each pair's chosen routes, in selection order.
        let mut chosen_by_pair: Vec<Vec<Vec<VertexId>>> = vec![Vec::new(); self.candidates.len()];
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        rng.set_stream(1 << 32);
        for (pi, cands) in self.candidates.iter().enumerate() {
            let robots = pair_of.iter().filter(|&&p| p == pi).count();
            if robots == 0 {
                continue;
            }
            let take = if weighted { routes[pi] } else { robots };
            let paths: Vec<Vec<VertexId>> = cands.iter().map(|c| c.path.clone()).collect();
            let fs: Vec<Arc<Forbid>> = cands.iter().map(|c| c.forbid.clone()).collect();
            let (sel_ids, num) = if opts.select == Selector::Survivability {
                selection_forbids(problem, &paths, &fs)
            } else {
                (Vec::new(), 0)
            };
            let refs: Vec<&[u32]> = sel_ids.iter().map(Vec::as_slice).collect();
            let chosen = select(
                opts.select,
                g,
                &paths,
                &refs,
                num,
                take,
                &mut rng,
                self.matrices.map(|m| m[pi].as_slice()),
            );
            chosen_by_pair[pi] = chosen.into_iter().map(|c| paths[c].clone()).collect();
        }
        let slots: Vec<(usize, usize, Vec<VertexId>)> = if weighted {
            // A pair's robots dealt round robin over its chosen routes.
            chosen_by_pair
                .into_iter()
                .enumerate()
                .flat_map(|(pi, chosen)| {
                    let robots = pair_of.iter().filter(|&&p| p == pi).count();
                    let take = chosen.len();
                    chosen.into_iter().enumerate().map(move |(i, path)| {
                        (pi, robots / take + usize::from(i < robots % take), path)
                    })
                })
                .collect()
        } else {
            // One slot per robot, in robot order: a pair's j-th robot takes its j-th route.
            let mut next = vec![0usize; self.candidates.len()];
            pair_of
                .iter()
                .map(|&pi| {
                    next[pi] += 1;
                    (pi, 1, chosen_by_pair[pi][next[pi] - 1].clone())
                })
                .collect()
        };
        let mut improver = Improver::weighted(
            g,
            &problem.traps,
            k,
            slots,
            pair_of,
            self.candidates.to_vec(),
            opts.window,
        )?;
        let seed_slots = seed
            .map(|seed| seed_slots(&extend(seed, pair_of, self.candidates), pair_of, weighted))
            .filter(|s| !weighted || s.len() <= max_routes);
        if let Some(mut seed_slots) = seed_slots {
            // Free slots, for split moves.
            while weighted && seed_slots.len() < max_routes {
                let (pi, _, p) = seed_slots[0].clone();
                seed_slots.push((pi, 0, p));
            }
            let seeded = Improver::weighted(
                g,
                &problem.traps,
                k,
                seed_slots,
                pair_of,
                self.candidates.to_vec(),
                opts.window,
            )?;
            if seeded.value() > improver.value() {
                improver = seeded;
            }
        }
        let sel_ms = ms(t1);
        let sel_value = improver.value();
        improver.set_deadline(self.deadline);
        let update = Update {
            stage: Stage::Selection,
            fraction: Some(1.0),
            best: Some(sel_value),
            bound: None,
            robots: n,
        };
        let cancelled = !self.progress.update(&update);
        if cancelled {
            improver.set_deadline(Some(Instant::now()));
        }

        // Replacement.
        let t2 = Instant::now();
        improver.set_progress(self.progress, Stage::Replacement);
        improver.replacement(opts.improve);
        let rep_value = improver.value();
        let rep_ms = ms(t2);

        // Improvement: shortening and escapes, T local maxima.
        let t3 = Instant::now();
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        rng.set_stream(2 << 32);
        improver.set_progress(self.progress, Stage::Improvement);
        let (paths, value) = improver.improve(opts.improve, opts.local_maxima, &mut rng);
        Ok(TeamRun {
            paths,
            value,
            sel_ms,
            sel_value,
            rep_ms,
            rep_value,
            imp_ms: ms(t3),
            evaluations: improver.evaluations,
            stopped_early: cancelled || improver.stopped_early(),
        })
    }
}

impl Team<'_> {
    /// Replacement alone (no selection, no shortening) from the plan `paths` of the robots
    /// `pair_of`, with `pool` as each pair's candidates: the plan's value and paths after it.
    pub(super) fn replace_only(
        &self,
        pair_of: &[usize],
        paths: &[Vec<VertexId>],
        pool: Vec<Vec<Candidate>>,
    ) -> Result<(Vec<Vec<VertexId>>, f64, u64)> {
        let problem = self.problem;
        let pairs = {
            let mut p = pair_of.to_vec();
            p.sort_unstable();
            p.dedup();
            p.len()
        };
        let weighted = pair_of.len() > self.opts.max_routes.max(pairs);
        let mut slots = seed_slots(paths, pair_of, weighted);
        // Free slots, for split moves.
        while weighted && slots.len() < self.opts.max_routes.max(pairs) {
            let (pi, _, p) = slots[0].clone();
            slots.push((pi, 0, p));
        }
        let mut improver = Improver::weighted(
            &problem.map.graph,
            &problem.traps,
            self.k,
            slots,
            pair_of,
            pool,
            self.opts.window,
        )?;
        improver.set_deadline(self.deadline);
        improver.replacement(self.opts.improve);
        Ok((improver.paths(), improver.value(), improver.evaluations))
    }
}

/// Routes per pair for `max` routes in all: at least one per pair with robots, the rest in
/// proportion to the robots (largest remainders first, ties to the earlier pair), never more
/// than a pair's robots.
fn route_shares(pair_of: &[usize], pairs: usize, max: usize) -> Vec<usize> {
    let mut robots = vec![0usize; pairs];
    pair_of.iter().for_each(|&p| robots[p] += 1);
    let mut share: Vec<usize> = robots.iter().map(|&r| r.min(1)).collect();
    let mut left = max.saturating_sub(share.iter().sum());
    while left > 0 {
        // The pair with the most robots per route that can still take one.
        let best = (0..pairs)
            .filter(|&p| share[p] < robots[p])
            .max_by(|&a, &b| {
                (robots[a] * share[b])
                    .cmp(&(robots[b] * share[a]))
                    .then(b.cmp(&a))
            });
        let Some(p) = best else { break };
        share[p] += 1;
        left -= 1;
    }
    share
}

/// `seed` (paths of the first robots) extended to every robot of `pair_of`: an extra robot
/// takes its pair's most used route in the seed, or its pair's first candidate.
fn extend(
    seed: &[Vec<VertexId>],
    pair_of: &[usize],
    candidates: &[Vec<Candidate>],
) -> Vec<Vec<VertexId>> {
    // Each pair's routes in the seed with their robots, in order of first use (one pass over
    // the seed, whatever the team's size); the most used, the first of them on a tie.
    let mut counts: Vec<Vec<(&Vec<VertexId>, usize)>> = vec![Vec::new(); candidates.len()];
    let mut index: std::collections::HashMap<(usize, &[VertexId]), usize> = Default::default();
    for (p, &q) in seed.iter().zip(pair_of) {
        let i = *index.entry((q, p.as_slice())).or_insert_with(|| {
            counts[q].push((p, 0));
            counts[q].len() - 1
        });
        counts[q][i].1 += 1;
    }
    let route: Vec<Option<&Vec<VertexId>>> = counts
        .iter()
        .map(|c| c.iter().rev().max_by_key(|c| c.1).map(|c| c.0))
        .collect();
    let mut out: Vec<Vec<VertexId>> = seed.to_vec();
    for &pi in &pair_of[seed.len()..] {
        out.push(route[pi].map_or_else(|| candidates[pi][0].path.clone(), Clone::clone));
    }
    out
}

/// Slots of a plan given per robot: one per robot, or (weighted) one per distinct route of each
/// pair with its number of robots.
fn seed_slots(
    paths: &[Vec<VertexId>],
    pair_of: &[usize],
    weighted: bool,
) -> Vec<(usize, usize, Vec<VertexId>)> {
    if !weighted {
        return paths
            .iter()
            .zip(pair_of)
            .map(|(p, &pi)| (pi, 1, p.clone()))
            .collect();
    }
    let mut slots: Vec<(usize, usize, Vec<VertexId>)> = Vec::new();
    for (p, &pi) in paths.iter().zip(pair_of) {
        match slots.iter_mut().find(|s| s.0 == pi && &s.2 == p) {
            Some(s) => s.1 += 1,
            None => slots.push((pi, 1, p.clone())),
        }
    }
    slots
}
