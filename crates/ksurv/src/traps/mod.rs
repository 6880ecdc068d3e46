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

pub mod disc;

use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use rand::Rng;

/// Distance tolerance of disc membership, in map units (SPEC section 1).
pub const DISC_TOLERANCE: f64 = 1e-9;

/// A compressed list of lists (`rows[i]` = `items[offsets[i]..offsets[i+1]]`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Csr {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Csr {
    /// Builds from rows.
    ///
    /// ```
    /// let c = ksurv::traps::Csr::from_rows([vec![1, 2], vec![], vec![0]]);
    /// assert_eq!(c.row(0), &[1, 2]);
    /// assert_eq!(c.len(), 3);
    /// ```
    pub fn from_rows<I: IntoIterator<Item = Vec<u32>>>(rows: I) -> Csr {
        let mut c = Csr {
            offsets: vec![0],
            items: Vec::new(),
        };
        for r in rows {
            c.push_row(&r);
        }
        c
    }

    /// Appends one row.
    pub fn push_row(&mut self, row: &[u32]) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        self.items.extend_from_slice(row);
        self.offsets.push(self.items.len() as u32);
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// `true` when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The transpose: row `j` lists the rows `i` that contain `j`, for `j < width` (and for
    /// every larger `j` that some row holds).
    ///
    /// ```
    /// let c = ksurv::traps::Csr::from_rows([vec![1, 2], vec![2]]);
    /// assert_eq!(c.transpose(3).row(2), &[0, 1]);
    /// assert_eq!(c.transpose(0).len(), 3);
    /// ```
    pub fn transpose(&self, width: usize) -> Csr {
        let width = self
            .items
            .iter()
            .map(|&j| j as usize + 1)
            .max()
            .map_or(width, |w| w.max(width));
        let mut counts = vec![0u32; width + 1];
        for &j in &self.items {
            counts[j as usize + 1] += 1;
        }
        for j in 0..width {
            counts[j + 1] += counts[j];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; self.items.len()];
        for i in 0..self.len() {
            for &j in self.row(i) {
                items[fill[j as usize] as usize] = i as u32;
                fill[j as usize] += 1;
            }
        }
        Csr {
            offsets: counts,
            items,
        }
    }
}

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
}

/// Forbidden sets bound to the model they belong to ([`TrapModel::bind`]): each variant holds
/// the model of its kind and the entries ([`Forbid::ids`]) of every set.
#[derive(Debug, Clone)]
pub enum Bound<'a> {
    /// Sorted trap ids of a fixed model.
    Fixed(&'a FixedTraps, Vec<&'a [u32]>),
    /// Sorted shape ids of explicit variable traps.
    Variable(&'a VariableTraps, Vec<&'a [u32]>),
    /// The radius at which each centre's disc first meets the path, for every centre (or none
    /// for a path that meets no disc).
    VariableDisc(&'a VariableDisc, Vec<&'a [u32]>),
}

/// The forbidden set of one path.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Forbid {
    /// Sorted ids of the fixed traps the path meets.
    Fixed(Vec<u32>),
    /// Sorted ids of the variable-trap shapes the path meets.
    Variable(Vec<u32>),
    /// For every centre `c`, the smallest integer radius at which a disc at `c` meets the path.
    VariableDisc(Vec<u32>),
}

impl Forbid {
    /// The entries: trap ids, shape ids, or the radius for every centre.
    pub fn ids(&self) -> &[u32] {
        match self {
            Forbid::Fixed(v) | Forbid::Variable(v) | Forbid::VariableDisc(v) => v,
        }
    }

    /// The name of the model kind this set belongs to, for messages.
    fn model_name(&self) -> &'static str {
        match self {
            Forbid::Fixed(_) => "fixed",
            Forbid::Variable(_) => "variable",
            Forbid::VariableDisc(_) => "variable-disc",
        }
    }

    /// Number of entries (traps, shapes or centres).
    pub fn len(&self) -> usize {
        match self {
            Forbid::Fixed(v) | Forbid::Variable(v) | Forbid::VariableDisc(v) => v.len(),
        }
    }

    /// `true` when the path meets no trap.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One trap in effect in a sampled realisation, for drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveTrap {
    /// The disc's centre and radius, for disc models.
    pub disc: Option<([f64; 2], f64)>,
    /// The vertices it covers.
    pub vertices: Vec<VertexId>,
}

/// Reusable scratch space for computing forbidden sets without reallocating.
#[derive(Debug, Default, Clone)]
pub struct ForbidScratch {
    /// One bit per trap (or shape); all zero between calls.
    bits: Vec<u64>,
    dist2: Vec<f64>,
    row: Vec<u32>,
}

