//! Trap models `M` (paper section I.A, SPEC section 1) and forbidden sets (paper section III).
//!
//! A model is turned, once per map, into an index from vertices to the traps (or trap shapes)
//! that contain them. The forbidden set of a path is then the union of its vertices' lists:
//! `Forbid(P) = {i | P ∩ F_i ≠ ∅}`. Evaluation and planning only ever see forbidden sets.
//!
//! * [`FixedTraps`]: independent traps `(F_i, p_i)`; the `disc` model is one trap per vertex.
//! * [`VariableTraps`]: independent variable traps, each a list of exclusive shapes `(F_ij, p_ij)`.
//! * [`VariableDisc`]: the `variable-disc` model, kept implicit: a path meets centre `c` first at
//!   integer radius `jmin(P, c) = ⌈dist(P, c) − 1e-9⌉`, and since the shapes are nested discs,
//!   `Pr(c blocks P) = Σ_{j ≥ jmin} p·q(1−q)^j = p(1−q)^jmin`, with the tail of radii past the
//!   farthest vertex merged exactly (no truncation).
//!
//! * [`Composite`]: several of these at once, and hazards whose lethality falls with distance
//!   ([`hazard`]), all independent.
//!
//! [`TrapModel::forbid`] computes a path's [`Forbid`] set, [`TrapModel::survival`] reads it and
//! [`TrapModel::bind`] checks sets against their model (in `forbid.rs`); [`Csr`] holds the
//! indexes (in `csr.rs`).

pub mod composite;
mod csr;
pub mod disc;
mod forbid;
pub mod hazard;

pub use composite::{Composite, CompositeForbid};
pub use csr::Csr;
pub use forbid::{Bound, Forbid, ForbidScratch};

use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use rand::Rng;

/// Distance tolerance of disc membership, in map units (SPEC section 1).
pub const DISC_TOLERANCE: f64 = 1e-9;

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

/// The source named in the errors of [`FixedTraps::new`] and [`VariableTraps::new`].
const SOURCE: &str = "<traps>";

/// Checks one trap (or shape): its vertex ids are below `nv`, its probability in `[0, 1]`.
fn check_shape(vs: &[VertexId], p: f64, nv: usize, field: &str) -> Result<()> {
    if !(0.0..=1.0).contains(&p) {
        return Err(Error::input(
            SOURCE,
            format!("{field}.p"),
            format!("probability {p} is outside [0, 1]"),
        ));
    }
    match vs.iter().find(|&&v| v as usize >= nv) {
        Some(v) => Err(Error::input(
            SOURCE,
            format!("{field}.vertices"),
            format!("vertex id {v} is out of range (the graph has {nv} vertices)"),
        )),
        None => Ok(()),
    }
}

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

/// A trap model bound to a map.
#[derive(Debug, Clone)]
pub enum TrapModel {
    /// Fixed traps (including the `disc` model).
    Fixed(FixedTraps),
    /// Explicit variable traps.
    Variable(VariableTraps),
    /// The implicit variable-disc model.
    VariableDisc(VariableDisc),
    /// Several independent models, or hazards whose lethality falls with distance.
    Composite(Box<Composite>),
}

/// One trap in effect in a sampled realisation, for drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveTrap {
    /// The disc's centre and radius, for disc models.
    pub disc: Option<([f64; 2], f64)>,
    /// The vertices it covers.
    pub vertices: Vec<VertexId>,
}

impl TrapModel {
    /// Samples one realisation of the model and lists the traps in effect (for drawing).
    pub fn sample_realisation<R: Rng>(&self, graph: &Graph, rng: &mut R) -> Vec<ActiveTrap> {
        let mut out = Vec::new();
        match self {
            TrapModel::Fixed(f) => {
                let mut buf = Vec::new();
                for (i, &p) in f.p.iter().enumerate() {
                    if rng.random::<f64>() < p {
                        let disc = f.disc.as_ref().map(|(c, r)| (graph.coord(c[i]), *r));
                        out.push(ActiveTrap {
                            disc,
                            vertices: f.members_of(i, &mut buf).to_vec(),
                        });
                    }
                }
            }
            TrapModel::Variable(v) => {
                for t in 0..v.num_traps() {
                    let u: f64 = rng.random();
                    let mut acc = 0.0;
                    for s in v.shape_range[t]..v.shape_range[t + 1] {
                        acc += v.shape_p[s as usize];
                        if u < acc {
                            out.push(ActiveTrap {
                                disc: None,
                                vertices: v.members.row(s as usize).to_vec(),
                            });
                            break;
                        }
                    }
                }
            }
            TrapModel::VariableDisc(m) => {
                for c in 0..graph.num_vertices() as VertexId {
                    if rng.random::<f64>() < m.p {
                        let radius = disc::sample_radius(m, rng);
                        let vertices = disc::disc_members_scan(graph, graph.coord(c), radius);
                        out.push(ActiveTrap {
                            disc: Some((graph.coord(c), radius)),
                            vertices,
                        });
                    }
                }
            }
            TrapModel::Composite(c) => out = c.sample_realisation(graph, rng),
        }
        out
    }

    /// Is this a composite model (a list of models, or soft hazards)?
    pub fn composite(&self) -> Option<&Composite> {
        match self {
            TrapModel::Composite(c) => Some(c),
            _ => None,
        }
    }

    /// Number of independent traps in the model on this graph.
    pub fn num_traps(&self, graph: &Graph) -> usize {
        match self {
            TrapModel::Fixed(f) => f.p.len(),
            TrapModel::Variable(v) => v.num_traps(),
            TrapModel::VariableDisc(_) => graph.num_vertices(),
            TrapModel::Composite(c) => {
                c.parts.iter().map(|m| m.num_traps(graph)).sum::<usize>() + c.field.len()
            }
        }
    }
}
