//! One file per subcommand, plus the shared problem loading of [`common`].

pub mod bench;
pub mod common;
pub mod defend;
pub mod demo;
pub mod eval;
pub mod output;
pub mod pictures;
pub mod plan;
pub mod progress;
pub mod render;
pub mod serve;
pub mod trap_flags;
