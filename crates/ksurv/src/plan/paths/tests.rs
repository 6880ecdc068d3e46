//! Unit tests of the shortest-path searches against slow references.

/// On grids (one edge length), the breadth-first trees are the heap's: the same settled
/// vertices, distances and parents, bit for bit, with and without a target and a bound.
#[test]
fn breadth_first_trees_are_the_heaps() {
    use super::{BoundedSearch, Graph, VertexId};
    use rand::{Rng, SeedableRng};
    let mut checked = 0;
    for seed in 0..60u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (w, h) = (rng.random_range(2..16), rng.random_range(2..16));
        let rows: Vec<String> = (0..h)
            .map(|_| {
                (0..w)
                    .map(|_| if rng.random_bool(0.2) { '@' } else { '.' })
                    .collect()
            })
            .collect();
        let Ok(map) = crate::maps::grid::from_rows(&rows, 4, "x", "grid") else {
            continue;
        };
        let g: &Graph = &map.graph;
        if g.num_vertices() < 2 || g.uniform_length().is_none() {
            continue;
        }
        let n = g.num_vertices() as VertexId;
        let (mut bfs, mut heap) = (BoundedSearch::default(), BoundedSearch::default());
        for _ in 0..20 {
            let s = rng.random_range(0..n);
            let limit = if rng.random_bool(0.3) {
                f64::INFINITY
            } else {
                rng.random_range(0..20) as f64
            };
            let target = rng.random_bool(0.5).then(|| rng.random_range(0..n));
            let a = bfs.tree(g, s, limit, target);
            let b = heap.grow(g, s, super::Bound::AtMost(limit), target, None);
            assert_eq!(
                a.nodes, b.nodes,
                "seed {seed}, grid {rows:?}, source {s}, limit {limit}, target {target:?}"
            );
            checked += 1;
        }
    }
    assert!(checked > 500, "{checked}");
}

/// `tree_below(b)` is the part of the inclusive tree strictly nearer than `b` (the source
/// always in it), with the same distances and parents, on graphs with zero-length edges,
/// coincident vertices and one edge length or many; checked against the unbounded tree.
#[test]
fn trees_below_a_bound_are_the_near_part_of_the_full_tree() {
    use super::{BoundedSearch, Graph, VertexId};
    use rand::{Rng, SeedableRng};
    for seed in 0..300u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(2..40u32);
        let lengths: &[f64] = match seed % 3 {
            0 => &[0.0],
            1 => &[0.0, 1.0],
            _ => &[0.0, 0.5, 1.0, 2.5],
        };
        let mut edges = Vec::new();
        for v in 1..n {
            let u = rng.random_range(0..v);
            edges.push((u, v, lengths[rng.random_range(0..lengths.len())]));
        }
        for _ in 0..rng.random_range(0..2 * n) {
            let (u, v) = (rng.random_range(0..n), rng.random_range(0..n));
            if u != v {
                edges.push((u, v, lengths[rng.random_range(0..lengths.len())]));
            }
        }
        let coords = (0..n).map(|i| [(i % 3) as f64, 0.0]).collect();
        let g = Graph::from_edges(coords, &edges);
        let mut search = BoundedSearch::default();
        for _ in 0..10 {
            let s = rng.random_range(0..n) as VertexId;
            let bound = [0.0, 1e-9, 0.5, 1.0, 2.0, 3.5, 7.0][rng.random_range(0..7)];
            let full = search.tree(&g, s, f64::INFINITY, None);
            let below = search.tree_below(&g, s, bound);
            let want: Vec<_> = full
                .nodes
                .iter()
                .filter(|x| x.0 == s || x.1 < bound)
                .copied()
                .collect();
            assert_eq!(
                below.nodes, want,
                "seed {seed}, edges {edges:?}, source {s}, bound {bound}"
            );
        }
    }
}

use super::Heap;
use rand::{Rng, SeedableRng};

/// The reusable search finds what a fresh [`super::dijkstra`] finds, on random weights with
/// many ties, search after search on the same buffers.
#[test]
fn reusable_dijkstra_finds_the_fresh_searchs_paths() {
    let map = crate::maps::grid::from_rows(
        &[
            "......".into(),
            ".@@...".into(),
            "...@..".into(),
            "......".into(),
        ],
        8,
        "x",
        "grid",
    )
    .unwrap();
    let g = &map.graph;
    let mut d = super::Dijkstra::default();
    for seed in 0..100u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let w: Vec<f64> = (0..g.num_arcs())
            .map(|_| rng.random_range(1..4u32) as f64)
            .collect();
        let n = g.num_vertices() as u32;
        let (s, t) = (rng.random_range(0..n), rng.random_range(0..n));
        let fresh = super::dijkstra(g, &w, s, Some(t)).path_to(t);
        assert_eq!(
            d.path(g, &w, s, t),
            fresh,
            "seed {seed}: {s} -> {t}, weights {w:?}"
        );
    }
}

/// The 4-ary heap pops exactly what the standard binary heap pops, duplicates included,
/// with pushes and pops interleaved.
#[test]
fn heap_pops_like_the_standard_heap() {
    for seed in 0..50u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut ours, mut std) = (Heap::new(), std::collections::BinaryHeap::new());
        for _ in 0..2000 {
            if rng.random_bool(0.6) {
                let x = (rng.random_range(0..50u32), rng.random_range(0..5u32));
                ours.push(x);
                std.push(x);
            } else {
                assert_eq!(ours.pop(), std.pop(), "seed {seed}");
            }
        }
        while let Some(x) = std.pop() {
            assert_eq!(ours.pop(), Some(x), "seed {seed}");
        }
        assert_eq!(ours.pop(), None);
    }
}
