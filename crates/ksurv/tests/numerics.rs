//! Numerical care (issue F): probabilities near 0 and 1 and a million traps stay within 1e-12
//! of references computed independently (series expansions, not the library's formulas).

use ksurv::eval::exact::ExactEvaluator;
use ksurv::traps::{FixedTraps, Forbid, TrapModel};
use std::sync::Arc;

/// `(1 − p)^m` by the series `exp(−m(p + p²/2 + p³/3))`, accurate for tiny p.
fn survive_all(p: f64, m: usize) -> f64 {
    let m = m as f64;
    (-(m * (p + p * p / 2.0 + p * p * p / 3.0))).exp()
}

#[test]
fn a_million_traps_of_p_1e_12() {
    let m = 1_000_000usize;
    let p = 1e-12;
    // Path A meets every trap, path B the first half (so B blocked implies A blocked).
    let model = TrapModel::Fixed(FixedTraps::new(
        (0..m).map(|i| (vec![(i % 2) as u32], p)).collect(),
        2,
    ));
    let mut ev = ExactEvaluator::new(&model, 2).unwrap();
    ev.set_path(0, Arc::new(Forbid::Fixed((0..m as u32).collect())));
    ev.set_path(1, Arc::new(Forbid::Fixed((0..(m / 2) as u32).collect())));
    let d = ev.distribution();
    let (sa, sb) = (survive_all(p, m), survive_all(p, m / 2));
    let want = [1.0 - sb, sb - sa, sa];
    for j in 0..3 {
        assert!(
            (d[j] - want[j]).abs() <= 1e-12,
            "d[{j}] = {:e}, reference {:e}",
            d[j],
            want[j]
        );
    }
    assert!((d.iter().sum::<f64>() - 1.0).abs() <= 1e-12);
    // The tiny middle term must keep its relative accuracy too (it is ≈ 5e-7).
    assert!(
        ((d[1] - want[1]) / want[1]).abs() < 1e-6,
        "{:e} vs {:e}",
        d[1],
        want[1]
    );
}

#[test]
fn probabilities_one_minus_1e_12() {
    let p = 1.0 - 1e-12;
    let model = TrapModel::Fixed(FixedTraps::new(
        vec![(vec![0], p), (vec![1], p), (vec![0, 1], 1e-12)],
        2,
    ));
    let mut ev = ExactEvaluator::new(&model, 2).unwrap();
    ev.set_path(0, Arc::new(Forbid::Fixed(vec![0, 2])));
    ev.set_path(1, Arc::new(Forbid::Fixed(vec![1, 2])));
    let d = ev.distribution();
    let shared = 1.0 - 1e-12;
    let want = [
        1.0 - (2.0 * 1e-12 - 1e-24) * shared,
        2.0 * 1e-12 * (1.0 - 1e-12) * shared,
        1e-24 * shared,
    ];
    for j in 0..3 {
        assert!(
            (d[j] - want[j]).abs() <= 1e-12,
            "d[{j}] = {:e}, reference {:e}",
            d[j],
            want[j]
        );
    }
}
