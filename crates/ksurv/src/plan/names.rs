//! The planner options' names: [`Display`](std::fmt::Display) and [`FromStr`] for
//! [`Generator`], [`Selector`] and [`Mode`] (the documented names, as in outputs and CLI flags),
//! and, with the `clap` feature, clap's `ValueEnum` so that a command line
//! takes the library's enums as they are.

use super::generate::Generator;
use super::improve::Mode;
use super::select::Selector;
use std::fmt;
use std::str::FromStr;

/// The factor of [`Generator::Penalty`] when it is named without one (and the default
/// generator's).
pub const DEFAULT_PENALTY_FACTOR: f64 = 2.0;

/// A name that is not one of an option's values.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{got}` (expected one of: {})", expected.join(", "))]
pub struct UnknownName {
    /// The option (`generator`, `selector`, `local search`).
    pub what: &'static str,
    /// The name given (at most 40 characters of it).
    pub got: String,
    /// The names accepted.
    pub expected: &'static [&'static str],
}

/// Each variant with its name and its one-line description.
trait Named: Sized + Copy + 'static {
    const WHAT: &'static str;
    const NAMES: &'static [&'static str];
    fn all() -> &'static [Self];
    fn help(&self) -> &'static str;
    fn label(&self) -> &'static str;

    fn parse(s: &str) -> Result<Self, UnknownName> {
        Self::all()
            .iter()
            .find(|v| v.label() == s)
            .copied()
            .ok_or_else(|| UnknownName {
                what: Self::WHAT,
                got: crate::error::excerpt(s),
                expected: Self::NAMES,
            })
    }
}

impl Named for Generator {
    const WHAT: &'static str = "generator";
    const NAMES: &'static [&'static str] = &["random-tree", "penalty", "k-shortest"];
    fn all() -> &'static [Self] {
        &[
            Generator::RandomTree,
            Generator::Penalty {
                factor: DEFAULT_PENALTY_FACTOR,
            },
            Generator::KShortest,
        ]
    }
    fn help(&self) -> &'static str {
        match self {
            Generator::RandomTree => "Uniform random spanning trees (Wilson)",
            Generator::Penalty { .. } => "Iterative penalty method",
            Generator::KShortest => "Yen's k shortest loopless paths",
        }
    }
    fn label(&self) -> &'static str {
        self.name()
    }
}

impl Named for Selector {
    const WHAT: &'static str = "selector";
    const NAMES: &'static [&'static str] = &[
        "random",
        "first-n",
        "remote-clique",
        "remote-edge",
        "remote-pseudoforest",
        "survivability",
    ];
    fn all() -> &'static [Self] {
        &[
            Selector::Random,
            Selector::FirstN,
            Selector::RemoteClique,
            Selector::RemoteEdge,
            Selector::RemotePseudoforest,
            Selector::Survivability,
        ]
    }
    fn help(&self) -> &'static str {
        match self {
            Selector::Random => "Uniformly at random",
            Selector::FirstN => "The first n generated",
            Selector::RemoteClique => "Max sum of pairwise Fréchet distances",
            Selector::RemoteEdge => "Max min pairwise Fréchet distance",
            Selector::RemotePseudoforest => "Max sum of nearest-neighbour Fréchet distances",
            Selector::Survivability => "Erickson & LaValle survivability",
        }
    }
    fn label(&self) -> &'static str {
        self.name()
    }
}

impl Mode {
    /// The name used in outputs and CLI flags: `joint` or `paper`.
    ///
    /// ```
    /// assert_eq!(ksurv::plan::improve::Mode::Joint.name(), "joint");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Joint => "joint",
            Mode::Paper => "paper",
        }
    }
}

impl Named for Mode {
    const WHAT: &'static str = "local search";
    const NAMES: &'static [&'static str] = &["joint", "paper"];
    fn all() -> &'static [Self] {
        &[Mode::Joint, Mode::Paper]
    }
    fn help(&self) -> &'static str {
        match self {
            Mode::Joint => "ksurv's joint moves of coinciding paths (default)",
            Mode::Paper => "The paper's one-path-at-a-time procedure",
        }
    }
    fn label(&self) -> &'static str {
        self.name()
    }
}

macro_rules! names {
    ($($t:ty),*) => {$(
        impl $t {
            /// A one-line description, as command lines show it beside the name.
            pub fn description(&self) -> &'static str {
                self.help()
            }
        }

        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.label())
            }
        }

        impl FromStr for $t {
            type Err = UnknownName;
            fn from_str(s: &str) -> Result<Self, UnknownName> {
                <$t as Named>::parse(s)
            }
        }

        #[cfg(feature = "clap")]
        impl clap::ValueEnum for $t {
            fn value_variants<'a>() -> &'a [Self] {
                <$t as Named>::all()
            }
            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.label()).help(self.help()))
            }
        }
    )*};
}

names!(Generator, Selector, Mode);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        assert_eq!(Selector::FirstN.description(), "The first n generated");
        for g in Generator::all() {
            assert_eq!(g.to_string().parse::<Generator>().as_ref(), Ok(g));
        }
        for s in Selector::all() {
            assert_eq!(s.to_string().parse::<Selector>().as_ref(), Ok(s));
        }
        for m in Mode::all() {
            assert_eq!(m.to_string().parse::<Mode>().as_ref(), Ok(m));
        }
        assert_eq!(
            "penalty".parse::<Generator>(),
            Ok(Generator::Penalty { factor: 2.0 })
        );
        assert_eq!(
            "fancy".parse::<Mode>().unwrap_err().to_string(),
            "unknown local search `fancy` (expected one of: joint, paper)"
        );
    }
}
