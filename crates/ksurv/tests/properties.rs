//! Property tests of the survivor distribution (proptest): it is a distribution, more traps never
//! help, `Survive_k` never rises with `k`, and nothing depends on the order of paths or traps.
//!
//! Models are built directly with the library's constructors on a 3x3 lattice of vertices, with
//! random traps (non-uniform and uniform fixed, explicit variable, variable-disc) and random paths
//! (vertex lists: survival depends only on a path's vertex set).

use ksurv::eval::{evaluate, exact::ExactEvaluator, inclusion_exclusion, Method};
use ksurv::graph::Graph;
use ksurv::traps::{FixedTraps, Forbid, TrapModel, VariableDisc, VariableTraps};
use proptest::prelude::*;
use std::sync::Arc;

const NV: u32 = 9;

type Fixed = Vec<(Vec<u32>, f64)>;
type Variable = Vec<Vec<(Vec<u32>, f64)>>;

fn lattice() -> Graph {
    let coords = (0..NV).map(|v| [(v % 3) as f64, (v / 3) as f64]).collect();
    let mut edges = Vec::new();
    for v in 0..NV {
        if v % 3 < 2 {
            edges.push((v, v + 1, 1.0));
        }
        if v + 3 < NV {
            edges.push((v, v + 3, 1.0));
        }
    }
    Graph::from_edges(coords, &edges)
}

fn prob() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 1 => Just(1.0), 6 => 0.0..1.0f64]
}

fn vertex_set() -> impl Strategy<Value = Vec<u32>> {
    prop::collection::vec(0..NV, 0..4)
}

fn fixed_trap() -> impl Strategy<Value = (Vec<u32>, f64)> {
    (vertex_set(), prob())
}

/// Fixed traps; half the time with one common `p` (the evaluator's integer-count path).
fn fixed_traps() -> impl Strategy<Value = Fixed> {
    (prop::collection::vec(fixed_trap(), 0..8), any::<bool>()).prop_map(|(mut ts, uniform)| {
        if uniform && !ts.is_empty() {
            let p = ts[0].1;
            ts.iter_mut().for_each(|t| t.1 = p);
        }
        ts
    })
}

/// One variable trap: 1–3 shapes whose probabilities sum to `total ≤ 1`.
fn variable_trap() -> impl Strategy<Value = Vec<(Vec<u32>, f64)>> {
    (
        prop::collection::vec((vertex_set(), 0.01..1.0f64), 1..4),
        prop_oneof![Just(1.0), 0.0..1.0f64],
    )
        .prop_map(|(shapes, total)| {
            let sum: f64 = shapes.iter().map(|s| s.1).sum();
            shapes
                .into_iter()
                .map(|(v, w)| (v, w / sum * total))
                .collect()
        })
}

fn variable_traps() -> impl Strategy<Value = Variable> {
    prop::collection::vec(variable_trap(), 0..5)
}

fn nonempty_variable_traps() -> impl Strategy<Value = Variable> {
    prop::collection::vec(variable_trap(), 1..5)
}

fn paths() -> impl Strategy<Value = Vec<Vec<u32>>> {
    paths_upto(6)
}

fn paths_upto(n: usize) -> impl Strategy<Value = Vec<Vec<u32>>> {
    prop::collection::vec(prop::collection::vec(0..NV, 1..5), 1..=n)
}

fn fixed_model(ts: &Fixed) -> TrapModel {
    TrapModel::Fixed(FixedTraps::new(ts.clone(), NV as usize).unwrap())
}

fn variable_model(ts: &Variable) -> TrapModel {
    variable_model_n(ts, NV as usize)
}

fn variable_model_n(ts: &Variable, nv: usize) -> TrapModel {
    TrapModel::Variable(VariableTraps::new(ts.clone(), nv).unwrap())
}

fn exact(model: &TrapModel, paths: &[Vec<u32>]) -> Vec<f64> {
    evaluate(model, &lattice(), paths, 1, Method::Exact)
        .expect("exact")
        .distribution
}

fn survive(d: &[f64], k: usize) -> f64 {
    ksurv::eval::survive_k(d, k)
}

fn assert_distribution(d: &[f64], n: usize) -> Result<(), TestCaseError> {
    prop_assert_eq!(d.len(), n + 1);
    prop_assert!(
        d.iter().all(|&x| (0.0..=1.0).contains(&x)),
        "entries outside [0, 1]: {:?}",
        d
    );
    let total: f64 = d.iter().sum();
    prop_assert!(
        (total - 1.0).abs() <= 1e-12,
        "sums to {} (off by {:e}): {:?}",
        total,
        total - 1.0,
        d
    );
    Ok(())
}

