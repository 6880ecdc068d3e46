//! # ksurv
//!
//! Plans paths for `n` expendable robots through terrain with randomly placed traps, maximising
//! **k-survivability**: the probability that at least `k` robots arrive (the paper
//! "k-survivability: Diversity and survival of expendable robots").
//!
//! ```
//! use ksurv::{Method, Neighborhood, PlanOptions, Problem};
//!
//! // Three robots cross a 4 x 3 grid around a wall; traps are discs of radius 1.5, each
//! // present with probability 0.05. Plan for at least two arrivals.
//! let problem = Problem::builder()
//!     .grid(&["....", ".@@.", "...."], Neighborhood::Four)
//!     .disc_traps(1.5, 0.05)
//!     .robots(3, (0, 1), (3, 1))
//!     .k(2)
//!     .build()?;
//! let plan = problem.plan(&PlanOptions::default())?;
//! let eval = problem.evaluate(&plan.paths, Method::Exact)?;
//! assert_eq!(eval.distribution, plan.evaluation.distribution);
//! assert!(eval.survive_k(2) > 0.5);
//! # Ok::<(), ksurv::Error>(())
//! ```
//!
//! [`Problem::builder`] names vertices by id, grid cell, world coordinates or longitude and
//! latitude ([`VertexRef`]); [`Problem::from_file`] reads problem files (`docs/FORMATS.md`). Every
//! error is an [`Error`] that names its source and field.
//!
//! The crate reads like the paper: [`graph`] is the free space `G`, [`maps`] reads real map
//! formats into it, [`traps`] holds the trap models `M` and their forbidden sets, [`eval`]
//! computes the survivor distribution (exact: the subset transform, the window sweep or the
//! lattice; inclusion–exclusion; Monte Carlo), [`plan`] finds paths (the heuristic of
//! Algorithm 1 and the complete search), [`problem`] ties them together and parses the problem
//! and paths files, and [`defend`] solves the reverse problem: placing hazards against a team.
//!
//! # Features
//!
//! * `osm` (default): OpenStreetMap maps.
//! * `ros` (default): ROS `map_server` occupancy grids, and PNG/PGM risk rasters (the `raster`
//!   trap model).
//! * `clap`: clap's `ValueEnum` for the planner's option enums, for command-line tools.
//!
//! Without them the crate reads MovingAI and inline grids and explicit graphs only, and pulls
//! in no map-format or image dependency.
#![forbid(missing_docs)]
#![forbid(unsafe_code)]
// Index loops over parallel arrays (masks, signatures, slots) read more clearly than zips here.
#![allow(clippy::needless_range_loop)]

pub mod defend;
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
pub use eval::{Evaluation, Method};
pub use maps::{grid::Neighborhood, VertexRef};
pub use plan::exact::{ExactOptions, ExactOutcome};
pub use plan::heuristic::{HeuristicOptions as PlanOptions, PlanOutcome};
pub use problem::{PathError, Problem, ProblemBuilder};
