//! # ksurv
//!
//! Plans paths for `n` expendable robots through terrain with randomly placed traps, maximising
//! **k-survivability**: the probability that at least `k` robots arrive (the paper
//! "k-survivability: Diversity and survival of expendable robots").
//!
//! The crate reads like the paper: [`graph`] is the free space `G`, [`maps`] reads real map
//! formats into it, [`traps`] holds the trap models `M` and their forbidden sets, [`eval`]
//! computes the survivor distribution (exact, inclusion–exclusion, Monte Carlo) and
//! [`problem`] parses the problem and paths files of the SPEC.
#![forbid(missing_docs)]
#![forbid(unsafe_code)]
// Index loops over parallel arrays (masks, signatures, slots) read more clearly than zips here.
#![allow(clippy::needless_range_loop)]

pub mod error;
pub mod eval;
pub mod experiment;
pub mod graph;
pub mod maps;
pub mod paper;
pub mod plan;
pub mod problem;
pub mod progress;
pub mod report;
pub mod traps;

pub use error::{Error, Result};
