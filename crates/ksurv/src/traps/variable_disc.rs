//! The `variable-disc` model (paper section I.A), kept implicit: every vertex is a centre with
//! probability `p`, its radius geometric with mean `mean_radius`. A path meets centre `c` first
//! at integer radius `jmin(P, c) = ⌈dist(P, c) − 1e-9⌉`, and since the shapes are nested discs,
//! `Pr(c blocks P) = Σ_{j ≥ jmin} p·q(1−q)^j = p(1−q)^jmin`, with the tail of radii past the
//! farthest vertex merged exactly (no truncation).

use super::model::{wrong_kind, Model};
use super::{disc, ActiveTrap, Forbid, ForbidScratch};
use crate::graph::{Graph, VertexId};
use crate::Result;
use rand::{Rng, RngCore};

/// The implicit `variable-disc` model: every vertex is a centre with probability `p`, radius
/// geometric with mean `mean_radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariableDisc {
    /// Probability that a vertex is a centre.
    pub p: f64,
    /// Mean radius `r`.
    pub mean_radius: f64,
}

impl VariableDisc {
    /// `q = 1 / (1 + r)`, so that `Pr(ρ = j) = q(1 − q)^j`.
    pub fn q(&self) -> f64 {
        1.0 / (1.0 + self.mean_radius)
    }

    /// `Pr(radius ≥ j)` = `(1 − q)^j`.
    pub fn tail(&self, j: u32) -> f64 {
        (1.0 - self.q()).powi(j as i32)
    }

    /// `Pr(P)` of a path whose distance radius to centre `c` is `jmin[c]`
    /// ([`disc::min_radii`]): `Π_c (1 − p (1 − q)^jmin[c])`.
    pub fn survival(&self, jmin: &[u32]) -> f64 {
        jmin.iter()
            .map(|&j| (-(self.p * self.tail(j))).ln_1p())
            .sum::<f64>()
            .exp()
    }
}

impl Model for VariableDisc {
    fn name(&self) -> &'static str {
        "variable-disc"
    }

    fn num_traps(&self, graph: &Graph) -> usize {
        graph.num_vertices()
    }

    /// Complexity: `O(|V| · |P|)`.
    fn forbid(&self, graph: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Forbid {
        Forbid::VariableDisc(disc::min_radii(graph, path, scratch))
    }

    fn empty_forbid(&self) -> Forbid {
        Forbid::VariableDisc(Vec::new())
    }

    fn survival(&self, forbid: &Forbid) -> f64 {
        VariableDisc::survival(self, forbid.ids())
    }

    fn check(&self, forbid: &Forbid) -> Result<()> {
        match forbid {
            Forbid::VariableDisc(_) => Ok(()),
            _ => Err(wrong_kind(self, forbid)),
        }
    }

    /// Each centre at the least radius any of the paths meets it.
    fn all_survive(&self, sets: &[&Forbid]) -> f64 {
        let mut min: Vec<u32> = Vec::new();
        for j in sets.iter().map(|f| f.ids()) {
            if min.is_empty() {
                min = j.to_vec();
            } else {
                min.iter_mut().zip(j).for_each(|(a, &b)| *a = (*a).min(b));
            }
        }
        VariableDisc::survival(self, &min)
    }

    fn sample_realisation(&self, graph: &Graph, rng: &mut dyn RngCore) -> Vec<ActiveTrap> {
        let mut out = Vec::new();
        let cap = disc::covering_radius(graph);
        for c in 0..graph.num_vertices() as VertexId {
            if rng.random::<f64>() < self.p {
                let radius = disc::sample_radius(self, rng, cap);
                let vertices = disc::disc_members_scan(graph, graph.coord(c), radius);
                out.push(ActiveTrap {
                    disc: Some((graph.coord(c), radius)),
                    vertices,
                });
            }
        }
        out
    }

    fn risk_charge(&self, _: &Graph) -> Option<Vec<f64>> {
        None
    }
}
