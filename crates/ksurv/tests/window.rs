//! The window sweep (`eval::window`) against the subset-transform evaluator and against the
//! enumeration of every trap realisation, on seeded random instances; and `evaluate`'s choice
//! of evaluator.

use ksurv::eval::exact::ExactEvaluator;
use ksurv::eval::window::{distribution, plan_sweep};
use ksurv::eval::{evaluate, Evaluator, Method};
use ksurv::traps::{FixedTraps, Forbid, TrapModel, VariableTraps};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// A random instance: `m` classes, traps whose member classes are mostly near each other in a
/// hidden order (so that some order has a narrow window), a few spanning anywhere.
struct Instance {
    model: TrapModel,
    forbids: Vec<Forbid>,
    weights: Vec<usize>,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "forbids {:?}, weights {:?}", self.forbids, self.weights)
    }
}

fn member_sets(rng: &mut ChaCha8Rng, m: usize, traps: usize) -> Vec<Vec<u32>> {
    let mut hidden: Vec<u32> = (0..m as u32).collect();
    hidden.shuffle(rng);
    (0..traps)
        .map(|_| {
            let mut set: Vec<u32> = if rng.random_bool(0.15) {
                (0..m as u32).filter(|_| rng.random_bool(0.3)).collect()
            } else {
                let at = rng.random_range(0..m);
                let span = rng.random_range(1..=3usize);
                (at..(at + span).min(m))
                    .filter(|_| rng.random_bool(0.8))
                    .map(|i| hidden[i])
                    .collect()
            };
            set.sort_unstable();
            set
        })
        .collect()
}

fn fixed_instance(seed: u64, m: usize) -> Instance {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nt = rng.random_range(1..=3 * m);
    let sets = member_sets(&mut rng, m, nt);
    let uniform = rng.random_bool(0.5);
    let p0 = rng.random_range(0.01..0.6);
    let ps: Vec<f64> = (0..nt)
        .map(|_| match (uniform, rng.random_range(0..20)) {
            (true, _) => p0,
            (false, 0) => 1.0,
            (false, 1) => 0.0,
            _ => rng.random_range(0.01..0.9),
        })
        .collect();
    let model = TrapModel::Fixed(
        FixedTraps::new((0..nt).map(|t| (vec![t as u32], ps[t])).collect(), nt).unwrap(),
    );
    let forbids = (0..m)
        .map(|c| {
            Forbid::Fixed(
                (0..nt as u32)
                    .filter(|&t| sets[t as usize].contains(&(c as u32)))
                    .collect(),
            )
        })
        .collect();
    let weights = (0..m).map(|_| rng.random_range(1..=3)).collect();
    Instance {
        model,
        forbids,
        weights,
    }
}

fn variable_instance(seed: u64, m: usize) -> Instance {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nt = rng.random_range(1..=2 * m);
    // Each trap: up to 3 exclusive shapes, each blocking a random subset of the trap's classes.
    let mut traps = Vec::new();
    let mut shape_sets: Vec<Vec<u32>> = Vec::new();
    for set in member_sets(&mut rng, m, nt) {
        let shapes = rng.random_range(1..=3);
        let mut left = 1.0f64;
        let mut list = Vec::new();
        for _ in 0..shapes {
            let p = rng.random_range(0.0..left.max(1e-9)) * 0.9;
            left -= p;
            let s: Vec<u32> = set
                .iter()
                .copied()
                .filter(|_| rng.random_bool(0.7))
                .collect();
            let id = shape_sets.len() as u32;
            shape_sets.push(s);
            list.push((vec![id], p));
        }
        traps.push(list);
    }
    let ns = shape_sets.len();
    let model = TrapModel::Variable(VariableTraps::new(traps, ns).unwrap());
    let forbids = (0..m)
        .map(|c| {
            Forbid::Variable(
                (0..ns as u32)
                    .filter(|&s| shape_sets[s as usize].contains(&(c as u32)))
                    .collect(),
            )
        })
        .collect();
    let weights = (0..m).map(|_| rng.random_range(1..=2)).collect();
    Instance {
        model,
        forbids,
        weights,
    }
}

fn subset(inst: &Instance) -> Vec<f64> {
    let mut ev = ExactEvaluator::with_weights(&inst.model, inst.weights.clone()).unwrap();
    for (i, f) in inst.forbids.iter().enumerate() {
        ev.set_path(i, Arc::new(f.clone()));
    }
    ev.distribution()
}

fn window(inst: &Instance) -> (Vec<f64>, usize) {
    let classes: Vec<&Forbid> = inst.forbids.iter().collect();
    let sweep = plan_sweep(&inst.model, &classes, &inst.weights, None).unwrap();
    let d = distribution(&inst.model, &classes, &inst.weights, &sweep).unwrap();
    (d, sweep.width)
}

/// Every realisation of the fixed traps (at most 2^14).
fn brute_force(inst: &Instance) -> Vec<f64> {
    let TrapModel::Fixed(f) = &inst.model else {
        unreachable!()
    };
    let nt = f.p.len();
    let n: usize = inst.weights.iter().sum();
    let mut d = vec![0.0; n + 1];
    for r in 0u32..1 << nt {
        let pr: f64 = (0..nt)
            .map(|t| {
                if r >> t & 1 == 1 {
                    f.p[t]
                } else {
                    1.0 - f.p[t]
                }
            })
            .product();
        let alive: usize = inst
            .forbids
            .iter()
            .zip(&inst.weights)
            .filter(|(fb, _)| {
                let Forbid::Fixed(ids) = fb else {
                    unreachable!()
                };
                ids.iter().all(|&t| r >> t & 1 == 0)
            })
            .map(|(_, &w)| w)
            .sum();
        d[alive] += pr;
    }
    d
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str, inst: &Instance) {
    assert_eq!(a.len(), b.len(), "{what}: lengths; {inst:?}");
    for (j, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol,
            "{what}: d[{j}] = {x} vs {y}; {inst:?}"
        );
    }
}

