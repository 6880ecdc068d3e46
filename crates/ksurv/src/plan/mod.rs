//! Planning (paper section V): the heuristic pipeline of Algorithm 1 and the complete search.
//!
//! * [`exact`]: the complete algorithm of section V.A, generalised.

pub mod exact;
