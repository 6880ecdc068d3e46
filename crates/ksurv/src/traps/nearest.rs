//! Squared distances from every vertex to the nearest of a few points (a path's vertices), for
//! the variable-disc model's forbidden sets: a k-d tree of the points instead of a scan of
//! every point for every vertex, which on a 1000² grid cost a second a path.
//!
//! The result is bit for bit the scan's: each distance is computed with the scan's formula,
//! and a subtree is skipped only when its splitting line is farther than the best distance so
//! far, which (rounding being monotone) bounds every computed distance beyond it.

/// Points per leaf, scanned directly.
const LEAF: usize = 8;

/// A k-d tree over points, stored as the points reordered so that each node is a slice with
/// its splitting point in the middle (x at even depths, y at odd).
#[derive(Debug, Clone)]
pub(crate) struct KdTree {
    pts: Vec<[f64; 2]>,
}

impl KdTree {
    pub(crate) fn new(mut pts: Vec<[f64; 2]>) -> KdTree {
        build(&mut pts, 0);
        KdTree { pts }
    }

    /// `min over points a of (a.x − v.x)² + (a.y − v.y)²` (infinite without points).
    #[cfg(test)]
    pub(crate) fn nearest2(&self, v: [f64; 2]) -> f64 {
        self.nearest2_near(v, None).0
    }

    /// [`KdTree::nearest2`] and a nearest point's index, starting from the point `hint` (a
    /// nearby query's answer), whose distance bounds the search from the start: queries in
    /// map order then look at a few points each.
    pub(crate) fn nearest2_near(&self, v: [f64; 2], hint: Option<usize>) -> (f64, usize) {
        let mut best = (f64::INFINITY, 0);
        if let Some(h) = hint.filter(|&h| h < self.pts.len()) {
            best = (dist2(self.pts[h], v), h);
        }
        query(&self.pts, 0, 0, v, &mut best);
        best
    }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

fn build(pts: &mut [[f64; 2]], depth: usize) {
    if pts.len() <= LEAF {
        return;
    }
    let axis = depth % 2;
    let mid = pts.len() / 2;
    pts.select_nth_unstable_by(mid, |a, b| a[axis].total_cmp(&b[axis]));
    let (lo, hi) = pts.split_at_mut(mid);
    build(lo, depth + 1);
    build(&mut hi[1..], depth + 1);
}

/// The nearest point of `pts` (the node at `offset` in the tree's order) to `v`, improving
/// `best` = (distance², index).
fn query(pts: &[[f64; 2]], offset: usize, depth: usize, v: [f64; 2], best: &mut (f64, usize)) {
    if pts.len() <= LEAF {
        for (i, &a) in pts.iter().enumerate() {
            let e = dist2(a, v);
            if e < best.0 {
                *best = (e, offset + i);
            }
        }
        return;
    }
    let axis = depth % 2;
    let mid = pts.len() / 2;
    let m = pts[mid];
    let e = dist2(m, v);
    if e < best.0 {
        *best = (e, offset + mid);
    }
    // Left of the split: coordinates ≤ m's on `axis`; right: ≥.
    let (lo, hi) = ((&pts[..mid], offset), (&pts[mid + 1..], offset + mid + 1));
    let (near, far) = if v[axis] < m[axis] {
        (lo, hi)
    } else {
        (hi, lo)
    };
    query(near.0, near.1, depth + 1, v, best);
    if (m[axis] - v[axis]).powi(2) <= best.0 {
        query(far.0, far.1, depth + 1, v, best);
    }
}

#[cfg(test)]
mod tests {
    use super::{dist2, KdTree};
    use rand::{Rng, SeedableRng};

    /// The tree's distance is the scan's, bit for bit, on clustered, collinear, repeated and
    /// scattered points.
    #[test]
    fn nearest_distances_are_the_scans() {
        for seed in 0..200u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(1..300);
            let scale = [1.0, 1e-3, 1e6][seed as usize % 3];
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|i| match seed % 4 {
                    0 => [
                        rng.random_range(0..20) as f64,
                        rng.random_range(0..20) as f64,
                    ],
                    1 => [i as f64 * scale, 0.5],
                    2 => [3.0, 3.0],
                    _ => [rng.random::<f64>() * scale, rng.random::<f64>() * scale],
                })
                .collect();
            let tree = KdTree::new(pts.clone());
            for _ in 0..200 {
                let v = [
                    rng.random_range(-5.0..25.0) * scale,
                    rng.random_range(-5.0..25.0) * scale,
                ];
                let scan = pts
                    .iter()
                    .map(|&a| dist2(a, v))
                    .fold(f64::INFINITY, f64::min);
                let got = tree.nearest2(v);
                assert_eq!(got.to_bits(), scan.to_bits(), "seed {seed}, v {v:?}");
                let hint = rng.random_range(0..n);
                let (near, at) = tree.nearest2_near(v, Some(hint));
                assert_eq!(
                    near.to_bits(),
                    scan.to_bits(),
                    "seed {seed}, v {v:?}, hint {hint}"
                );
                assert_eq!(dist2(tree.pts[at], v).to_bits(), scan.to_bits());
            }
        }
        assert!(KdTree::new(Vec::new()).nearest2([0.0, 0.0]).is_infinite());
    }
}
