//! The paper's experiment (section VI) as a library, for `ksurv bench paper`.
//!
//! It exists so that the paper's Table I and Figure 6 can be recomputed with ksurv's own code in
//! one call, and ksurv's default planner compared with the paper's method rows on the same
//! environments. The tables' formatting, and the paper's own figures beside them, are the
//! CLI's (`ksurv bench paper`).
//!
//! # Seeding
//! Repetition `r` (0-based) of a run with seed `s` uses the environment
//! [`paper::environment(s + r, 5, k)`](crate::paper::environment) (its layout and traps do not
//! depend on `k`) and the planner seed `s + r` for every row and every `k`. Nothing else is
//! random, so the `Survive_k` columns are the same on every machine and for any thread count.
//!
//! # Sharing generation (and honest timings)
//! Generation depends only on the environment, the generator, `w`, the seed and whether the
//! local search is joint (which adds risk-aware candidates), so it is run once per (repetition,
//! generator, joint) with [`prepare`] and the candidates are reused by every row and `k` with
//! that key; likewise the pairwise Fréchet matrix of the remote-* rows is computed once per
//! (repetition, generator). The *measured* wall time of the generation is
//! reported as the generation phase of every row that uses it, and the measured time of the
//! matrix is added to the selection phase of every remote-* row, so each row's phase times are
//! those a standalone [`plan`](crate::plan::heuristic::plan) would report. Tasks run in parallel
//! with rayon, and results are collected by index.
//!
//! # Units (splitting a sweep)
//! One (repetition, generation key) is a [`Unit`]: it holds everything that unit's rows compute,
//! and depends on nothing outside it. [`run_units`] runs any subset of the units (for
//! `ksurv bench paper --shard I/N`), and the tables are [`summarise`]d from the trials of all
//! units, whichever machine or process ran them.

use crate::eval::survive_k;
use crate::graph::VertexId;
use crate::paper;
use crate::plan::generate::Generator;
use crate::plan::heuristic::{plan_prepared, prepare, HeuristicOptions};
use crate::plan::improve::Mode;
use crate::plan::select::{distance_matrix, Selector};
use crate::Result;
use rayon::prelude::*;
use std::time::Instant;

/// Number of robots of the paper's experiment.
pub const N: usize = 5;
/// The values of `k` of the paper's experiment.
pub const KS: [usize; 4] = [1, 2, 3, 4];
/// Names of the timed phases, in order.
pub const PHASES: [&str; 4] = ["generation", "selection", "replacement", "improvement"];

/// One method row: generator, selection and local search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Candidate generator.
    pub generator: Generator,
    /// Initial selection.
    pub selector: Selector,
    /// Local search.
    pub mode: Mode,
    /// `true` for ksurv's own default, `false` for the paper's rows.
    pub ours: bool,
}

impl Row {
    /// A name such as `penalty + first-n`, with ` + joint (ksurv default)` for ours (never a comma,
    /// so it is a plain CSV field).
    ///
    /// ```
    /// let rows = ksurv::experiment::rows();
    /// assert_eq!(rows[0].name(), "random-tree + random");
    /// assert_eq!(rows[11].name(), "penalty + first-n + joint (ksurv default)");
    /// ```
    pub fn name(&self) -> String {
        let base = format!("{} + {}", self.generator.name(), self.selector.name());
        if self.ours {
            format!("{base} + joint (ksurv default)")
        } else {
            base
        }
    }

    /// The planner options of this row for a seed: `w = 100`, `T = 3`.
    pub fn options(&self, seed: u64) -> HeuristicOptions {
        if self.ours {
            HeuristicOptions {
                seed,
                ..Default::default()
            }
        } else {
            HeuristicOptions {
                generate: self.generator,
                select: self.selector,
                improve: self.mode,
                seed,
                ..Default::default()
            }
        }
    }
}

/// The 12 rows: the paper's 11 (random-tree × {random, remote-clique, remote-edge,
/// remote-pseudoforest, survivability}, penalty × {the same five, first-n}, all with
/// [`Mode::Paper`]) and ksurv's default ([`HeuristicOptions::default`]) last.
///
/// ```
/// let rows = ksurv::experiment::rows();
/// assert_eq!(rows.len(), 12);
/// assert_eq!(rows.iter().filter(|r| r.ours).count(), 1);
/// ```
pub fn rows() -> Vec<Row> {
    let five = [
        Selector::Random,
        Selector::RemoteClique,
        Selector::RemoteEdge,
        Selector::RemotePseudoforest,
        Selector::Survivability,
    ];
    let penalty = HeuristicOptions::default().generate;
    let mut out: Vec<Row> = five
        .iter()
        .map(|&s| Row {
            generator: Generator::RandomTree,
            selector: s,
            mode: Mode::Paper,
            ours: false,
        })
        .collect();
    out.extend(five.iter().map(|&s| Row {
        generator: penalty,
        selector: s,
        mode: Mode::Paper,
        ours: false,
    }));
    out.push(Row {
        generator: penalty,
        selector: Selector::FirstN,
        mode: Mode::Paper,
        ours: false,
    });
    let d = HeuristicOptions::default();
    out.push(Row {
        generator: d.generate,
        selector: d.select,
        mode: d.improve,
        ours: true,
    });
    out
}

