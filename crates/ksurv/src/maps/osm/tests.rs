//! Unit tests of the OSM readers and the graph they build.

use super::*;

#[test]
fn great_circle_midpoint_halves_the_distance() {
    let (a, b) = ([14.0, 51.0], [14.02, 51.01]);
    let total = super::super::haversine_m(a, b);
    for t in [0.25, 0.5, 0.75] {
        let p = great_circle_point(a, b, t);
        let (d1, d2) = (
            super::super::haversine_m(a, p),
            super::super::haversine_m(p, b),
        );
        assert!(
            (d1 - t * total).abs() < 1e-6 && (d2 - (1.0 - t) * total).abs() < 1e-6,
            "{t}: {d1} {d2} of {total}"
        );
    }
    assert_eq!(great_circle_point(a, a, 0.5), a);
}

#[test]
fn fragments_by_union_find_match_graph_components() {
    // A deterministic pseudo-random sparse graph of many components.
    let n = 500u32;
    let mut x = 12345u64;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let mut pairs: Vec<(VertexId, VertexId)> = (0..300)
        .map(|_| {
            let (a, b) = ((next() % n as u64) as u32, (next() % n as u64) as u32);
            (a.min(b), a.max(b))
        })
        .filter(|&(a, b)| a != b)
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    let lonlat: Vec<[f64; 2]> = (0..n).map(|i| [f64::from(i), 0.0]).collect();
    let edges: Vec<_> = pairs.iter().map(|&(a, b)| (a, b, 0.0)).collect();
    let comp = Graph::from_edges(vec![[0.0; 2]; n as usize], &edges).components();
    for min in [2, 3, 5, 1000] {
        let (kept, kept_pairs) = drop_fragments(lonlat.clone(), pairs.clone(), min);
        let mut size = vec![0usize; n as usize];
        for &c in &comp {
            size[c as usize] += 1;
        }
        let largest = (0..size.len()).rev().max_by_key(|&c| size[c]).unwrap();
        let keep: Vec<bool> = comp
            .iter()
            .map(|&c| c as usize == largest || size[c as usize] >= min)
            .collect();
        let want: Vec<[f64; 2]> = (0..n as usize)
            .filter(|&v| keep[v])
            .map(|v| lonlat[v])
            .collect();
        assert_eq!(kept, want, "min {min}");
        let id = |v: u32| kept.iter().position(|p| p[0] == f64::from(v)).unwrap() as u32;
        let want_pairs: Vec<_> = pairs
            .iter()
            .filter(|&&(a, _)| keep[a as usize])
            .map(|&(a, b)| (id(a), id(b)))
            .collect();
        assert_eq!(kept_pairs, want_pairs, "min {min}");
    }
}

#[test]
fn way_filter() {
    assert!(keep_way(Some(b"residential"), false));
    assert!(!keep_way(Some(b"pedestrian"), true));
    assert!(!keep_way(Some(b"construction"), false));
    assert!(!keep_way(Some(b"proposed"), false));
    assert!(!keep_way(None, false));
}
