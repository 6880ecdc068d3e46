//! One file per subcommand, plus the shared problem loading of [`common`].

pub mod common;
pub mod eval;
pub mod plan;
