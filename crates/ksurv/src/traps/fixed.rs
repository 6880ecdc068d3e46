//! The `fixed` model (paper section I.A): independent traps `(F_i, p_i)`. The `disc` model is
//! one of them, a trap per vertex, kept implicit on big maps ([`Membership::Disc`]).

use super::model::{check_ids, union, wrong_kind, Model};
use super::{check_shape, disc, union_of_rows, ActiveTrap, Csr, Forbid, ForbidScratch};
use crate::graph::{Graph, VertexId};
use crate::Result;
use rand::{Rng, RngCore};

/// Which vertices each fixed trap holds.
#[derive(Debug, Clone)]
pub enum Membership {
    /// Both directions as lists.
    Explicit {
        /// Vertices of each trap (`F_i ∩ V`), sorted.
        members: Csr,
        /// Traps containing each vertex, sorted.
        incidence: Csr,
    },
    /// The uniform `disc` model kept implicit: trap `c` is the disc about vertex `c`, and its
    /// rows are computed on demand (disc membership is symmetric, so the traps containing `v`
    /// are the members of trap `v`).
    Disc(disc::ImplicitDisc),
}

/// Independent fixed traps `(F_i, p_i)`.
#[derive(Debug, Clone)]
pub struct FixedTraps {
    /// `p_i` of each trap.
    pub p: Vec<f64>,
    /// `ln(1 − p_i)` of each trap (computed with `ln_1p` for accuracy near 0).
    pub log_q: Vec<f64>,
    /// The traps' vertices, explicit or implicit; read them with [`FixedTraps::members_of`] and
    /// [`FixedTraps::traps_at`].
    pub membership: Membership,
    /// For disc models: the centre of each trap and the radius, for drawing.
    pub disc: Option<(Vec<VertexId>, f64)>,
}

impl FixedTraps {
    /// Builds a fixed model from `(vertices, p)` pairs over a graph of `num_vertices` vertices.
    ///
    /// Errors when a vertex id is not below `num_vertices` or a probability is outside
    /// `[0, 1]` (the error's field is `traps[i]`).
    ///
    /// ```
    /// let m = ksurv::traps::FixedTraps::new(vec![(vec![0, 1], 0.5), (vec![2], 0.1)], 3).unwrap();
    /// assert_eq!(m.traps_at(1, &mut vec![]), &[0]);
    /// assert!(ksurv::traps::FixedTraps::new(vec![(vec![3], 0.5)], 3).is_err());
    /// ```
    pub fn new(traps: Vec<(Vec<VertexId>, f64)>, num_vertices: usize) -> Result<FixedTraps> {
        for (i, (vs, p)) in traps.iter().enumerate() {
            check_shape(vs, *p, num_vertices, &format!("traps[{i}]"))?;
        }
        let p: Vec<f64> = traps.iter().map(|t| t.1).collect();
        let members = Csr::from_rows(traps.into_iter().map(|(mut v, _)| {
            v.sort_unstable();
            v.dedup();
            v
        }));
        let incidence = members.transpose(num_vertices);
        Ok(FixedTraps {
            log_q: p.iter().map(|&p| (-p).ln_1p()).collect(),
            p,
            membership: Membership::Explicit { members, incidence },
            disc: None,
        })
    }

    /// The vertices of trap `t`, sorted: a row of the explicit lists, or computed into `buf`.
    pub fn members_of<'a>(&'a self, t: usize, buf: &'a mut Vec<u32>) -> &'a [u32] {
        match &self.membership {
            Membership::Explicit { members, .. } => members.row(t),
            Membership::Disc(d) => {
                d.row_into(t as VertexId, buf);
                buf
            }
        }
    }

    /// The traps containing vertex `v`, sorted: a row of the explicit lists, or computed into
    /// `buf`.
    pub fn traps_at<'a>(&'a self, v: VertexId, buf: &'a mut Vec<u32>) -> &'a [u32] {
        match &self.membership {
            Membership::Explicit { incidence, .. } => incidence.row(v as usize),
            Membership::Disc(d) => {
                d.row_into(v, buf);
                buf
            }
        }
    }

