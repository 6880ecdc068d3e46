//! The subset transforms of the exact evaluators: zeta (sums over subsets) and Möbius (over
//! supersets), in cache-sized blocks.

/// Bits whose transform passes run block by block (2^11 entries, 16 KiB of `f64`, stay in cache).
const BLOCK_BITS: usize = 11;

/// Runs `pass(a, bit)` for every bit `< m`: the low bits block by block, so that a block stays in
/// cache for all of its passes, then the high bits over the whole array. The passes of a
/// zeta or Möbius transform commute, and a low-bit pass never crosses an aligned block.
fn transform_passes<T>(a: &mut [T], m: usize, pass: impl Fn(&mut [T], usize)) {
    let low = m.min(BLOCK_BITS);
    for block in a.chunks_mut(1 << low) {
        for i in 0..low {
            pass(block, 1 << i);
        }
    }
    for i in low..m {
        pass(a, 1 << i);
    }
}

/// In place: `a[U] ← Σ_{S ⊆ U} a[S]` over `m` bits. `O(m · 2^m)`.
///
/// ```
/// let mut a = vec![1, 2, 3, 4];
/// ksurv::eval::exact::zeta_subsets(&mut a, 2);
/// assert_eq!(a, vec![1, 3, 4, 10]);
/// ```
pub fn zeta_subsets<T: Copy + std::ops::AddAssign>(a: &mut [T], m: usize) {
    transform_passes(a, m, |a, bit| {
        for pair in a.chunks_mut(2 * bit) {
            if pair.len() > bit {
                let (lo, hi) = pair.split_at_mut(bit);
                hi.iter_mut().zip(lo.iter()).for_each(|(h, &l)| *h += l);
            }
        }
    });
}

/// In place: `a[T] ← Σ_{S ⊇ T} (−1)^{|S∖T|} a[S]` over `m` bits. `O(m · 2^m)`.
///
/// ```
/// let mut a = vec![1.0, 3.0, 4.0, 10.0];
/// ksurv::eval::exact::mobius_supersets(&mut a, 2);
/// assert_eq!(a, vec![4.0, -7.0, -6.0, 10.0]);
/// ```
pub fn mobius_supersets(a: &mut [f64], m: usize) {
    transform_passes(a, m, |a, bit| {
        for pair in a.chunks_mut(2 * bit) {
            if pair.len() > bit {
                let (lo, hi) = pair.split_at_mut(bit);
                lo.iter_mut().zip(hi.iter()).for_each(|(l, &h)| *l -= h);
            }
        }
    });
}