#[test]
fn window_sweep_matches_the_subset_transform_on_200_instances() {
    let mut widths = Vec::new();
    for seed in 0..200u64 {
        let m = 1 + (seed as usize % 20);
        let inst = if seed % 4 == 3 {
            variable_instance(seed, m.min(14))
        } else {
            fixed_instance(seed, m)
        };
        let (got, width) = window(&inst);
        assert_close(&got, &subset(&inst), 1e-12, &format!("seed {seed}"), &inst);
        let total: f64 = got.iter().sum();
        assert!((total - 1.0).abs() < 1e-12, "seed {seed}: sums to {total}");
        widths.push(width);
    }
    println!("widths: {widths:?}");
}

#[test]
fn window_sweep_matches_every_realisation() {
    for seed in 1000..1060u64 {
        let mut inst = fixed_instance(seed, 1 + seed as usize % 6);
        // Keep the enumeration small.
        let TrapModel::Fixed(f) = &inst.model else {
            unreachable!()
        };
        if f.p.len() > 12 {
            continue;
        }
        inst.weights.iter_mut().for_each(|w| *w = 1 + *w % 2);
        let (got, _) = window(&inst);
        assert_close(
            &got,
            &brute_force(&inst),
            1e-12,
            &format!("seed {seed}"),
            &inst,
        );
    }
}

/// `n` paths in a row on a line graph's traps: trap `i` blocks paths `i .. i + span`.
fn banded(n: usize, span: usize, p: f64) -> (TrapModel, Vec<Forbid>) {
    let nt = n + span;
    let model = TrapModel::Fixed(
        FixedTraps::new((0..nt).map(|t| (vec![t as u32], p)).collect(), nt).unwrap(),
    );
    let forbids = (0..n)
        .map(|c| {
            Forbid::Fixed(
                ((c + 1).saturating_sub(span)..=c)
                    .map(|t| t as u32)
                    .collect(),
            )
        })
        .collect();
    (model, forbids)
}

#[test]
fn a_scrambled_band_is_found_and_evaluated_exactly() {
    // 60 paths, each trap blocking 4 consecutive ones, listed in a scrambled order: the
    // reverse Cuthill–McKee order recovers a window of 4; the result is checked against the
    // closed form of a chain: dynamic programming over "last trap state" by hand is the
    // window sweep itself, so compare with the identity order instead.
    let (model, mut forbids) = banded(60, 4, 0.05);
    let weights = vec![1; 60];
    let identity: Vec<&Forbid> = forbids.iter().collect();
    let sweep = plan_sweep(&model, &identity, &weights, None).unwrap();
    let want = distribution(&model, &identity, &weights, &sweep).unwrap();
    assert!(sweep.width <= 4, "identity width {}", sweep.width);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    forbids.shuffle(&mut rng);
    let scrambled: Vec<&Forbid> = forbids.iter().collect();
    let sweep = plan_sweep(&model, &scrambled, &weights, None).unwrap();
    assert!(sweep.width <= 6, "width after reordering {}", sweep.width);
    let got = distribution(&model, &scrambled, &weights, &sweep).unwrap();
    for (x, y) in got.iter().zip(&want) {
        assert!((x - y).abs() < 1e-12);
    }
}

#[test]
fn evaluate_picks_an_exact_method_or_says_it_did_not() {
    use ksurv::graph::Graph;
    // A star: robot i goes from the centre to leaf i, trap i on leaf i.
    let n = 40;
    let coords: Vec<[f64; 2]> = (0..=n).map(|i| [i as f64, 0.0]).collect();
    let edges: Vec<(u32, u32, f64)> = (1..=n as u32).map(|i| (0, i, 1.0)).collect();
    let g = Graph::from_edges(coords, &edges);
    let paths: Vec<Vec<u32>> = (1..=n as u32).map(|i| vec![0, i]).collect();
    let local = TrapModel::Fixed(
        FixedTraps::new((1..=n as u32).map(|i| (vec![i], 0.1)).collect(), n + 1).unwrap(),
    );
    let e = evaluate(&local, &g, &paths, 20, Method::Exact).unwrap();
    assert_eq!(e.evaluator, Evaluator::WindowSweep);
    assert!(e.confidence_interval.is_none());
    // Binomial(40, 0.9) at 40: 0.9^40.
    assert!((e.distribution[n] - 0.9f64.powi(n as i32)).abs() < 1e-14);
    // Every trap on every leaf pair (i, i + 20): width 40 over 40 paths, no exact method fits.
    let wide = TrapModel::Fixed(
        FixedTraps::new(
            (1..=n as u32)
                .flat_map(|i| {
                    (1..=n as u32)
                        .filter(move |&j| j > i)
                        .map(move |j| (vec![i, j], 0.001))
                })
                .collect(),
            n + 1,
        )
        .unwrap(),
    );
    let e = evaluate(&wide, &g, &paths, 20, Method::Exact).unwrap();
    assert_eq!(e.evaluator, Evaluator::MonteCarlo);
    assert!(!e.evaluator.is_exact());
    let [lo, hi] = e.confidence_interval.unwrap();
    assert!(lo <= e.survive_k(20) && e.survive_k(20) <= hi);
    // Few distinct paths: the subset transform.
    let e = evaluate(&local, &g, &paths[..5], 2, Method::Exact).unwrap();
    assert_eq!(e.evaluator, Evaluator::SubsetTransform);
}