/// A bitset of ids with the range of words touched, for unions of rows.
struct Marks<'a> {
    bits: &'a mut [u64],
    lo: usize,
    hi: usize,
}

impl Marks<'_> {
    /// Sets the bits of `row` (any order; runs of nearby ids are cheapest).
    fn set(&mut self, row: &[u32]) {
        // Rows are runs of nearby ids: gather each word's bits in a register and store once per
        // word, rather than one read-modify-write of the same word per id.
        let (mut word, mut acc) = (0usize, 0u64);
        for &t in row {
            let w = t as usize >> 6;
            if w != word {
                self.flush(word, acc);
                (word, acc) = (w, 0);
            }
            acc |= 1u64 << (t & 63);
        }
        self.flush(word, acc);
    }

    fn flush(&mut self, word: usize, acc: u64) {
        if acc != 0 {
            self.bits[word] |= acc;
            (self.lo, self.hi) = (self.lo.min(word), self.hi.max(word));
        }
    }

    /// The ids set, sorted; clears them for the next use.
    fn take(self, capacity: usize) -> Vec<u32> {
        let mut out = Vec::with_capacity(capacity);
        if self.lo <= self.hi {
            for (w, word) in self
                .bits
                .iter_mut()
                .enumerate()
                .take(self.hi + 1)
                .skip(self.lo)
            {
                let mut x = std::mem::take(word);
                while x != 0 {
                    out.push((w * 64) as u32 + x.trailing_zeros());
                    x &= x - 1;
                }
            }
        }
        out
    }
}

/// The union of the rows of `path`'s vertices, sorted: the ids are set in a bitset and read back
/// in order, which needs no sort. Only the words between the smallest and the largest id met are
/// read (and cleared for the next call). `rows` is the fixed model's implicit disc, if any, else
/// rows come from `index`.
fn union_of_rows(
    index: Option<&Csr>,
    rows: Option<&disc::ImplicitDisc>,
    path: &[VertexId],
    width: usize,
    scratch: &mut ForbidScratch,
) -> Vec<u32> {
    let words = width.div_ceil(64);
    if scratch.bits.len() < words {
        scratch.bits.resize(words, 0);
    }
    let mut marks = Marks {
        bits: &mut scratch.bits[..words],
        lo: usize::MAX,
        hi: 0,
    };
    let mut met = 0usize;
    if let Some(index) = index {
        for &v in path {
            let row = index.row(v as usize);
            met += row.len();
            marks.set(row);
        }
    }
    if let Some(d) = rows {
        d.path_rows(path, &mut scratch.row, |row| {
            met += row.len();
            marks.set(row)
        });
    }
    marks.take(met.min(width))
}

