//! Forbidden sets `Forbid(P) = {i | P ∩ F_i ≠ ∅}`: computing them for a path, reading them by
//! the model ([`TrapModel::survival`]) and binding them to it ([`TrapModel::bind`]).

use super::{
    disc, Composite, CompositeForbid, Csr, FixedTraps, TrapModel, VariableDisc, VariableTraps,
};
use crate::graph::{Graph, VertexId};
use crate::{Error, Result};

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
    /// The sets of a composite model.
    Composite(&'a Composite, Vec<&'a CompositeForbid>),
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
    /// One set per part of a composite model, and the path's hazard exposure.
    Composite(Box<CompositeForbid>),
}

impl Forbid {
    /// The entries: trap ids, shape ids, or the radius for every centre (none for a composite
    /// set, whose entries are its parts and exposure).
    pub fn ids(&self) -> &[u32] {
        match self {
            Forbid::Fixed(v) | Forbid::Variable(v) | Forbid::VariableDisc(v) => v,
            Forbid::Composite(_) => &[],
        }
    }

    /// The name of the model kind this set belongs to, for messages.
    pub(super) fn model_name(&self) -> &'static str {
        match self {
            Forbid::Fixed(_) => "fixed",
            Forbid::Variable(_) => "variable",
            Forbid::VariableDisc(_) => "variable-disc",
            Forbid::Composite(_) => "composite",
        }
    }

    /// Number of entries (traps, shapes or centres; for a composite set, the parts' entries
    /// and the hazards within reach).
    pub fn len(&self) -> usize {
        match self {
            Forbid::Fixed(v) | Forbid::Variable(v) | Forbid::VariableDisc(v) => v.len(),
            Forbid::Composite(c) => {
                c.parts.iter().map(Forbid::len).sum::<usize>() + c.exposure.len()
            }
        }
    }

    /// `true` when the path meets no trap.
    pub fn is_empty(&self) -> bool {
        match self {
            Forbid::Composite(c) => c.is_empty(),
            _ => self.len() == 0,
        }
    }
}

/// Reusable scratch space for computing forbidden sets without reallocating.
#[derive(Debug, Default, Clone)]
pub struct ForbidScratch {
    /// One bit per trap (or shape); all zero between calls.
    bits: Vec<u64>,
    pub(super) dist2: Vec<f64>,
    row: Vec<u32>,
    /// Closest squared distance to each hazard (all infinite between calls).
    pub(super) hazard_best: Vec<f64>,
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
pub(super) fn union_of_rows(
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
    /// Computes `Forbid(P)` of a path given as vertices (order and repeats do not matter);
    /// each model's [`Model::forbid`](super::Model::forbid) gives its complexity.
    ///
    /// ```
    /// use ksurv::traps::{Forbid, FixedTraps, TrapModel};
    /// let g = ksurv::graph::Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0)]);
    /// let m = TrapModel::Fixed(FixedTraps::new(vec![(vec![2], 0.5), (vec![0, 1], 0.1)], 3).unwrap());
    /// assert_eq!(m.forbid(&g, &[0, 1], &mut Default::default()), Forbid::Fixed(vec![1]));
    /// ```
    pub fn forbid(&self, graph: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Forbid {
        self.model().forbid(graph, path, scratch)
    }

    /// `Pr(P)`: the probability that a path with this forbidden set is not blocked.
    ///
    /// The set is read as one of this model's, as [`TrapModel::forbid`] makes them; an entry
    /// the model has not got names no trap. [`TrapModel::check`] tells whether a set is one of
    /// the model's.
    pub fn survival(&self, forbid: &Forbid) -> f64 {
        self.model().survival(forbid)
    }

    /// The forbidden set of a path that meets no trap, of this model's kind.
    pub fn empty_forbid(&self) -> Forbid {
        self.model().empty_forbid()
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
        self.model().check(forbid)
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
        let sets: Vec<&'a Forbid> = sets.into_iter().collect();
        let ids = sets
            .iter()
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
            TrapModel::Composite(c) => Bound::Composite(
                c,
                sets.iter()
                    .filter_map(|f| match f {
                        Forbid::Composite(f) => Some(&**f),
                        _ => None,
                    })
                    .collect(),
            ),
        })
    }
}
