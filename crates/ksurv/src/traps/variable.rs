//! The `variable` model (paper section I.A): independent traps, each a distribution over
//! mutually exclusive shapes `(F_ij, p_ij)`.

use super::model::{check_ids, spread, union, wrong_kind, Model};
use super::{check_shape, union_of_rows, ActiveTrap, Csr, Forbid, ForbidScratch, SOURCE};
use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use rand::{Rng, RngCore};

/// Independent variable traps, each a distribution over exclusive shapes.
#[derive(Debug, Clone)]
pub struct VariableTraps {
    /// Shapes of trap `t` are `shape_range[t]..shape_range[t+1]`.
    pub shape_range: Vec<u32>,
    /// Probability of each shape.
    pub shape_p: Vec<f64>,
    /// Trap of each shape.
    pub shape_trap: Vec<u32>,
    /// Vertices of each shape, sorted.
    pub members: Csr,
    /// Shapes containing each vertex, sorted.
    pub incidence: Csr,
}

impl VariableTraps {
    /// Builds from a list of traps, each a list of `(vertices, p)` shapes, over a graph of
    /// `num_vertices` vertices.
    ///
    /// Errors when a vertex id is not below `num_vertices`, a probability is outside `[0, 1]`
    /// or a trap's shape probabilities sum to more than 1 (the error's field is
    /// `traps[i].shapes[j]`).
    ///
    /// ```
    /// let m = ksurv::traps::VariableTraps::new(vec![vec![(vec![0], 0.2), (vec![0, 1], 0.3)]], 2).unwrap();
    /// assert_eq!(m.incidence.row(0), &[0, 1]);
    /// assert!(ksurv::traps::VariableTraps::new(vec![vec![(vec![0], 0.6), (vec![1], 0.6)]], 2).is_err());
    /// ```
    pub fn new(
        traps: Vec<Vec<(Vec<VertexId>, f64)>>,
        num_vertices: usize,
    ) -> Result<VariableTraps> {
        for (i, shapes) in traps.iter().enumerate() {
            for (j, (vs, p)) in shapes.iter().enumerate() {
                check_shape(vs, *p, num_vertices, &format!("traps[{i}].shapes[{j}]"))?;
            }
            let sum: f64 = shapes.iter().map(|s| s.1).sum();
            if sum > 1.0 + 1e-12 {
                return Err(Error::input(
                    SOURCE,
                    format!("traps[{i}].shapes"),
                    format!("shape probabilities sum to {sum}, over 1"),
                ));
            }
        }
        let mut shape_range = vec![0u32];
        let (mut shape_p, mut shape_trap, mut rows) = (Vec::new(), Vec::new(), Vec::new());
        for (t, shapes) in traps.into_iter().enumerate() {
            for (mut v, p) in shapes {
                v.sort_unstable();
                v.dedup();
                rows.push(v);
                shape_p.push(p);
                shape_trap.push(t as u32);
            }
            shape_range.push(shape_p.len() as u32);
        }
        let members = Csr::from_rows(rows);
        let incidence = members.transpose(num_vertices);
        Ok(VariableTraps {
            shape_range,
            shape_p,
            shape_trap,
            members,
            incidence,
        })
    }

    /// Number of variable traps.
    pub fn num_traps(&self) -> usize {
        self.shape_range.len().saturating_sub(1)
    }

    /// `Pr(P)` of a path meeting shapes `shapes`, sorted (ids the model has not got name no
    /// shape): each trap met blocks with the sum of its met shapes' probabilities.
    pub fn survival(&self, shapes: &[u32]) -> f64 {
        let mut log = 0.0;
        let mut met = shapes
            .iter()
            .filter_map(|&s| Some((*self.shape_trap.get(s as usize)?, self.shape_p[s as usize])))
            .peekable();
        while let Some((t, p)) = met.next() {
            let mut hit = p;
            while let Some((_, p)) = met.next_if(|&(u, _)| u == t) {
                hit += p;
            }
            log += (-hit.min(1.0)).ln_1p();
        }
        log.exp()
    }
}

impl Model for VariableTraps {
    fn name(&self) -> &'static str {
        "variable"
    }

    fn num_traps(&self, _: &Graph) -> usize {
        VariableTraps::num_traps(self)
    }

    /// Complexity: `O(Σ_v |incidence(v)| + f)`.
    fn forbid(&self, _: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Forbid {
        Forbid::Variable(union_of_rows(
            Some(&self.incidence),
            None,
            path,
            self.shape_p.len(),
            scratch,
        ))
    }

    fn empty_forbid(&self) -> Forbid {
        Forbid::Variable(Vec::new())
    }

    fn survival(&self, forbid: &Forbid) -> f64 {
        VariableTraps::survival(self, forbid.ids())
    }

    fn check(&self, forbid: &Forbid) -> Result<()> {
        match forbid {
            Forbid::Variable(ids) => check_ids(ids, self.shape_p.len(), "shape"),
            _ => Err(wrong_kind(self, forbid)),
        }
    }

    fn all_survive(&self, sets: &[&Forbid]) -> f64 {
        VariableTraps::survival(self, &union(sets))
    }

    fn sample_realisation(&self, _: &Graph, rng: &mut dyn RngCore) -> Vec<ActiveTrap> {
        let mut out = Vec::new();
        for t in 0..VariableTraps::num_traps(self) {
            let u: f64 = rng.random();
            let mut acc = 0.0;
            for s in self.shape_range[t]..self.shape_range[t + 1] {
                acc += self.shape_p[s as usize];
                if u < acc {
                    out.push(ActiveTrap {
                        disc: None,
                        vertices: self.members.row(s as usize).to_vec(),
                    });
                    break;
                }
            }
        }
        out
    }

    fn risk_charge(&self, graph: &Graph) -> Option<Vec<f64>> {
        let mut c = vec![0.0; graph.num_vertices()];
        (0..self.shape_p.len()).for_each(|s| spread(&mut c, self.members.row(s), self.shape_p[s]));
        Some(c)
    }
}