impl TrapModel {
    /// Computes `Forbid(P)` of a path given as vertices (order and repeats do not matter).
    ///
    /// Complexity: fixed and variable models `O(Σ_v |incidence(v)| + f log f)` (implicit grid
    /// discs: `O(|disc| + |P| · r)`, as a step to a neighbouring cell only adds the disc's front);
    /// variable-disc `O(|V| · |P|)`.
    ///
    /// ```
    /// use ksurv::traps::{Forbid, FixedTraps, TrapModel};
    /// let g = ksurv::graph::Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0)]);
    /// let m = TrapModel::Fixed(FixedTraps::new(vec![(vec![2], 0.5), (vec![0, 1], 0.1)], 3).unwrap());
    /// assert_eq!(m.forbid(&g, &[0, 1], &mut Default::default()), Forbid::Fixed(vec![1]));
    /// ```
    pub fn forbid(&self, graph: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Forbid {
        match self {
            TrapModel::Fixed(f) => Forbid::Fixed(match &f.membership {
                Membership::Explicit { incidence, .. } => {
                    union_of_rows(Some(incidence), None, path, f.p.len(), scratch)
                }
                Membership::Disc(d) => union_of_rows(None, Some(d), path, f.p.len(), scratch),
            }),
            TrapModel::Variable(v) => Forbid::Variable(union_of_rows(
                Some(&v.incidence),
                None,
                path,
                v.shape_p.len(),
                scratch,
            )),
            TrapModel::VariableDisc(_) => {
                Forbid::VariableDisc(disc::min_radii(graph, path, scratch))
            }
        }
    }

    /// `Pr(P)`: the probability that a path with this forbidden set is not blocked.
    ///
    /// The set is read as one of this model's, as [`TrapModel::forbid`] makes them; an entry
    /// the model has not got names no trap. [`TrapModel::check`] tells whether a set is one of
    /// the model's.
    pub fn survival(&self, forbid: &Forbid) -> f64 {
        match self {
            TrapModel::Fixed(f) => f.survival(forbid.ids()),
            TrapModel::Variable(v) => v.survival(forbid.ids()),
            TrapModel::VariableDisc(m) => m.survival(forbid.ids()),
        }
    }

    /// The forbidden set of a path that meets no trap, of this model's kind.
    pub fn empty_forbid(&self) -> Forbid {
        match self {
            TrapModel::Fixed(_) => Forbid::Fixed(Vec::new()),
            TrapModel::Variable(_) => Forbid::Variable(Vec::new()),
            TrapModel::VariableDisc(_) => Forbid::VariableDisc(Vec::new()),
        }
    }

    /// Checks that `forbid` is a forbidden set of this model: of its kind, with only trap (or
    /// shape) ids that the model has.
    ///
    /// ```
    /// use ksurv::traps::{FixedTraps, Forbid, TrapModel};
    /// let m = TrapModel::Fixed(FixedTraps::new(vec![(vec![0], 0.5)], 1).unwrap());
    /// assert!(m.check(&Forbid::Fixed(vec![0])).is_ok());
    /// assert!(m.check(&Forbid::Fixed(vec![1])).is_err());
    /// assert!(m.check(&Forbid::Variable(vec![0])).is_err());
    /// ```
    pub fn check(&self, forbid: &Forbid) -> Result<()> {
        let (kind, count) = match (self, forbid) {
            (TrapModel::Fixed(f), Forbid::Fixed(_)) => ("trap", f.p.len()),
            (TrapModel::Variable(v), Forbid::Variable(_)) => ("shape", v.shape_p.len()),
            (TrapModel::VariableDisc(_), Forbid::VariableDisc(_)) => return Ok(()),
            _ => {
                return Err(Error::input(
                    "<forbidden set>",
                    "",
                    format!(
                        "a set of the {} model given to the {} model",
                        forbid.model_name(),
                        self.empty_forbid().model_name()
                    ),
                ))
            }
        };
        match forbid.ids().iter().find(|&&t| t as usize >= count) {
            Some(t) => Err(Error::input(
                "<forbidden set>",
                "",
                format!("{kind} {t} is out of range (the model has {count})"),
            )),
            None => Ok(()),
        }
    }

    /// Binds forbidden sets to this model after checking each ([`TrapModel::check`]; the
    /// radii of variable-disc sets must also cover the same centres): the result holds the model
    /// and the sets' entries in the variant of their kind, so that code reading them needs no
    /// check of its own.
    ///
    /// ```
    /// use ksurv::traps::{Bound, FixedTraps, Forbid, TrapModel};
    /// let m = TrapModel::Fixed(FixedTraps::new(vec![(vec![0], 0.5)], 1).unwrap());
    /// let sets = [Forbid::Fixed(vec![0]), Forbid::Fixed(vec![])];
    /// let bound = m.bind(&sets).unwrap();
    /// assert!(matches!(bound, Bound::Fixed(_, ids) if ids == vec![&[0][..], &[]]));
    /// assert!(m.bind(&[Forbid::VariableDisc(vec![1, 2])]).is_err());
    /// ```
    pub fn bind<'a>(&'a self, sets: impl IntoIterator<Item = &'a Forbid>) -> Result<Bound<'a>> {
        let ids = sets
            .into_iter()
            .map(|f| self.check(f).map(|()| f.ids()))
            .collect::<Result<Vec<&[u32]>>>()?;
        Ok(match self {
            TrapModel::Fixed(f) => Bound::Fixed(f, ids),
            TrapModel::Variable(v) => Bound::Variable(v, ids),
            TrapModel::VariableDisc(m) => {
                let mut lengths = ids.iter().map(|j| j.len()).filter(|&l| l > 0);
                if let Some(first) = lengths.next() {
                    if let Some(other) = lengths.find(|&l| l != first) {
                        return Err(Error::input(
                            "<forbidden set>",
                            "",
                            format!("radii of {other} centres beside radii of {first} centres"),
                        ));
                    }
                }
                Bound::VariableDisc(m, ids)
            }
        })
    }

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
        }
        out
    }

    /// Number of independent traps in the model on this graph.
    pub fn num_traps(&self, graph: &Graph) -> usize {
        match self {
            TrapModel::Fixed(f) => f.p.len(),
            TrapModel::Variable(v) => v.num_traps(),
            TrapModel::VariableDisc(_) => graph.num_vertices(),
        }
    }
}