fn assert_same(a: &[f64], b: &[f64], tol: f64) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        prop_assert!((x - y).abs() <= tol, "{:?} vs {:?}", a, b);
    }
    Ok(())
}

/// `Survive_k` of `after` is at most that of `before`, for every k.
fn assert_not_raised(before: &[f64], after: &[f64]) -> Result<(), TestCaseError> {
    for k in 0..before.len() {
        let (b, a) = (survive(before, k), survive(after, k));
        prop_assert!(
            a <= b + 1e-12,
            "Survive_{} rose from {} to {} after adding a trap",
            k,
            b,
            a
        );
    }
    Ok(())
}

fn assert_non_increasing(s: &[f64], tol: f64) -> Result<(), TestCaseError> {
    for k in 1..s.len() {
        prop_assert!(
            s[k] <= s[k - 1] + tol,
            "Survive_{} = {} > Survive_{} = {}",
            k,
            s[k],
            k - 1,
            s[k - 1]
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn fixed_distribution_sums_to_one(ts in fixed_traps(), ps in paths()) {
        assert_distribution(&exact(&fixed_model(&ts), &ps), ps.len())?;
    }

    #[test]
    fn variable_distribution_sums_to_one(ts in variable_traps(), ps in paths()) {
        assert_distribution(&exact(&variable_model(&ts), &ps), ps.len())?;
    }

    #[test]
    fn variable_disc_distribution_sums_to_one(p in prob(), mean in 0.0..4.0f64, ps in paths()) {
        let model = TrapModel::VariableDisc(VariableDisc { p, mean_radius: mean });
        assert_distribution(&exact(&model, &ps), ps.len())?;
    }

    #[test]
    fn adding_a_fixed_trap_never_raises_survive_k(ts in fixed_traps(), extra in fixed_trap(), at in 0usize..8, ps in paths()) {
        let before = exact(&fixed_model(&ts), &ps);
        let mut more = ts.clone();
        more.insert(at.min(ts.len()), extra);
        assert_not_raised(&before, &exact(&fixed_model(&more), &ps))?;
    }

    #[test]
    fn adding_a_variable_trap_never_raises_survive_k(ts in variable_traps(), extra in variable_trap(), at in 0usize..5, ps in paths()) {
        let before = exact(&variable_model(&ts), &ps);
        let mut more = ts.clone();
        more.insert(at.min(ts.len()), extra);
        assert_not_raised(&before, &exact(&variable_model(&more), &ps))?;
    }

    #[test]
    fn adding_a_shape_never_raises_survive_k(ts in nonempty_variable_traps(), shape in (vertex_set(), 0.0..1.0f64), at in 0usize..5, ps in paths()) {
        // Enlarging a trap's shape list (within Σp ≤ 1) is also more danger.
        let before = exact(&variable_model(&ts), &ps);
        let mut more = ts.clone();
        let t = at % ts.len();
        let room = 1.0 - more[t].iter().map(|s| s.1).sum::<f64>();
        more[t].push((shape.0, shape.1 * room.max(0.0)));
        assert_not_raised(&before, &exact(&variable_model(&more), &ps))?;
    }

    #[test]
    fn survive_k_never_rises_with_k(ts in fixed_traps(), vs in variable_traps(), ps in paths()) {
        let n = ps.len();
        for model in [fixed_model(&ts), variable_model(&vs)] {
            let d = exact(&model, &ps);
            let s: Vec<f64> = (0..=n + 1).map(|k| survive(&d, k)).collect();
            assert_non_increasing(&s, 0.0)?;
            // Inclusion-exclusion computes each Survive_k on its own.
            let fs = ksurv::eval::forbids(&model, &lattice(), &ps);
            if n <= 5 {
                let s: Vec<f64> = (0..=n + 1).map(|k| inclusion_exclusion::survive_k(&model, &fs, k).unwrap()).collect();
                assert_non_increasing(&s, 1e-12)?;
            }
        }
    }

    #[test]
    fn fixed_result_ignores_path_and_trap_order(
        (ts, shuffled) in fixed_traps().prop_flat_map(|ts| (Just(ts.clone()), Just(ts).prop_shuffle())),
        (ps, ps_shuffled) in paths().prop_flat_map(|ps| (Just(ps.clone()), Just(ps).prop_shuffle())),
    ) {
        let base = exact(&fixed_model(&ts), &ps);
        assert_same(&base, &exact(&fixed_model(&ts), &ps_shuffled), 1e-12)?;
        assert_same(&base, &exact(&fixed_model(&shuffled), &ps), 1e-12)?;
        assert_same(&base, &exact(&fixed_model(&shuffled), &ps_shuffled), 1e-12)?;
    }

    #[test]
    fn variable_result_ignores_path_trap_and_shape_order(
        (ts, shuffled) in variable_traps().prop_flat_map(|ts| {
            let inner: Vec<_> = ts.iter().map(|t| Just(t.clone()).prop_shuffle()).collect();
            (Just(ts), inner.prop_shuffle())
        }),
        (ps, ps_shuffled) in paths().prop_flat_map(|ps| (Just(ps.clone()), Just(ps).prop_shuffle())),
    ) {
        let base = exact(&variable_model(&ts), &ps);
        assert_same(&base, &exact(&variable_model(&ts), &ps_shuffled), 1e-12)?;
        assert_same(&base, &exact(&variable_model(&shuffled), &ps), 1e-12)?;
        assert_same(&base, &exact(&variable_model(&shuffled), &ps_shuffled), 1e-12)?;
    }

    #[test]
    fn variable_disc_result_ignores_path_order(
        p in prob(), mean in 0.0..4.0f64,
        (ps, ps_shuffled) in paths().prop_flat_map(|ps| (Just(ps.clone()), Just(ps).prop_shuffle())),
    ) {
        let model = TrapModel::VariableDisc(VariableDisc { p, mean_radius: mean });
        assert_same(&exact(&model, &ps), &exact(&model, &ps_shuffled), 1e-12)?;
    }

    #[test]
    fn exact_agrees_with_inclusion_exclusion(ts in fixed_traps(), vs in variable_traps(), p in prob(), mean in 0.0..3.0f64, ps in paths_upto(5)) {
        let vd = TrapModel::VariableDisc(VariableDisc { p, mean_radius: mean });
        for model in [fixed_model(&ts), variable_model(&vs), vd] {
            let ie = evaluate(&model, &lattice(), &ps, 1, Method::InclusionExclusion).unwrap().distribution;
            assert_same(&exact(&model, &ps), &ie, 1e-9)?;
        }
    }

    #[test]
    fn incremental_updates_match_a_fresh_evaluation(
        ts in fixed_traps(), vs in variable_traps(), p in prob(), mean in 0.0..3.0f64,
        ps in paths(), updates in prop::collection::vec((0usize..6, prop::collection::vec(0..NV, 1..5)), 0..12),
    ) {
        let graph = lattice();
        let vd = TrapModel::VariableDisc(VariableDisc { p, mean_radius: mean });
        for model in [fixed_model(&ts), variable_model(&vs), vd] {
            let n = ps.len();
            let mut current = ps.clone();
            let mut ev = ExactEvaluator::new(&model, n).unwrap();
            let mut scratch = Default::default();
            for (i, path) in current.iter().enumerate() {
                ev.set_path(i, Arc::new(model.forbid(&graph, path, &mut scratch)));
            }
            for (slot, path) in &updates {
                let slot = slot % n;
                ev.set_path(slot, Arc::new(model.forbid(&graph, path, &mut scratch)));
                current[slot] = path.clone();
                let fresh = evaluate(&model, &graph, &current, 1, Method::Exact).unwrap().distribution;
                assert_same(&ev.distribution(), &fresh, 1e-12)?;
                prop_assert!((ev.survival(slot) - model.survival(&model.forbid(&graph, path, &mut scratch))).abs() <= 1e-15);
            }
        }
    }

    #[test]
    fn forbidden_sets_match_their_definition(
        traps in prop::collection::vec(prop::collection::vec(0..300u32, 0..6), 0..200),
        walks in prop::collection::vec(prop::collection::vec(0..300u32, 0..40), 1..6),
    ) {
        // Many traps, so that ids span several 64-bit words; one scratch reused throughout.
        let graph = Graph::from_edges(vec![[0.0, 0.0]; 300], &[]);
        let fixed = TrapModel::Fixed(FixedTraps::new(traps.iter().map(|t| (t.clone(), 0.5)).collect(), 300).unwrap());
        // The same vertex sets as variable shapes, three to a trap.
        let grouped: Variable = traps.chunks(3).map(|c| c.iter().map(|t| (t.clone(), 0.2)).collect()).collect();
        let variable = variable_model_n(&grouped, 300);
        let mut scratch = Default::default();
        for walk in &walks {
            let want: Vec<u32> = (0..traps.len() as u32).filter(|&t| traps[t as usize].iter().any(|v| walk.contains(v))).collect();
            prop_assert_eq!(fixed.forbid(&graph, walk, &mut scratch), Forbid::Fixed(want.clone()));
            prop_assert_eq!(variable.forbid(&graph, walk, &mut scratch), Forbid::Variable(want));
        }
    }
}
