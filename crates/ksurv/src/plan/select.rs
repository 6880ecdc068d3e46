//! Path selection (paper section V.B.2): an initial n-set from the candidates, chosen without
//! evaluating k-survivability.
//!
//! * `random`, `first-n`;
//! * `remote-clique`, `remote-edge`, `remote-pseudoforest`: maximum-diversity problems over the
//!   discrete Fréchet distance of the paths' coordinates, each solved by greedy construction
//!   followed by swap local search;
//! * `survivability` (Erickson & LaValle): a set's score is the probability that one trap, drawn
//!   uniformly among the traps that meet some path of the set, leaves at least one path intact,
//!   `1 − |∩ Forbid| / |∪ Forbid|`; the set is grown greedily from the safest path.

use crate::graph::{Graph, VertexId};
use rand::seq::SliceRandom;
use rand::Rng;
use rayon::prelude::*;

/// A selection method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selector {
    /// Uniformly at random.
    Random,
    /// The first n generated.
    FirstN,
    /// Maximise the sum of pairwise distances.
    RemoteClique,
    /// Maximise the minimum pairwise distance.
    RemoteEdge,
    /// Maximise the sum of nearest-neighbour distances.
    RemotePseudoforest,
    /// Erickson & LaValle's survivability, grown greedily.
    Survivability,
}

impl Selector {
    /// The name used in outputs and CLI flags.
    pub fn name(&self) -> &'static str {
        match self {
            Selector::Random => "random",
            Selector::FirstN => "first-n",
            Selector::RemoteClique => "remote-clique",
            Selector::RemoteEdge => "remote-edge",
            Selector::RemotePseudoforest => "remote-pseudoforest",
            Selector::Survivability => "survivability",
        }
    }
}

/// Discrete Fréchet distance between two point sequences.
///
/// Complexity: `O(|a| · |b|)` time, `O(|b|)` space.
///
/// ```
/// let a = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
/// let b = [[0.0, 1.0], [2.0, 1.0]];
/// assert!((ksurv::plan::select::frechet(&a, &b) - 2f64.sqrt()).abs() < 1e-12);
/// ```
pub fn frechet(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return 0.0;
    }
    let d2 = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
    let mut row = vec![0.0f64; b.len()];
    for (i, &p) in a.iter().enumerate() {
        let mut diag = 0.0f64; // row[j-1] of the previous row
        for (j, &q) in b.iter().enumerate() {
            let d = d2(p, q);
            let v = match (i, j) {
                (0, 0) => d,
                (0, _) => row[j - 1].max(d),
                (_, 0) => row[0].max(d),
                _ => diag.min(row[j]).min(row[j - 1]).max(d),
            };
            diag = row[j];
            row[j] = v;
        }
    }
    row[b.len() - 1].sqrt()
}