/// One plan of the experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Repetition index (0-based).
    pub rep: usize,
    /// Index into [`rows`].
    pub row: usize,
    /// Survivability parameter.
    pub k: usize,
    /// Milliseconds of the phases [`PHASES`].
    pub ms: [f64; 4],
    /// `Survive_k` after selection, replacement and improvement.
    pub survive: [f64; 3],
    /// The final paths.
    pub paths: Vec<Vec<VertexId>>,
}

/// Settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Number of repetitions.
    pub reps: usize,
    /// Base seed: repetition `r` uses `seed + r`.
    pub seed: u64,
    /// Candidates `w` (the paper: 100).
    pub candidates: usize,
}

impl Default for Setup {
    fn default() -> Self {
        Setup {
            reps: 10,
            seed: 1,
            candidates: 100,
        }
    }
}

/// The generation keys: (generator, joint local search), in the order of the first row of
/// [`rows`] that uses each. Joint mode adds risk-aware candidates, so ksurv's default row has a
/// key of its own: `[(random-tree, false), (penalty, false), (penalty, true)]`.
pub fn generation_keys() -> Vec<(Generator, bool)> {
    let mut g: Vec<(Generator, bool)> = Vec::new();
    for r in &rows() {
        if !g.contains(&key(r)) {
            g.push(key(r));
        }
    }
    g
}

fn key(r: &Row) -> (Generator, bool) {
    (r.generator, r.mode == Mode::Joint)
}

/// Number of units of a run with `reps` repetitions: one per (repetition, generation key).
///
/// ```
/// assert_eq!(ksurv::experiment::unit_count(10), 30);
/// ```
pub fn unit_count(reps: usize) -> usize {
    reps * generation_keys().len()
}

/// One unit of work: one repetition × one generation key (see [`generation_keys`]), that is the
/// generation (and distance matrix) shared by the rows with that key, and their plans for every
/// `k`. Unit `index` is repetition `index / G`, key `index % G` (`G` keys): the order of an
/// unsplit run, and the numbering of `ksurv bench paper --shard`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// Index in the run's order.
    pub index: usize,
    /// Repetition (0-based).
    pub rep: usize,
    /// The generator of this unit's rows.
    pub generator: Generator,
    /// Whether the rows use the joint local search (and so risk-aware candidates).
    pub joint: bool,
    /// Wall-clock milliseconds of the whole unit.
    pub ms: f64,
    /// The plans, ordered by (row, k).
    pub trials: Vec<Trial>,
}

/// The (row, k) pairs of unit `index`, ordered by row then k: the trials that unit must hold.
pub fn unit_plans(index: usize) -> Vec<(usize, usize)> {
    let keys = generation_keys();
    let want = keys[index % keys.len()];
    rows()
        .iter()
        .enumerate()
        .filter(|(_, r)| key(r) == want)
        .flat_map(|(row, _)| KS.iter().map(move |&k| (row, k)))
        .collect()
}

