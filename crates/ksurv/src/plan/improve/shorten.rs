//! Path shortening: replace a subpath `P[a..=b]` by a shortest path of `G` between its ends
//! (only strictly shorter ones), from bounded Dijkstra trees cached per source vertex, with the
//! change of forbidden set of each move computed from the path's per-trap hit counts.

use super::{improves, Change, Improver, LocalTree, Mode};
use crate::graph::VertexId;
use crate::traps::{Forbid, TrapModel};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub(super) struct SubMove {
    a: usize,
    b: usize,
    /// New subpath from `P[a]` to `P[b]`, both included.
    sub: Vec<VertexId>,
    gain: f64,
    change: Change,
}

impl Improver<'_> {
    pub(super) fn commit_sub(&mut self, unit: &[usize], m: &SubMove) {
        let old = self.slots[unit[0]].path.clone();
        let mut path = old[..m.a].to_vec();
        path.extend_from_slice(&m.sub);
        path.extend_from_slice(&old[m.b + 1..]);
        let forbid = match &m.change {
            Change::Full(f) => f.clone(),
            Change::Delta { added, removed } => {
                // Invariant: deltas are made only in delta mode, on a uniform fixed model.
                let Forbid::Fixed(cur) = &**self.ev.forbid(unit[0]) else {
                    unreachable!()
                };
                let mut ids: Vec<u32> = cur
                    .iter()
                    .copied()
                    .filter(|t| removed.binary_search(t).is_err())
                    .collect();
                ids.extend_from_slice(added);
                ids.sort_unstable();
                Arc::new(Forbid::Fixed(ids))
            }
        };
        for &s in unit {
            self.set_slot_path(s, path.clone(), forbid.clone());
        }
    }

    /// Bounded Dijkstra tree from `v` of the vertices a subpath of length at most `limit` can
    /// reach by a strictly shorter one: those nearer than `limit - 1e-9`, the moves' own test
    /// ([`BoundedSearch::tree_below`]; cached, and regrown when a larger limit is asked for).
    /// Cached trees hold at most [`MAX_TREE_VERTICES`](super::MAX_TREE_VERTICES) vertices in
    /// all (plus the newest), past which the cache starts again.
    ///
    /// [`BoundedSearch::tree_below`]: crate::plan::paths::BoundedSearch
    pub(super) fn tree(&mut self, v: VertexId, limit: f64) -> Arc<LocalTree> {
        let old = self.trees.get(&v).cloned();
        if let Some(t) = &old {
            if t.limit >= limit {
                return t.clone();
            }
        }
        let limit = old.as_ref().map_or(limit, |t| limit.max(t.limit * 2.0));
        let mut t = self.search.tree_below(self.g, v, limit - 1e-9);
        t.limit = limit;
        let t = Arc::new(t);
        if let Some(o) = self.trees.insert(v, t.clone()) {
            self.tree_vertices -= o.len();
        }
        if self.tree_vertices > 0 && self.tree_vertices + t.len() > super::MAX_TREE_VERTICES {
            self.trees.clear();
            self.trees.insert(v, t.clone());
            self.tree_vertices = 0;
        }
        self.tree_vertices += t.len();
        self.tree_vertices_peak = self.tree_vertices_peak.max(self.tree_vertices);
        t
    }

    /// All strictly shortening subpath moves of the path in slot `s` (cached per path).
    pub(super) fn sub_moves(&mut self, s: usize) -> Arc<Vec<SubMove>> {
        if let Some(m) = self.moves.get(&self.slots[s].path) {
            return m.clone();
        }
        let path = self.slots[s].path.clone();
        let l = path.len();
        let mut prefix = vec![0.0; l];
        for i in 1..l {
            prefix[i] = prefix[i - 1] + self.g.edge_length(path[i - 1], path[i]).unwrap_or(0.0);
        }
        let mut out = Vec::new();
        for a in 0..l.saturating_sub(2) {
            let hi = (a + self.window).min(l - 1);
            let limit = prefix[hi] - prefix[a];
            let tree = self.tree(path[a], limit);
            for b in a + 2..=hi {
                let sublen = prefix[b] - prefix[a];
                let Some((d, _)) = tree.get(path[b]) else {
                    continue;
                };
                if d < sublen - 1e-9 {
                    let sub = tree.path(path[a], path[b]);
                    let change = self.change_of(s, &path, a, b, &sub);
                    out.push(SubMove {
                        a,
                        b,
                        sub,
                        gain: sublen - d,
                        change,
                    });
                }
            }
        }
        let out = Arc::new(out);
        if self.moves.len() > 4096 {
            self.moves.clear();
        }
        self.moves.insert(path, out.clone());
        out
    }

    pub(super) fn change_of(
        &mut self,
        s: usize,
        path: &[VertexId],
        a: usize,
        b: usize,
        sub: &[VertexId],
    ) -> Change {
        if !self.delta_mode() {
            let mut p = path[..a].to_vec();
            p.extend_from_slice(sub);
            p.extend_from_slice(&path[b + 1..]);
            return Change::Full(Arc::new(self.model.forbid(self.g, &p, &mut self.scratch)));
        }
        // Invariant: delta mode (checked above) means a uniform fixed model.
        let TrapModel::Fixed(f) = self.model else {
            unreachable!()
        };
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|x| *x = 0);
            self.epoch = 1;
        }
        self.touched.clear();
        self.slot_hits(s);
        let hits = &mut self.slots[s].hits;
        let mut buf = Vec::new();
        for (verts, up) in [
            (&path[a + 1..b], false),
            (&sub[1..(sub.len() - 1).max(1)], true),
        ] {
            for &v in verts {
                for &t in f.traps_at(v, &mut buf) {
                    if self.stamp[t as usize] != self.epoch {
                        self.stamp[t as usize] = self.epoch;
                        self.touched.push((t, hits[t as usize]));
                    }
                    if up {
                        hits[t as usize] += 1
                    } else {
                        hits[t as usize] -= 1
                    }
                }
            }
        }
        let (mut added, mut removed) = (Vec::new(), Vec::new());
        for &(t, orig) in &self.touched {
            let now = hits[t as usize];
            if orig > 0 && now == 0 {
                removed.push(t);
            } else if orig == 0 && now > 0 {
                added.push(t);
            }
            hits[t as usize] = orig;
        }
        added.sort_unstable();
        removed.sort_unstable();
        Change::Delta { added, removed }
    }

    /// One best-improvement shortening step over `units`. Returns `true` if a move was made.
    pub(super) fn shorten_step(&mut self, mode: Mode) -> bool {
        if self.expired() {
            return false;
        }
        let units = self.units(mode);
        // Best by value; among moves that do not raise it, by length gained. Never worse.
        let mut best: Option<(f64, f64, usize, usize)> = None; // (value, gain, unit, move)
        let mut unit_moves = Vec::with_capacity(units.len());
        for (ui, unit) in units.iter().enumerate() {
            if ui > 0 && self.expired() {
                break;
            }
            let moves = self.sub_moves(unit[0]);
            for (mi, m) in moves.iter().enumerate() {
                if mi % 16 == 15 && self.expired() {
                    break;
                }
                let v = self.score_change(unit, &m.change);
                // Equal within rounding counts as equal: shorter then wins.
                if improves(self.value, v) {
                    continue;
                }
                let gain = m.gain * unit.len() as f64;
                let better = match best {
                    None => true,
                    Some((bv, bg, _, _)) => {
                        improves(v, bv) || (!improves(bv, v) && gain > bg + 1e-9)
                    }
                };
                if better {
                    best = Some((v, gain, ui, mi));
                }
            }
            unit_moves.push(moves);
        }
        let Some((_, _, ui, mi)) = best else {
            return false;
        };
        let m = unit_moves[ui][mi].clone();
        self.commit_sub(&units[ui], &m);
        self.committed();
        true
    }
}
