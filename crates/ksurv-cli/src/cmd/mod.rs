//! One file per subcommand, plus what they share: problem loading ([`common`]), atomic output
//! files and messages ([`output`]), pictures ([`pictures`]), progress lines ([`progress`]) and
//! the trap flags ([`trap_flags`]).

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
