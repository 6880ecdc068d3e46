//! Trap lists for the union searches, for every model with lists: fixed, variable, and
//! composites of them with soft hazards.
//!
//! The safest-route machinery ([`super::safest`], [`super::beam`], [`super::slide`]) minimises a
//! route's weighted trap union `Σ_{c ∈ F(P)} w_c`, which is `−ln Pr(P)` when traps are
//! independent sets of vertices. A soft hazard is not a set: a route pays
//! `−ln(1 − p·ℓ(d_min))` for its closest approach `d_min`. It is turned into [`RINGS`] nested
//! discs about its centre, ring `j` of radius `j·R/RINGS` (`R` its reach), whose weights
//! telescope: a vertex in band `j` (between the radii of rings `j − 1` and `j`) lies in rings
//! `j..RINGS`, whose weights add up to `−ln(1 − p·ℓ*(d_j))` at the band's middle `d_j`. A route
//! meets the rings of its closest band and every ring outside it, so its union is the hazard's
//! cost at its closest approach, up to the band's rounding. `ℓ*` is the profile's non-increasing
//! envelope (`max_{d' ≥ d} ℓ(d')`, which only a `table` can differ from). Every plan is still
//! scored exactly; the rings only guide the searches.

use crate::graph::{Graph, VertexId};
use crate::traps::hazard::HazardField;
use crate::traps::TrapModel;

/// Nested rings per soft hazard.
pub const RINGS: usize = 4;

/// `w = −ln(1 − p)`, with `p` capped just below 1.
pub fn weight_of(p: f64) -> f64 {
    -(-p.min(1.0 - 1e-12)).ln_1p()
}

/// The traps of a model as lists: each part's traps (ids offset) and each soft hazard's rings.
pub struct TrapLists<'m> {
    parts: Vec<(&'m TrapModel, u32)>,
    field: Option<&'m HazardField>,
    /// Id of hazard 0's first ring.
    ring_base: u32,
    /// `w_c` of every trap and ring (rings of zero weight are never listed).
    pub weight: Vec<f64>,
}

impl<'m> TrapLists<'m> {
    /// The lists of `model`; `None` when a part is the implicit variable-disc model.
    pub fn new(model: &'m TrapModel) -> Option<TrapLists<'m>> {
        let (parts, field): (Vec<&TrapModel>, _) = match model {
            TrapModel::Composite(c) => (c.parts.iter().collect(), Some(&c.field)),
            m => (vec![m], None),
        };
        let mut weight = Vec::new();
        let mut offsets = Vec::with_capacity(parts.len());
        for m in parts {
            offsets.push((m, weight.len() as u32));
            match m {
                TrapModel::Fixed(f) => weight.extend(f.p.iter().map(|&p| weight_of(p))),
                TrapModel::Variable(v) => weight.extend(v.shape_p.iter().map(|&p| weight_of(p))),
                TrapModel::VariableDisc(_) | TrapModel::Composite(_) => return None,
            }
        }
        let ring_base = weight.len() as u32;
        if let Some(field) = field {
            for h in &field.hazards {
                let profile = &field.profiles[h.profile as usize];
                let reach = profile.reach();
                let cost = |j: usize| {
                    let d = reach * (j as f64 + 0.5) / RINGS as f64;
                    weight_of(h.p * profile.envelope(d))
                };
                // Band j (0-based) pays cost(j) = Σ_{i ≥ j} w_i.
                for j in 0..RINGS {
                    let next = if j + 1 < RINGS { cost(j + 1) } else { 0.0 };
                    weight.push((cost(j) - next).max(0.0));
                }
            }
        }
        Some(TrapLists {
            parts: offsets,
            field,
            ring_base,
            weight,
        })
    }

    /// The traps and rings at vertex `v`, into `out` (cleared first); `buf` is scratch.
    pub fn row(&self, g: &Graph, v: VertexId, buf: &mut Vec<u32>, out: &mut Vec<u32>) {
        out.clear();
        for &(m, offset) in &self.parts {
            let ids: &[u32] = match m {
                TrapModel::Fixed(f) => f.traps_at(v, buf),
                TrapModel::Variable(var) => var.incidence.row(v as usize),
                _ => &[],
            };
            out.extend(ids.iter().map(|&c| c + offset));
        }
        let Some(field) = self.field else { return };
        field.for_each_near(g.coord(v), |h, d2| {
            let profile = &field.profiles[field.hazards[h as usize].profile as usize];
            let reach = profile.reach();
            let d = d2.sqrt();
            if d > reach {
                return;
            }
            let band = ((d / reach * RINGS as f64) as usize).min(RINGS - 1);
            let first = self.ring_base + h * RINGS as u32;
            for j in band..RINGS {
                let id = first + j as u32;
                if self.weight[id as usize] > 0.0 {
                    out.push(id);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traps::composite::Composite;
    use crate::traps::hazard::{Hazard, Profile, Shape};

    /// A route's ring union is its closest approach's cost, up to the band's rounding.
    #[test]
    fn rings_telescope_to_the_closest_approach() {
        let coords: Vec<[f64; 2]> = (0..10).map(|i| [i as f64, 0.0]).collect();
        let edges: Vec<(u32, u32, f64)> = (0..9).map(|i| (i, i + 1, 1.0)).collect();
        let g = Graph::from_edges(coords, &edges);
        let profile = Profile {
            shape: Shape::Linear { radius: 8.0 },
            peak: 0.9,
        };
        let field = HazardField::new(
            vec![profile.clone()],
            vec![Hazard {
                at: [0.0, 0.0],
                p: 0.5,
                profile: 0,
            }],
        );
        let model = TrapModel::Composite(Box::new(Composite {
            parts: vec![],
            field,
        }));
        let lists = TrapLists::new(&model).unwrap();
        let (mut buf, mut row) = (Vec::new(), Vec::new());
        for v in 0..10 {
            lists.row(&g, v, &mut buf, &mut row);
            let union: f64 = row.iter().map(|&c| lists.weight[c as usize]).sum();
            let d = v as f64;
            let band = ((d / 8.0 * 4.0) as usize).min(3);
            let want = if d > 8.0 {
                0.0
            } else {
                weight_of(0.5 * profile.lethality(8.0 * (band as f64 + 0.5) / 4.0))
            };
            assert!(
                (union - want).abs() < 1e-12,
                "vertex {v}: {union} against {want}"
            );
        }
    }
}
