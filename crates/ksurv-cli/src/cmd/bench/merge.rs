//! `ksurv bench merge FILES... --out DIR`: the outputs of `bench paper --out DIR` from the
//! `--jsonl` files of its shards. Refuses lines of different sweeps, a unit given twice and
//! missing units, and checks every path against its unit's environment, so a merged table is
//! always that of one whole, valid run.

use super::{jsonl, report};
use crate::cmd::output::note;
use clap::Args;
use ksurv::experiment;
use ksurv::Error;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `ksurv bench merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The `--jsonl` files of `ksurv bench paper --shard I/N` (all shards, any order).
    #[arg(required = true, value_name = "FILES")]
    pub files: Vec<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "paper-bench")]
    pub out: PathBuf,
}

/// `1, 3-5, 9` for a sorted list, cut after a few ranges.
fn ranges(xs: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < xs.len() {
        let mut j = i;
        while j + 1 < xs.len() && xs[j + 1] == xs[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            xs[i].to_string()
        } else {
            format!("{}-{}", xs[i], xs[j])
        });
        i = j + 1;
    }
    if parts.len() > 8 {
        let more = parts.len() - 8;
        parts.truncate(8);
        parts.push(format!("and {more} more ranges"));
    }
    parts.join(", ")
}

/// Checks the paths of each unit as it is read against the environment of its repetition,
/// exactly as `eval` checks a paths file: the robot's start and goal, and an edge at every step.
/// The environments of the last few repetitions are kept (a shard's lines come nearly in unit
/// order, so a repetition's units are close together).
#[derive(Default)]
struct Checker {
    envs: std::collections::VecDeque<(usize, ksurv::problem::Problem)>,
}

/// How many repetitions' environments [`Checker`] keeps.
const KEPT_ENVIRONMENTS: usize = 8;

impl Checker {
    fn check(
        &mut self,
        setup: &experiment::Setup,
        unit: &experiment::Unit,
        file: &str,
        line: usize,
    ) -> ksurv::Result<()> {
        let at = match self.envs.iter().position(|e| e.0 == unit.rep) {
            Some(at) => at,
            None => {
                if self.envs.len() == KEPT_ENVIRONMENTS {
                    self.envs.pop_front();
                }
                let seed = setup.seed.wrapping_add(unit.rep as u64);
                let env = ksurv::paper::environment(seed, experiment::N, 1);
                self.envs.push_back((unit.rep, env));
                self.envs.len() - 1
            }
        };
        let problem = &self.envs[at].1;
        for (j, t) in unit.trials.iter().enumerate() {
            for (i, path) in t.paths.iter().enumerate() {
                if let Err(e) = problem.check_path(i, path) {
                    return Err(Error::input(
                        file,
                        format!("line {line}: trials[{j}].paths[{i}]"),
                        format!("{e} (unit {}, repetition {})", unit.index, unit.rep),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Runs `ksurv bench merge`.
pub fn run(a: MergeArgs) -> anyhow::Result<ExitCode> {
    let mut first: Option<(String, usize, jsonl::Sweep)> = None;
    let mut seen: BTreeMap<usize, (String, usize)> = BTreeMap::new();
    let mut splits: BTreeSet<usize> = BTreeSet::new();
    let mut units = Vec::new();
    let mut checker = Checker::default();
    for file in &a.files {
        crate::cmd::output::input("shard file", file);
    }
    for file in &a.files {
        let name = file.display().to_string();
        jsonl::read(file, |line, mut l| -> ksurv::Result<()> {
            let at = |field: &str| format!("line {line}: {field}");
            match &first {
                None => first = Some((name.clone(), line, l.sweep.clone())),
                Some((f0, l0, s0)) => {
                    let (s, t) = (&l.sweep.setup, &s0.setup);
                    let differs = [
                        ("ksurv", l.sweep.ksurv.clone(), s0.ksurv.clone()),
                        ("reps", s.reps.to_string(), t.reps.to_string()),
                        ("seed", s.seed.to_string(), t.seed.to_string()),
                        (
                            "candidates",
                            s.candidates.to_string(),
                            t.candidates.to_string(),
                        ),
                    ];
                    if let Some((field, here, there)) = differs.iter().find(|d| d.1 != d.2) {
                        return Err(Error::input(
                            &name,
                            at(&format!("sweep.{field}")),
                            format!("{here} here but {there} in {f0} line {l0}: shards of different sweeps cannot be merged"),
                        ));
                    }
                }
            }
            if let Some((f0, l0)) = seen.get(&l.unit.index) {
                return Err(Error::input(
                    &name,
                    at("unit"),
                    format!(
                        "unit {} is also in {f0} line {l0} (a shard given twice?)",
                        l.unit.index
                    ),
                ));
            }
            seen.insert(l.unit.index, (name.clone(), line));
            splits.insert(l.shard.1);
            checker.check(&l.sweep.setup, &l.unit, &name, line)?;
            // Only repetition 0 is drawn (Figure 5); the tables need no paths, so the others
            // are dropped once checked and memory stays that of one line.
            if l.unit.rep != 0 {
                for t in &mut l.unit.trials {
                    t.paths = Vec::new();
                }
            }
            units.push(l.unit);
            Ok(())
        })?;
    }
    let Some((_, _, sweep)) = first else {
        return Err(Error::input(
            a.files[0].display(),
            "",
            format!("no units in any of the {} files", a.files.len()),
        )
        .into());
    };
    let count = experiment::unit_count(sweep.setup.reps);
    let missing: Vec<usize> = (0..count).filter(|u| !seen.contains_key(u)).collect();
    if !missing.is_empty() {
        let hint = match splits.iter().collect::<Vec<_>>()[..] {
            [&n] if n > 1 => {
                let shards: BTreeSet<usize> = missing.iter().map(|u| u % n).collect();
                let list: Vec<String> = shards.iter().map(|i| format!("{i}/{n}")).collect();
                format!(" (run shard {} again)", list.join(", "))
            }
            _ => String::new(),
        };
        return Err(Error::input(
            "<merge>",
            "unit",
            format!(
                "{} of the {count} units are missing: {}{hint}",
                missing.len(),
                ranges(&missing)
            ),
        )
        .into());
    }
    units.sort_by_key(|u| u.index);
    let busy: f64 = units.iter().map(|u| u.ms).sum::<f64>() / 1e3;
    note!(
        "ksurv bench merge: {count} units from {} files",
        a.files.len()
    );
    report::write(
        &a.out,
        &sweep.setup,
        &units,
        &format!(
            "merged by `ksurv bench merge` from {} files; the {count} units took {busy:.1} s of wall time, summed over units",
            a.files.len()
        ),
    )?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    #[test]
    fn ranges_are_short() {
        assert_eq!(super::ranges(&[1, 3, 4, 5, 9]), "1, 3-5, 9");
        let many: Vec<usize> = (0..40).map(|i| 2 * i).collect();
        assert!(super::ranges(&many).ends_with("and 32 more ranges"));
    }
}
