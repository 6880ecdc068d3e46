//! Numerical care: probabilities near 0 and 1 and a million traps keep their
//! *relative* accuracy against references computed independently (series expansions and
//! `exp_m1`, not the library's formulas). Every comparison is relative, so a value of 1e-24 is
//! checked to its own scale, not lost under an absolute tolerance.

use ksurv::eval::exact::ExactEvaluator;
use ksurv::traps::{FixedTraps, Forbid, TrapModel};
use std::sync::Arc;

/// Asserts `|got − want| ≤ rel · |want|`.
fn assert_rel(what: &str, got: f64, want: f64, rel: f64) {
    let err = (got - want).abs() / want.abs();
    assert!(
        err <= rel,
        "{what} = {got:e}, reference {want:e}: relative error {err:e} > {rel:e}"
    );
}

/// `m · (−ln(1 − p))` by its series `m(p + p²/2 + p³/3)`, accurate for tiny p: a path meeting
/// `m` traps of probability `p` survives with `exp(−hazard(p, m))`.
fn hazard(p: f64, m: usize) -> f64 {
    m as f64 * (p + p * p / 2.0 + p * p * p / 3.0)
}

#[test]
fn a_million_traps_of_p_1e_12() {
    let m = 1_000_000usize;
    let p = 1e-12;
    // Path A meets every trap, path B the first half (so B blocked implies A blocked).
    let model = TrapModel::Fixed(
        FixedTraps::new((0..m).map(|i| (vec![(i % 2) as u32], p)).collect(), 2).unwrap(),
    );
    let mut ev = ExactEvaluator::new(&model, 2).unwrap();
    ev.set_path(0, Arc::new(Forbid::Fixed((0..m as u32).collect())));
    ev.set_path(1, Arc::new(Forbid::Fixed((0..(m / 2) as u32).collect())));
    let d = ev.distribution();
    // P(B blocked) = 1 − e^{−h/2} and P(only B survives) = e^{−h/2}(1 − e^{−h/2}), both ≈ 5e-7,
    // without cancellation; P(both survive) = e^{−h}.
    let half = -(-hazard(p, m / 2)).exp_m1();
    let sb = (-hazard(p, m / 2)).exp();
    let want = [half, sb * half, (-hazard(p, m)).exp()];
    // The two small terms are differences of numbers near 1 in the library, so they carry about
    // one unit in the last place of 1 (1.1e-16), i.e. ~2e-10 relative to 5e-7.
    let rel = [1e-9, 1e-9, 1e-12];
    for j in 0..3 {
        assert_rel(&format!("d[{j}]"), d[j], want[j], rel[j]);
    }
    assert_rel("sum of d", d.iter().sum::<f64>(), 1.0, 1e-12);
}

#[test]
fn probabilities_one_minus_1e_12() {
    let p = 1.0 - 1e-12;
    // The trap's miss probability as the library sees it: `1 − p` is exact in f64 (Sterbenz), but
    // differs from 1e-12 by about 2e-5 relative, since `p` itself was rounded.
    let q = 1.0 - p;
    let model = TrapModel::Fixed(
        FixedTraps::new(vec![(vec![0], p), (vec![1], p), (vec![0, 1], 1e-12)], 2).unwrap(),
    );
    let mut ev = ExactEvaluator::new(&model, 2).unwrap();
    ev.set_path(0, Arc::new(Forbid::Fixed(vec![0, 2])));
    ev.set_path(1, Arc::new(Forbid::Fixed(vec![1, 2])));
    let d = ev.distribution();
    // Both paths also meet the third trap, which both survive with probability 1 − 1e-12.
    let common = 1.0 - 1e-12;
    let want = [
        1.0 - (2.0 * q - q * q) * common,
        2.0 * q * (1.0 - q) * common,
        q * q * common,
    ];
    for j in 0..3 {
        assert_rel(&format!("d[{j}]"), d[j], want[j], 1e-12);
    }
}

