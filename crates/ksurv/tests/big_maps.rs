//! Big-map machinery against the small-map originals: implicit disc rows against the explicit
//! lists, and A* against Dijkstra.

use ksurv::graph::{Graph, VertexId};
use ksurv::maps::{grid, Map, MapKind};
use ksurv::plan::paths::{dijkstra, AStar, Heuristic};
use ksurv::traps::disc::build_disc_as;
use ksurv::traps::{ForbidScratch, TrapModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_grid(rng: &mut ChaCha8Rng, neighborhood: u8) -> Map {
    let (w, h) = (rng.random_range(1..30), rng.random_range(1..30));
    let rows: Vec<String> = (0..h)
        .map(|_| {
            (0..w)
                .map(|_| if rng.random_bool(0.25) { '@' } else { '.' })
                .collect()
        })
        .collect();
    grid::from_rows(&rows, neighborhood, "test", "grid").unwrap_or_else(|_| {
        grid::from_rows(&[".".to_string()], neighborhood, "test", "grid").unwrap()
    })
}

fn random_graph(rng: &mut ChaCha8Rng) -> Map {
    let n = rng.random_range(1..200);
    let coords: Vec<[f64; 2]> = (0..n)
        .map(|_| [rng.random_range(0.0..50.0), rng.random_range(0.0..50.0)])
        .collect();
    let mut edges = Vec::new();
    for v in 1..n as VertexId {
        let u = rng.random_range(0..v);
        let (a, b) = (coords[u as usize], coords[v as usize]);
        edges.push((u, v, (a[0] - b[0]).hypot(a[1] - b[1]).max(1e-3)));
    }
    Map {
        graph: Graph::from_edges(coords, &edges),
        kind: MapKind::Explicit,
    }
}

/// A random walk (with repeats and back-steps, as paths under local search may have).
fn random_walk(rng: &mut ChaCha8Rng, g: &Graph) -> Vec<VertexId> {
    let mut v = rng.random_range(0..g.num_vertices() as VertexId);
    let mut walk = vec![v];
    for _ in 0..rng.random_range(0..60) {
        let nb = g.neighbors(v);
        if nb.is_empty() || rng.random_bool(0.05) {
            v = rng.random_range(0..g.num_vertices() as VertexId);
        } else {
            v = nb[rng.random_range(0..nb.len())];
        }
        walk.push(v);
    }
    walk
}

fn compare_disc_models(map: &Map, radius: f64, rng: &mut ChaCha8Rng, label: &str) {
    let g = &map.graph;
    let explicit = build_disc_as(map, radius, 0.01, true);
    let implicit = build_disc_as(map, radius, 0.01, false);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for v in 0..g.num_vertices() {
        assert_eq!(
            explicit.members_of(v, &mut a),
            implicit.members_of(v, &mut b),
            "{label}: members of {v}"
        );
        assert_eq!(
            explicit.traps_at(v as VertexId, &mut a),
            implicit.traps_at(v as VertexId, &mut b),
            "{label}: traps at {v}"
        );
    }
    let (ce, ci) = (
        explicit.vertex_charge(g.num_vertices()),
        implicit.vertex_charge(g.num_vertices()),
    );
    for (x, y) in ce.iter().zip(&ci) {
        assert!(
            (x - y).abs() <= 1e-9 * x.abs().max(1e-12),
            "{label}: charge {x} vs {y}"
        );
    }
    let (me, mi) = (TrapModel::Fixed(explicit), TrapModel::Fixed(implicit));
    let mut scratch = ForbidScratch::default();
    for _ in 0..20 {
        let walk = random_walk(rng, g);
        assert_eq!(
            me.forbid(g, &walk, &mut scratch),
            mi.forbid(g, &walk, &mut scratch),
            "{label}: forbid of {walk:?}"
        );
    }
}

#[test]
fn implicit_discs_equal_explicit_lists_on_grids() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for case in 0..60 {
        let map = random_grid(&mut rng, if case % 2 == 0 { 4 } else { 8 });
        let radius = [0.0, 0.5, 1.0, 1.5, 2.0, 3.7, 6.0, 40.0][case % 8];
        compare_disc_models(
            &map,
            radius,
            &mut rng,
            &format!("grid case {case} r {radius}"),
        );
    }
}

#[test]
fn implicit_discs_equal_explicit_lists_on_graphs() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for case in 0..40 {
        let map = random_graph(&mut rng);
        let radius = [0.0, 1.0, 3.0, 8.0, 100.0][case % 5];
        compare_disc_models(
            &map,
            radius,
            &mut rng,
            &format!("graph case {case} r {radius}"),
        );
    }
}

#[test]
fn astar_paths_are_as_short_as_dijkstras() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut search = AStar::default();
    for case in 0..80 {
        let map = if case % 3 == 2 {
            random_graph(&mut rng)
        } else {
            random_grid(&mut rng, if case % 3 == 0 { 4 } else { 8 })
        };
        let g = &map.graph;
        let w: Vec<f64> = g
            .arc_lengths()
            .iter()
            .map(|&l| {
                l * if rng.random_bool(0.5) {
                    1.0
                } else {
                    rng.random_range(1.0..4.0)
                }
            })
            .collect();
        // From the lengths (a lower bound, as the penalty method uses) and from `w` itself.
        for h in [Heuristic::new(g, g.arc_lengths()), Heuristic::new(g, &w)] {
            for _ in 0..10 {
                let n = g.num_vertices() as VertexId;
                let (s, t) = (rng.random_range(0..n), rng.random_range(0..n));
                let tree = dijkstra(g, &w, s, None);
                let goal = g.coord(t);
                let est = |v| h.estimate(g.coord(v), goal);
                let got = search.search(g, &w, est, s, t, None).unwrap();
                match got {
                    None => assert!(!tree.dist[t as usize].is_finite(), "case {case}"),
                    Some(p) => {
                        assert_eq!((p[0], *p.last().unwrap()), (s, t));
                        let len: f64 = p
                            .windows(2)
                            .map(|e| w[g.arc(e[0], e[1]).expect("an arc")])
                            .sum();
                        let want = tree.dist[t as usize];
                        assert!(
                            (len - want).abs() <= 1e-9 * want.max(1.0),
                            "case {case}: A* {len}, Dijkstra {want}"
                        );
                    }
                }
            }
        }
    }
}
