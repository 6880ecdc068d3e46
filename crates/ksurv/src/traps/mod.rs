//! Trap models `M` (paper section I.A; docs/FORMATS.md) and forbidden sets (paper
//! section III).
//!
//! A model is turned, once per map, into an index from vertices to the traps (or trap shapes)
//! that contain them. The forbidden set of a path is then the union of its vertices' lists:
//! `Forbid(P) = {i | P ∩ F_i ≠ ∅}`. Evaluation and planning only ever see forbidden sets.
//!
//! Every model is one module behind one interface, [`Model`] (in `model.rs`):
//!
//! * [`FixedTraps`] (`fixed.rs`): independent traps `(F_i, p_i)`; the `disc` model is one trap
//!   per vertex.
//! * [`VariableTraps`] (`variable.rs`): independent variable traps, each a list of exclusive
//!   shapes `(F_ij, p_ij)`.
//! * [`VariableDisc`] (`variable_disc.rs`): the `variable-disc` model, kept implicit.
//! * [`Composite`] (`composite.rs`): several of these at once, and hazards whose lethality
//!   falls with distance ([`hazard`]), all independent.
//!
//! [`TrapModel`] holds one of them; [`TrapModel::model`] is the one place that tells them
//! apart. [`TrapModel::bind`] checks sets against their model (in `forbid.rs`); [`Csr`] holds
//! the indexes (in `csr.rs`); the geometry of discs is in `disc.rs`.

pub mod composite;
mod csr;
pub mod disc;
mod fixed;
mod forbid;
pub mod hazard;
mod model;
mod nearest;
mod variable;
mod variable_disc;

pub use composite::{Composite, CompositeForbid};
pub use csr::Csr;
pub use fixed::{FixedTraps, Membership};
pub use forbid::{Bound, Forbid, ForbidScratch};
pub use model::Model;
pub use variable::VariableTraps;
pub use variable_disc::VariableDisc;

use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use forbid::union_of_rows;
use rand::Rng;

/// Distance tolerance of disc membership, in map units (docs/FORMATS.md).
pub const DISC_TOLERANCE: f64 = 1e-9;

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
    /// The model behind the enum, through its interface.
    pub fn model(&self) -> &dyn Model {
        match self {
            TrapModel::Fixed(f) => f,
            TrapModel::Variable(v) => v,
            TrapModel::VariableDisc(m) => m,
            TrapModel::Composite(c) => &**c,
        }
    }

    /// Samples one realisation of the model and lists the traps in effect (for drawing).
    pub fn sample_realisation<R: Rng>(&self, graph: &Graph, rng: &mut R) -> Vec<ActiveTrap> {
        self.model().sample_realisation(graph, rng)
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
        self.model().num_traps(graph)
    }

    /// The planner's per-vertex risk charge ([`Model::risk_charge`]).
    pub fn risk_charge(&self, graph: &Graph) -> Option<Vec<f64>> {
        self.model().risk_charge(graph)
    }
}