/// Monte Carlo agrees with the exact value on extreme variable-disc parameters: mean radii from
/// 1e-3 to 1e300 (past 2^53, `1 − q` rounds to 1 and the sampler once drew no disc at all, so
/// every robot survived) and presence from 1e-3 to 1. Seeded, so the check is deterministic;
/// the tolerance is 5 standard errors.
#[test]
fn monte_carlo_matches_exact_on_extreme_variable_discs() {
    use ksurv::eval::{evaluate, Method};
    use ksurv::problem::Problem;
    let samples = 20_000u64;
    for &mean_radius in &[1e-3, 0.7, 3.0, 1e8, 1e16, 1e17, 1e20, 1e300] {
        for &p in &[1e-3, 0.02, 0.3, 1.0] {
            let json = serde_json::json!({
                "map": {"grid": ["......", "......", "......", "......"]},
                "traps": {"model": "variable-disc", "mean_radius": mean_radius, "p": p},
                "robots": {"count": 3, "start": [0, 0], "goal": [5, 3]}, "k": 1});
            let problem = Problem::from_json(&json, std::path::Path::new("."), "x").unwrap();
            let g = &problem.map.graph;
            // An all-free grid numbers its cells row by row.
            let v = |x: u32, y: u32| y * 6 + x;
            let paths: Vec<Vec<u32>> = vec![
                (0..6)
                    .map(|x| v(x, 0))
                    .chain((1..4).map(|y| v(5, y)))
                    .collect(),
                (0..4)
                    .map(|y| v(0, y))
                    .chain((1..6).map(|x| v(x, 3)))
                    .collect(),
                [
                    (0, 0),
                    (1, 0),
                    (1, 1),
                    (2, 1),
                    (2, 2),
                    (3, 2),
                    (3, 3),
                    (4, 3),
                    (5, 3),
                ]
                .iter()
                .map(|&(x, y)| v(x, y))
                .collect(),
            ];
            for (i, path) in paths.iter().enumerate() {
                problem.check_path(i, path).unwrap();
            }
            let exact = evaluate(&problem.traps, g, &paths, 1, Method::Exact).unwrap();
            let mc = evaluate(
                &problem.traps,
                g,
                &paths,
                1,
                Method::MonteCarlo { samples, seed: 7 },
            )
            .unwrap();
            for k in 1..=3 {
                let (x, y) = (exact.survive_k(k), mc.survive_k(k));
                let sd = (x * (1.0 - x) / samples as f64).sqrt();
                assert!(
                    (x - y).abs() <= 5.0 * sd + 1e-9,
                    "mean_radius {mean_radius}, p {p}, k {k}: exact {x}, Monte Carlo {y}"
                );
            }
        }
    }
}

/// Monte Carlo past 4 096 distinct paths (it once refused them, so the default evaluation of
/// many widely interacting paths had no fallback). A fan of 4 200 routes `s – v_i – t`, each
/// through its own trap `{v_i}` of p = 0.05, plus a trap on the goal of p = 0.05 that every
/// route meets: the number of arrivals is 0 with 0.05, else Binomial(4200, 0.95). Monte Carlo
/// (explicitly, and as the default method's fallback) is within 5 standard errors of it.
#[test]
fn monte_carlo_takes_thousands_of_interacting_paths() {
    use ksurv::eval::{evaluate, Evaluator, Method};
    use ksurv::problem::Problem;
    let m = 4200usize;
    let mut vertices = vec![serde_json::json!([0.0, 0.0]), serde_json::json!([2.0, 0.0])];
    let mut edges = Vec::new();
    let mut traps = vec![serde_json::json!({"vertices": [1], "p": 0.05})];
    for i in 0..m {
        let v = 2 + i;
        vertices.push(serde_json::json!([1.0, i as f64]));
        edges.push(serde_json::json!([0, v]));
        edges.push(serde_json::json!([v, 1]));
        traps.push(serde_json::json!({"vertices": [v], "p": 0.05}));
    }
    let json = serde_json::json!({
        "map": {"graph": {"vertices": vertices, "edges": edges}},
        "traps": {"model": "fixed", "traps": traps},
        "robots": {"count": m, "start": 0, "goal": 1}, "k": 1});
    let problem = Problem::from_json(&json, std::path::Path::new("."), "fan").unwrap();
    let paths: Vec<Vec<u32>> = (0..m as u32).map(|i| vec![0, 2 + i, 1]).collect();
    // Pr(at least k arrive) = 0.95 · Pr(Binomial(m, 0.95) ≥ k), by a log-space pmf.
    let ln_pmf = |j: usize| -> f64 {
        let ln_choose: f64 = (1..=j).map(|i| ((m - j + i) as f64 / i as f64).ln()).sum();
        ln_choose + j as f64 * 0.95f64.ln() + (m - j) as f64 * 0.05f64.ln()
    };
    let tail = |k: usize| 0.95 * (k..=m).map(|j| ln_pmf(j).exp()).sum::<f64>();
    let g = &problem.map.graph;
    let samples = 20_000u64;
    let mc = evaluate(
        &problem.traps,
        g,
        &paths,
        1,
        Method::MonteCarlo { samples, seed: 3 },
    )
    .unwrap();
    let default = evaluate(&problem.traps, g, &paths, 1, Method::Exact).unwrap();
    assert_eq!(default.evaluator, Evaluator::MonteCarlo, "the fallback");
    for (ev, n) in [(&mc, samples as f64), (&default, 1e6)] {
        for k in [3970, 3990, 4010] {
            let (x, y) = (tail(k), ev.survive_k(k));
            let sd = (x * (1.0 - x) / n).sqrt();
            assert!(
                (x - y).abs() <= 5.0 * sd + 1e-9,
                "k {k}: exact {x}, Monte Carlo {y}"
            );
        }
    }
}
