//! The escape move of Algorithm 1: at a local maximum, reroute a random subpath of a random
//! path (joint mode: of a random group) through a random vertex near its middle.

use super::{Improver, Mode};
use crate::graph::{Graph, VertexId};
use crate::plan::paths::dijkstra;
use rand::Rng;
use std::collections::HashMap;
use std::sync::Arc;

impl Improver<'_> {
    /// The escape move: reroute a random subpath of a random path (joint: of a random group)
    /// through a random vertex near its middle.
    pub fn escape<R: Rng>(&mut self, mode: Mode, rng: &mut R) {
        let units = self.units(mode);
        let pick: Vec<&Vec<usize>> = match mode {
            Mode::Paper => units.iter().collect(),
            Mode::Joint => {
                let groups: Vec<&Vec<usize>> = units.iter().filter(|u| u.len() > 1).collect();
                let singles: Vec<&Vec<usize>> = units
                    .iter()
                    .filter(|u| {
                        u.len() == 1 && !units.iter().any(|g| g.len() > 1 && g.contains(&u[0]))
                    })
                    .collect();
                groups.into_iter().chain(singles).collect()
            }
        };
        let unit = pick[rng.random_range(0..pick.len())].clone();
        let path = self.slots[unit[0]].path.clone();
        let l = path.len();
        if l < 2 {
            return;
        }
        let a = rng.random_range(0..l - 1);
        let b = rng.random_range(a + 1..l);
        let mid = path[(a + b) / 2];
        let hops = ((b - a) / 2).max(2);
        let near = nearby(self.g, mid, hops);
        let x = near[rng.random_range(0..near.len())];
        let w = self.g.arc_lengths();
        let (Some(p1), Some(p2)) = (
            // Local detours: Dijkstra stopping at the target (what `shortest_path` runs on small
            // graphs; on big ones its A* would first settle the whole graph from the target).
            dijkstra(self.g, w, path[a], Some(x)).path_to(x),
            dijkstra(self.g, w, x, Some(path[b])).path_to(path[b]),
        ) else {
            return;
        };
        let mut new_path = path[..a].to_vec();
        new_path.extend_from_slice(&p1);
        new_path.extend_from_slice(&p2[1..]);
        new_path.extend_from_slice(&path[b + 1..]);
        let forbid = Arc::new(self.model.forbid(self.g, &new_path, &mut self.scratch));
        for &s in &unit {
            self.set_slot_path(s, new_path.clone(), forbid.clone());
        }
        self.committed();
    }
}

/// Vertices within `hops` edges of `v` (BFS), in BFS order.
fn nearby(g: &Graph, v: VertexId, hops: usize) -> Vec<VertexId> {
    let mut seen: HashMap<VertexId, usize> = HashMap::new();
    seen.insert(v, 0);
    let mut out = vec![v];
    let mut i = 0;
    while i < out.len() {
        let u = out[i];
        let d = seen[&u];
        if d < hops {
            for &w in g.neighbors(u) {
                if let std::collections::hash_map::Entry::Vacant(e) = seen.entry(w) {
                    e.insert(d + 1);
                    out.push(w);
                }
            }
        }
        i += 1;
    }
    out
}
