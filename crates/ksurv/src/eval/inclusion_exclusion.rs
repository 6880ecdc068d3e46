//! The paper's inclusion–exclusion formula (section III), implemented literally.
//!
//! `Survive_k(P) = Σ_{∅ ≠ R ⊆ comb(P, k)} (−1)^{|R|+1} Pr(⋃R)`, with `Pr(𝒮)` the probability
//! that every path of `𝒮` survives, computed from the union of their forbidden sets. The
//! distribution follows as `d[j] = Survive_j − Survive_{j+1}`. It needs `Σ_j (2^C(n,j) − 1)`
//! terms; past [`MAX_TERMS`] it refuses and points to the exact method.

use super::MAX_EXACT_PATHS;
use crate::traps::{Forbid, Model, TrapModel};
use crate::{Error, Result};
use std::sync::Arc;

/// Most terms this method will sum (`2^24`).
pub const MAX_TERMS: u128 = 1 << 24;

/// `C(n, k)`, saturating at `u128::MAX` (exact below it: the running products are `C(n, i)`,
/// increasing in `i ≤ min(k, n − k)`, so a saturated step means the true value is enormous).
fn binomial(n: usize, k: usize) -> u128 {
    if k > n {
        return 0;
    }
    let mut acc = 1u128;
    for i in 0..k.min(n - k) {
        match acc.checked_mul((n - i) as u128) {
            Some(x) => acc = x / (i as u128 + 1),
            None => return u128::MAX,
        }
    }
    acc
}

/// Number of terms needed for the whole distribution of `n` paths (saturating at
/// `u128::MAX / 2`). Stops as soon as the sum saturates, so a large `n` costs `O(1)`.
///
/// ```
/// use ksurv::eval::inclusion_exclusion::terms;
/// assert_eq!(terms(2), 1 + 3);
/// assert_eq!(terms(1_000_000), u128::MAX / 2);
/// ```
pub fn terms(n: usize) -> u128 {
    let mut sum = 0u128;
    for k in 1..=n {
        let c = binomial(n, k);
        let t = if c >= 127 {
            u128::MAX / 2
        } else {
            (1u128 << c) - 1
        };
        sum = sum.saturating_add(t);
        if sum >= u128::MAX / 2 {
            return u128::MAX / 2;
        }
    }
    sum
}

/// `Pr(every path in mask survives)` ([`Model::all_survive`]).
fn all_survive(model: &dyn Model, fs: &[&Forbid], mask: u64) -> f64 {
    let chosen: Vec<&Forbid> = (0..fs.len())
        .filter(|&i| mask >> i & 1 == 1)
        .map(|i| fs[i])
        .collect();
    model.all_survive(&chosen)
}

/// `Survive_k` by inclusion–exclusion over `comb(P, k)`.
///
/// ```
/// use ksurv::traps::{FixedTraps, Forbid, TrapModel};
/// use std::sync::Arc;
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![0], 0.5), (vec![1], 0.5)], 2).unwrap());
/// let fs = vec![Arc::new(Forbid::Fixed(vec![0])), Arc::new(Forbid::Fixed(vec![1]))];
/// let s1 = ksurv::eval::inclusion_exclusion::survive_k(&model, &fs, 1).unwrap();
/// assert!((s1 - 0.75).abs() < 1e-15);
/// ```
///
/// Errors past the limits, or when a set is not one of the model's ([`TrapModel::bind`]).
pub fn survive_k(model: &TrapModel, fs: &[Arc<Forbid>], k: usize) -> Result<f64> {
    let sets: Vec<&Forbid> = fs.iter().map(|f| &**f).collect();
    model.bind(sets.iter().copied())?;
    survive_k_checked(model.model(), &sets, k)
}

/// [`survive_k`] of sets already checked against the model.
fn survive_k_checked(model: &dyn Model, fs: &[&Forbid], k: usize) -> Result<f64> {
    let n = fs.len();
    if k == 0 {
        return Ok(1.0);
    }
    if k > n {
        return Ok(0.0);
    }
    if n > MAX_EXACT_PATHS {
        return Err(Error::Limit(format!(
            "inclusion-exclusion supports at most {MAX_EXACT_PATHS} paths (its cache has 2^n entries), got n = {n}; use the monte-carlo method"
        )));
    }
    let c = binomial(n, k);
    if c > 24 {
        return Err(Error::Limit(format!(
            "inclusion-exclusion for n = {n}, k = {k} needs 2^{c} terms (more than 2^24); use the exact method"
        )));
    }
    let combs: Vec<u64> = (0u64..1 << n)
        .filter(|m| m.count_ones() as usize == k)
        .collect();
    let mut cache = vec![f64::NAN; 1 << n];
    let mut sum = 0.0;
    let mut comp = 0.0; // Kahan compensation
    for r in 1u64..1 << combs.len() {
        let mut union = 0u64;
        let mut bits = r;
        while bits != 0 {
            union |= combs[bits.trailing_zeros() as usize];
            bits &= bits - 1;
        }
        let pr = {
            let slot = &mut cache[union as usize];
            if slot.is_nan() {
                *slot = all_survive(model, fs, union);
            }
            *slot
        };
        let term = if r.count_ones() % 2 == 1 { pr } else { -pr } - comp;
        let t = sum + term;
        comp = (t - sum) - term;
        sum = t;
    }
    Ok(sum)
}

/// Refuses `n` paths when they need more than [`MAX_TERMS`] terms; `O(1)` for a large `n`, so
/// callers can check before computing anything per path.
///
/// ```
/// assert!(ksurv::eval::inclusion_exclusion::check(6).is_ok());
/// assert!(ksurv::eval::inclusion_exclusion::check(300_000).is_err());
/// ```
pub fn check(n: usize) -> Result<()> {
    let t = terms(n);
    if t > MAX_TERMS {
        return Err(Error::Limit(format!(
            "inclusion-exclusion for n = {n} needs {} terms (more than 2^24); use the exact method (up to 24 paths) or monte-carlo",
            if t >= u128::MAX / 4 {
                "astronomically many".to_string()
            } else {
                t.to_string()
            }
        )));
    }
    Ok(())
}

/// The whole distribution by inclusion–exclusion; refuses past [`MAX_TERMS`] terms, or when a
/// set is not one of the model's ([`TrapModel::bind`]).
pub fn distribution(model: &TrapModel, fs: &[Arc<Forbid>]) -> Result<Vec<f64>> {
    let n = fs.len();
    check(n)?;
    let sets: Vec<&Forbid> = fs.iter().map(|f| &**f).collect();
    model.bind(sets.iter().copied())?;
    let s: Vec<f64> = (0..=n + 1)
        .map(|k| survive_k_checked(model.model(), &sets, k))
        .collect::<Result<_>>()?;
    Ok((0..=n).map(|j| (s[j] - s[j + 1]).clamp(0.0, 1.0)).collect())
}