/// Runs the units whose index `select` accepts (of [`unit_count`]`(setup.reps)`), in parallel.
/// `progress(done, total)` is called after each plan and `on_unit` after each unit (both from
/// worker threads, `on_unit` in completion order); an error from `on_unit` stops the run. Units
/// are returned ordered by index. A unit's results depend only on `setup` and its index, never
/// on which other units run or on the thread count (timings aside).
pub fn run_units(
    setup: &Setup,
    select: &(dyn Fn(usize) -> bool + Sync),
    progress: &(dyn Fn(usize, usize) + Sync),
    on_unit: &(dyn Fn(&Unit) -> Result<()> + Sync),
) -> Result<Vec<Unit>> {
    let rows = rows();
    let keys = generation_keys();
    let selected: Vec<usize> = (0..unit_count(setup.reps)).filter(|&u| select(u)).collect();
    let total: usize = selected.iter().map(|&u| unit_plans(u).len()).sum();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let seed_of = |rep: usize| setup.seed.wrapping_add(rep as u64);
    selected
        .into_par_iter()
        .map(|index| {
            let start = Instant::now();
            let (rep, (generate, joint)) = (index / keys.len(), keys[index % keys.len()]);
            let problem = paper::environment(seed_of(rep), N, 1);
            let plans = unit_plans(index);

            // Generation and distance matrices, once for the unit.
            let opts = HeuristicOptions {
                generate,
                improve: if joint { Mode::Joint } else { Mode::Paper },
                candidates: setup.candidates,
                seed: seed_of(rep),
                ..Default::default()
            };
            let prepared = prepare(&problem, &opts)?;
            let needs_matrix = plans.iter().any(|&(row, _)| {
                matches!(
                    rows[row].selector,
                    Selector::RemoteClique | Selector::RemoteEdge | Selector::RemotePseudoforest
                )
            });
            let t = Instant::now();
            let matrices: Vec<Vec<f64>> = if needs_matrix {
                prepared
                    .candidates
                    .iter()
                    .map(|c| {
                        distance_matrix(
                            &problem.map.graph,
                            &c.iter().map(|c| c.path.clone()).collect::<Vec<_>>(),
                        )
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let matrix_ms = (t.elapsed().as_secs_f64() * 1e6).round() / 1e3;

            // Plans, one task per (row, k).
            let trials = plans
                .into_par_iter()
                .map(|(row, k)| {
                    let opts = HeuristicOptions {
                        candidates: setup.candidates,
                        ..rows[row].options(seed_of(rep))
                    };
                    let matrices =
                        (!matrices.is_empty()).then_some((matrices.as_slice(), matrix_ms));
                    let out = plan_prepared(&problem, k, &opts, prepared.clone(), matrices)?;
                    let ms = [
                        out.phases[0].ms,
                        out.phases[1].ms,
                        out.phases[2].ms,
                        out.phases[3].ms,
                    ];
                    let s = |j: usize| out.phases[j].survivability.unwrap_or(f64::NAN);
                    let survive = [s(1), s(2), survive_k(&out.evaluation.distribution, k)];
                    progress(
                        done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                        total,
                    );
                    Ok(Trial {
                        rep,
                        row,
                        k,
                        ms,
                        survive,
                        paths: out.paths,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            let unit = Unit {
                index,
                rep,
                generator: generate,
                joint,
                ms: (start.elapsed().as_secs_f64() * 1e6).round() / 1e3,
                trials,
            };
            on_unit(&unit)?;
            Ok(unit)
        })
        .collect()
}

/// Runs the experiment: every unit (repetition, row and `k`). `progress(done, total)` is called
/// after each plan (from worker threads). Trials are returned ordered by (repetition, row, k).
///
/// ```
/// use ksurv::experiment::{run, Setup};
/// let trials = run(&Setup { reps: 1, seed: 1, candidates: 4 }, &|_, _| {}).unwrap();
/// assert_eq!(trials.len(), 12 * 4);
/// assert!(trials.iter().all(|t| t.survive[2] >= t.survive[1] - 1e-12));
/// ```
pub fn run(setup: &Setup, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<Vec<Trial>> {
    let units = run_units(setup, &|_| true, progress, &|_| Ok(()))?;
    let mut trials: Vec<Trial> = units.into_iter().flat_map(|u| u.trials).collect();
    trials.sort_by_key(|t| (t.rep, t.row, t.k));
    Ok(trials)
}

/// Means of one (row, k) over the repetitions.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Index into [`rows`].
    pub row: usize,
    /// Survivability parameter.
    pub k: usize,
    /// Number of repetitions averaged.
    pub reps: usize,
    /// Mean milliseconds of [`PHASES`], then of the total.
    pub ms: [f64; 5],
    /// Mean `Survive_k` after selection, replacement and improvement.
    pub survive: [f64; 3],
}

/// Averages trials per (row, k), summing in repetition order; ordered by k, then row.
pub fn summarise(trials: &[Trial]) -> Vec<Summary> {
    let mut out = Vec::new();
    for &k in &KS {
        for row in 0..rows().len() {
            let mut ts: Vec<&Trial> = trials.iter().filter(|t| t.k == k && t.row == row).collect();
            if ts.is_empty() {
                continue;
            }
            ts.sort_by_key(|t| t.rep);
            let m = ts.len() as f64;
            let mut ms = [0.0; 5];
            let mut survive = [0.0; 3];
            for t in &ts {
                for j in 0..4 {
                    ms[j] += t.ms[j];
                }
                ms[4] += t.ms.iter().sum::<f64>();
                for j in 0..3 {
                    survive[j] += t.survive[j];
                }
            }
            ms.iter_mut().for_each(|x| *x /= m);
            survive.iter_mut().for_each(|x| *x /= m);
            out.push(Summary {
                row,
                k,
                reps: ts.len(),
                ms,
                survive,
            });
        }
    }
    out
}