/// The symmetric matrix of pairwise Fréchet distances (row-major, `m × m`), in parallel.
pub fn distance_matrix(g: &Graph, paths: &[Vec<VertexId>]) -> Vec<f64> {
    let pts: Vec<Vec<[f64; 2]>> = paths
        .iter()
        .map(|p| p.iter().map(|&v| g.coord(v)).collect())
        .collect();
    let m = paths.len();
    let rows: Vec<Vec<f64>> = (0..m)
        .into_par_iter()
        .map(|i| {
            (0..m)
                .map(|j| {
                    if j > i {
                        frechet(&pts[i], &pts[j])
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let mut d = vec![0.0; m * m];
    for i in 0..m {
        for j in i + 1..m {
            d[i * m + j] = rows[i][j];
            d[j * m + i] = rows[i][j];
        }
    }
    d
}

/// Objective of a remote-* problem over the chosen indices.
fn objective(sel: Selector, d: &[f64], m: usize, set: &[usize]) -> f64 {
    match sel {
        Selector::RemoteClique => {
            let mut s = 0.0;
            for (a, &i) in set.iter().enumerate() {
                for &j in &set[a + 1..] {
                    s += d[i * m + j];
                }
            }
            s
        }
        Selector::RemoteEdge => {
            let mut s = f64::INFINITY;
            for (a, &i) in set.iter().enumerate() {
                for &j in &set[a + 1..] {
                    s = s.min(d[i * m + j]);
                }
            }
            if s.is_finite() {
                s
            } else {
                0.0
            }
        }
        _ => set
            .iter()
            .map(|&i| {
                set.iter()
                    .filter(|&&j| j != i)
                    .map(|&j| d[i * m + j])
                    .fold(f64::INFINITY, f64::min)
            })
            .map(|x| if x.is_finite() { x } else { 0.0 })
            .sum(),
    }
}

/// Greedy construction then first-improvement swap search for a remote-* problem.
fn remote(sel: Selector, d: &[f64], m: usize, n: usize) -> Vec<usize> {
    if n >= m {
        return (0..m).collect();
    }
    // Start from the farthest pair.
    let (mut bi, mut bj, mut bd) = (0, 1.min(m - 1), -1.0);
    for i in 0..m {
        for j in i + 1..m {
            if d[i * m + j] > bd {
                (bi, bj, bd) = (i, j, d[i * m + j]);
            }
        }
    }
    let mut set = vec![bi, bj];
    set.truncate(n);
    let mut inside = vec![false; m];
    set.iter().for_each(|&i| inside[i] = true);
    while set.len() < n {
        let mut best: Option<(f64, f64, usize)> = None;
        for c in (0..m).filter(|&c| !inside[c]) {
            set.push(c);
            let v = objective(sel, d, m, &set);
            // Tie-break by the sum of distances, which keeps remote-edge from stalling.
            let tie: f64 = set.iter().map(|&j| d[c * m + j]).sum();
            set.pop();
            if best.is_none_or(|(bv, bt, _)| v > bv || (v == bv && tie > bt)) {
                best = Some((v, tie, c));
            }
        }
        let c = best.expect("candidates remain").2;
        set.push(c);
        inside[c] = true;
    }
    // Swap local search.
    let mut value = objective(sel, d, m, &set);
    let mut improved = true;
    let mut rounds = 0;
    while improved && rounds < 100 {
        improved = false;
        rounds += 1;
        for a in 0..set.len() {
            for c in 0..m {
                if inside[c] {
                    continue;
                }
                let old = set[a];
                set[a] = c;
                let v = objective(sel, d, m, &set);
                if v > value + 1e-12 {
                    value = v;
                    inside[old] = false;
                    inside[c] = true;
                    improved = true;
                } else {
                    set[a] = old;
                }
            }
        }
    }
    set
}

/// Greedy Erickson–LaValle survivability selection over forbidden sets (sorted trap ids).
fn survivability(forbids: &[&[u32]], n: usize, num_traps: usize) -> Vec<usize> {
    let m = forbids.len();
    let Some(first) = (0..m).min_by_key(|&i| (forbids[i].len(), i)) else {
        return Vec::new();
    };
    let mut set = vec![first];
    // Ids past `num_traps` are counted too.
    let width = forbids
        .iter()
        .filter_map(|f| f.iter().max())
        .map(|&t| t as usize + 1)
        .fold(num_traps, usize::max);
    let mut count = vec![0u32; width];
    let mut union = 0usize;
    for &t in forbids[first] {
        count[t as usize] = 1;
        union += 1;
    }
    while set.len() < n {
        let k = set.len() as u32;
        let mut best: Option<(f64, usize, usize)> = None;
        for c in 0..m {
            if set.contains(&c) && set.len() < m {
                continue;
            }
            let (mut new_union, mut new_inter) = (union, 0usize);
            for &t in forbids[c] {
                let x = count[t as usize];
                if x == 0 {
                    new_union += 1;
                }
                if x == k {
                    new_inter += 1;
                }
            }
            let score = if new_union == 0 {
                0.0
            } else {
                1.0 - new_inter as f64 / new_union as f64
            };
            if best.is_none_or(|(bs, bl, _)| score > bs || (score == bs && forbids[c].len() < bl)) {
                best = Some((score, forbids[c].len(), c));
            }
        }
        let c = best.expect("candidates").2;
        for &t in forbids[c] {
            if count[t as usize] == 0 {
                union += 1;
            }
            count[t as usize] += 1;
        }
        set.push(c);
    }
    set
}

/// Selects `n` candidate indices. `forbids` are the candidates' forbidden sets as sorted trap
/// ids (used by `survivability` only, which selects among them), `num_traps` bounds their ids.
/// With fewer than `n` candidates, every candidate is used and the list is filled cyclically;
/// with none, the list is empty. `matrix` is a precomputed [`distance_matrix`] of `paths`, if
/// the caller has one (one of another size is ignored).
///
/// ```
/// use ksurv::plan::select::{select, Selector};
/// use rand::SeedableRng;
/// let g = ksurv::graph::Graph::from_edges(vec![[0.0, 0.0]], &[]);
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// assert!(select(Selector::Survivability, &g, &[], &[], 0, 3, &mut rng, None).is_empty());
/// assert_eq!(select(Selector::FirstN, &g, &[vec![0]], &[], 0, 3, &mut rng, None), vec![0, 0, 0]);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn select<R: Rng>(
    sel: Selector,
    g: &Graph,
    paths: &[Vec<VertexId>],
    forbids: &[&[u32]],
    num_traps: usize,
    n: usize,
    rng: &mut R,
    matrix: Option<&[f64]>,
) -> Vec<usize> {
    let m = paths.len();
    let mut chosen = match sel {
        Selector::FirstN => (0..n.min(m)).collect(),
        Selector::Random => {
            let mut idx: Vec<usize> = (0..m).collect();
            idx.shuffle(rng);
            idx.truncate(n);
            idx
        }
        Selector::Survivability => survivability(forbids, n.min(forbids.len()), num_traps),
        _ => {
            let own;
            let d = match matrix {
                Some(d) if d.len() == m * m => d,
                _ => {
                    own = distance_matrix(g, paths);
                    &own
                }
            };
            remote(sel, d, m, n)
        }
    };
    let base = chosen.len();
    if base == 0 {
        return chosen;
    }
    for i in base..n {
        chosen.push(chosen[i % base]);
    }
    chosen
}