    /// The member and incidence lists, borrowed when explicit, else built (`O(Σ_t |F_t|)`).
    pub fn explicit(&self) -> (std::borrow::Cow<'_, Csr>, std::borrow::Cow<'_, Csr>) {
        use std::borrow::Cow;
        match &self.membership {
            Membership::Explicit { members, incidence } => {
                (Cow::Borrowed(members), Cow::Borrowed(incidence))
            }
            Membership::Disc(d) => {
                let rows = d.to_csr(self.p.len());
                (Cow::Owned(rows.clone()), Cow::Owned(rows))
            }
        }
    }

    /// Per-vertex charge: each trap's `−ln(1 − p)` (with `p` capped below 1) spread evenly over
    /// its vertices. Explicit models sum trap by trap; implicit grid discs use row prefix sums
    /// (`O(|V| · r)` rather than `O(|V| · r²)`, equal up to rounding).
    pub fn vertex_charge(&self, num_vertices: usize) -> Vec<f64> {
        let weight = |p: f64| -(-p.min(1.0 - 1e-12)).ln_1p();
        if let Membership::Disc(d) = &self.membership {
            if let Some(c) = d.grid_charge(&self.p, weight) {
                return c;
            }
        }
        let mut c = vec![0.0; num_vertices];
        let mut buf = Vec::new();
        for t in 0..self.p.len() {
            let vs = self.members_of(t, &mut buf);
            if vs.is_empty() {
                continue;
            }
            let w = weight(self.p[t]) / vs.len() as f64;
            vs.iter().for_each(|&v| c[v as usize] += w);
        }
        c
    }

    /// `Pr(P)` of a path meeting traps `ids` (ids the model has not got name no trap).
    pub fn survival(&self, ids: &[u32]) -> f64 {
        ids.iter()
            .filter_map(|&i| self.log_q.get(i as usize))
            .sum::<f64>()
            .exp()
    }

    /// Is every `p_i` the same? (Enables integer bookkeeping in the evaluator.)
    pub fn uniform_p(&self) -> Option<f64> {
        let first = *self.p.first()?;
        // Compared as bits, without early exit, so that the scan vectorises (evaluators call this
        // once per construction, on every trap of the map). A −0.0 among 0.0 counts as different,
        // which only selects the general path.
        let bits = first.to_bits();
        self.p
            .iter()
            .fold(true, |same, x| same & (x.to_bits() == bits))
            .then_some(first)
    }
}

impl Model for FixedTraps {
    fn name(&self) -> &'static str {
        "fixed"
    }

    fn num_traps(&self, _: &Graph) -> usize {
        self.p.len()
    }

    /// Complexity: `O(Σ_v |incidence(v)| + f log f)` (implicit grid discs: `O(|disc| + |P| · r)`,
    /// as a step to a neighbouring cell only adds the disc's front).
    fn forbid(&self, _: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Forbid {
        Forbid::Fixed(match &self.membership {
            Membership::Explicit { incidence, .. } => {
                union_of_rows(Some(incidence), None, path, self.p.len(), scratch)
            }
            Membership::Disc(d) => union_of_rows(None, Some(d), path, self.p.len(), scratch),
        })
    }

    fn empty_forbid(&self) -> Forbid {
        Forbid::Fixed(Vec::new())
    }

    fn survival(&self, forbid: &Forbid) -> f64 {
        FixedTraps::survival(self, forbid.ids())
    }

    fn check(&self, forbid: &Forbid) -> Result<()> {
        match forbid {
            Forbid::Fixed(ids) => check_ids(ids, self.p.len(), "trap"),
            _ => Err(wrong_kind(self, forbid)),
        }
    }

    fn all_survive(&self, sets: &[&Forbid]) -> f64 {
        FixedTraps::survival(self, &union(sets))
    }

    fn sample_realisation(&self, graph: &Graph, rng: &mut dyn RngCore) -> Vec<ActiveTrap> {
        let mut out = Vec::new();
        let mut buf = Vec::new();
        for (i, &p) in self.p.iter().enumerate() {
            if rng.random::<f64>() < p {
                let disc = self.disc.as_ref().map(|(c, r)| (graph.coord(c[i]), *r));
                out.push(ActiveTrap {
                    disc,
                    vertices: self.members_of(i, &mut buf).to_vec(),
                });
            }
        }
        out
    }

    fn risk_charge(&self, graph: &Graph) -> Option<Vec<f64>> {
        Some(self.vertex_charge(graph.num_vertices()))
    }
}
