//! The interface of a trap model bound to a map: what evaluation, planning and drawing ask of
//! every model, in one place.
//!
//! Each model lives in its own module and implements [`Model`]: [`super::FixedTraps`]
//! (`fixed.rs`; the `disc` model is one of them), [`super::VariableTraps`] (`variable.rs`),
//! [`super::VariableDisc`] (`variable_disc.rs`) and [`super::Composite`] (`composite.rs`; lists
//! of models and soft hazards). [`super::TrapModel`] holds one of them and hands out its
//! [`Model`] in one match ([`super::TrapModel::model`]).
//!
//! The evaluators' fast kernels (the subset transform, the window sweep, the Monte Carlo
//! samplers, the lattice) and the complete search's units are written for the structure of each
//! model's forbidden sets, and read them through [`super::Bound`].

use super::{ActiveTrap, Forbid, ForbidScratch};
use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use rand::RngCore;

/// A trap model bound to a map (see the module doc).
pub trait Model: std::fmt::Debug + Send + Sync {
    /// The model's name in messages: `fixed`, `variable`, `variable-disc` or `composite`.
    fn name(&self) -> &'static str;

    /// Number of independent traps (a variable trap counts once; a composite counts its parts'
    /// traps and its hazards).
    fn num_traps(&self, graph: &Graph) -> usize;

    /// `Forbid(P)` of a path given as vertices (order and repeats do not matter).
    fn forbid(&self, graph: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Forbid;

    /// The forbidden set of a path that meets no trap.
    fn empty_forbid(&self) -> Forbid;

    /// `Pr(P)` of a path with this forbidden set (an entry the model has not got names no
    /// trap; a set of another kind is never blocked).
    fn survival(&self, forbid: &Forbid) -> f64;

    /// Checks that `forbid` is one of this model's sets: of its kind, with entries it has.
    fn check(&self, forbid: &Forbid) -> Result<()>;

    /// `Pr(every path of these sets survives)`, for sets this model made (the quantity of the
    /// paper's inclusion–exclusion formula, section III).
    fn all_survive(&self, sets: &[&Forbid]) -> f64;

    /// Samples one realisation and lists the traps in effect (for drawing).
    fn sample_realisation(&self, graph: &Graph, rng: &mut dyn RngCore) -> Vec<ActiveTrap>;

    /// The planner's per-vertex risk charge, `−ln(1 − p)` of each trap (or the expected
    /// `−ln(1 − p ℓ)` of each hazard) spread over the vertices it covers; `None` when the model
    /// has no such lists (variable-disc).
    fn risk_charge(&self, graph: &Graph) -> Option<Vec<f64>>;
}

/// The error for a set of another model's kind.
pub(super) fn wrong_kind(model: &dyn Model, forbid: &Forbid) -> Error {
    Error::input(
        "<forbidden set>",
        "",
        format!(
            "a set of the {} model given to the {} model",
            forbid.model_name(),
            model.name()
        ),
    )
}

/// Checks that every id is below `count` (`kind`: "trap" or "shape").
pub(super) fn check_ids(ids: &[u32], count: usize, kind: &str) -> Result<()> {
    match ids.iter().find(|&&t| t as usize >= count) {
        Some(t) => Err(Error::input(
            "<forbidden set>",
            "",
            format!("{kind} {t} is out of range (the model has {count})"),
        )),
        None => Ok(()),
    }
}

/// The sorted union of the sets' ids.
pub(super) fn union(sets: &[&Forbid]) -> Vec<u32> {
    let mut ids: Vec<u32> = sets.iter().flat_map(|f| f.ids().iter().copied()).collect();
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// `−ln(1 − p)` of each shape spread over its vertices, added to `c`.
pub(super) fn spread(c: &mut [f64], vs: &[u32], p: f64) {
    if vs.is_empty() {
        return;
    }
    let w = (-(-p.min(1.0 - 1e-12)).ln_1p()) / vs.len() as f64;
    vs.iter().for_each(|&v| c[v as usize] += w);
}
