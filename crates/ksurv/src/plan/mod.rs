//! Planning (paper section V): the heuristic pipeline of Algorithm 1 and the complete search.
//!
//! * [`generate`], [`select`], [`improve`]: the three phases of the heuristic (V.B);
//!   [`heuristic`] runs them in order (with private helpers: `pool`, the candidate pool's
//!   additions; `team`, one team's selection and local search; `anytime`, the polish and the restarts).
//! * [`exact`]: the complete algorithm of section V.A, generalised.
//! * [`plan_report`]: either planner, from options to a plan and its report (`run.rs`), the one
//!   path every front-end takes.
//! * [`safest`]: safest-route candidates (minimum trap union, Lagrangian mixes).
//! * [`beam`]: the union beam, a best-first search for the safest route on exact trap unions,
//!   and its unlimited form, a lower bound on any route's union for [`exact`].
//! * [`slide`]: step slides, an exact move on a route's trap union that shifts a stretch of it
//!   sideways by one step.
//! * [`paths`]: shortest-path utilities shared by all of them.
//! * [`score`]: fast exact scoring of local moves (uniform fixed traps).
//! * [`names`]: the options' names (`Display`, `FromStr`, clap's `ValueEnum`).

mod anytime;
pub mod beam;
pub mod exact;
mod gather;
pub mod generate;
pub mod heuristic;
pub mod improve;
pub mod names;
mod options;
pub mod paths;
mod pool;
pub mod rings;
mod run;
pub mod safest;
pub mod score;
pub mod select;
pub mod slide;
mod team;
#[cfg(test)]
mod test_grids;

pub use options::{time_limit, MAX_TIME_LIMIT_S};
pub use run::{heuristic_method, plan_report, Planned, Planner, INCUMBENT_SHARE};
