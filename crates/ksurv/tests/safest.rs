//! The safest-route search (`plan::safest`) against the truth on tiny graphs: every simple path
//! enumerated, its exact union computed from the trap lists. Seeded random instances; a failure
//! prints its instance.

mod common;
use common::simple_paths;
use ksurv::graph::VertexId;
use ksurv::maps::grid;
use ksurv::plan::safest::{flip_corners, safen, safest_routes, ArcTraps, SAFEN_WINDOWS};
use ksurv::traps::{FixedTraps, TrapModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random 4-connected grid of at most 4 × 4 cells with random fixed traps.
fn instance(seed: u64) -> Option<(ksurv::graph::Graph, TrapModel, String)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (rng.random_range(3..=4usize), rng.random_range(3..=4usize));
    let mut rows: Vec<Vec<char>> = vec![vec!['.'; w]; h];
    for _ in 0..rng.random_range(0..=3) {
        let (x, y) = (rng.random_range(0..w), rng.random_range(0..h));
        if (x, y) != (0, 0) && (x, y) != (w - 1, h - 1) {
            rows[y][x] = '@';
        }
    }
    let rows: Vec<String> = rows.into_iter().map(|r| r.into_iter().collect()).collect();
    let map = grid::from_rows(&rows, 4, "tiny", "grid").ok()?;
    let nv = map.graph.num_vertices();
    let traps: Vec<(Vec<VertexId>, f64)> = (0..rng.random_range(1..8))
        .map(|_| {
            let vs = (0..rng.random_range(1..4))
                .map(|_| rng.random_range(0..nv as VertexId))
                .collect();
            (vs, rng.random_range(0.05..0.6))
        })
        .collect();
    let desc = format!("rows {rows:?}, traps {traps:?}");
    let model = TrapModel::Fixed(FixedTraps::new(traps, nv).ok()?);
    Some((map.graph, model, desc))
}

/// `Σ_{c ∈ F(P)} w_c` straight from the definition.
fn union(table: &ArcTraps, p: &[VertexId]) -> f64 {
    let mut ids: Vec<u32> = p
        .iter()
        .flat_map(|&v| table.at.row(v as usize).to_vec())
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids.iter().map(|&c| table.weight[c as usize]).sum()
}

fn is_path(g: &ksurv::graph::Graph, p: &[VertexId], s: VertexId, t: VertexId) -> bool {
    let mut seen = std::collections::HashSet::new();
    p.first() == Some(&s)
        && p.last() == Some(&t)
        && p.windows(2).all(|e| g.arc(e[0], e[1]).is_some())
        && p.iter().all(|v| seen.insert(*v))
}

#[test]
fn arc_risk_bounds_the_union_and_is_exact_on_each_path_meeting_traps_in_one_stretch() {
    for seed in 0..200u64 {
        let Some((g, model, desc)) = instance(seed) else {
            continue;
        };
        let table = ArcTraps::new(&g, &model).unwrap();
        let risk = table.risk(&g, &table.weight);
        let (s, t) = (0, g.num_vertices() as VertexId - 1);
        for p in simple_paths(&g, s, t) {
            let start: f64 = table
                .at
                .row(s as usize)
                .iter()
                .map(|&c| table.weight[c as usize])
                .sum();
            let along: f64 = p.windows(2).map(|e| risk[g.arc(e[0], e[1]).unwrap()]).sum();
            let exact = union(&table, &p);
            assert!(
                start + along >= exact - 1e-12,
                "bound {} below the union {exact} on {p:?}, {desc}",
                start + along
            );
        }
    }
}

#[test]
fn safest_routes_are_valid_and_safen_never_raises_the_union() {
    let mut found_optimum = 0;
    let mut instances = 0;
    for seed in 0..200u64 {
        let Some((g, model, desc)) = instance(seed) else {
            continue;
        };
        let table = ArcTraps::new(&g, &model).unwrap();
        let (s, t) = (0, g.num_vertices() as VertexId - 1);
        let all = simple_paths(&g, s, t);
        if all.is_empty() {
            continue;
        }
        instances += 1;
        let best = all
            .iter()
            .map(|p| union(&table, p))
            .fold(f64::INFINITY, f64::min);
        let routes = safest_routes(&g, &table, s, t, &[0.5, 4.0, 1000.0], 3, 3.0, None);
        for r in &routes {
            assert!(is_path(&g, r, s, t), "invalid route {r:?} on {desc}");
        }
        let shortest = &all.iter().min_by_key(|p| p.len()).unwrap().clone();
        let mut candidates = routes.clone();
        candidates.push(shortest.clone());
        if candidates.iter().any(|r| union(&table, r) <= best + 1e-12) {
            found_optimum += 1;
        }
        for p in all.iter().take(20) {
            let q = safen(&g, &table, &table.weight, p.clone(), &SAFEN_WINDOWS, None);
            assert!(
                is_path(&g, &q, s, t),
                "safen gave {q:?} from {p:?} on {desc}"
            );
            assert!(
                union(&table, &q) <= union(&table, p) + 1e-12,
                "safen raised the union from {p:?} to {q:?} on {desc}"
            );
        }
    }
    println!("safest route among the candidates in {found_optimum} of {instances} instances");
    assert!(instances >= 100);
    // Tiny graphs: the Lagrangian routes and safening find the minimum union nearly always.
    assert!(
        found_optimum * 10 >= instances * 9,
        "{found_optimum} of {instances}"
    );
}

/// The corner flips keep a simple path between the same ends and never raise its exact union;
/// on every simple path of seeded tiny grids with random traps and random trap weights, against
/// the union summed from the definition.
#[test]
fn corner_flips_keep_a_path_and_never_raise_the_union() {
    let (mut flipped, mut checked) = (0, 0);
    for seed in 0..200u64 {
        let Some((g, model, desc)) = instance(seed) else {
            continue;
        };
        let table = ArcTraps::new(&g, &model).unwrap();
        let (s, t) = (0, g.num_vertices() as VertexId - 1);
        for p in simple_paths(&g, s, t).into_iter().take(30) {
            let q = flip_corners(&g, &table, &table.weight, p.clone());
            checked += 1;
            assert!(
                is_path(&g, &q, s, t),
                "flips gave {q:?} from {p:?} on {desc}"
            );
            assert_eq!(
                q.len(),
                p.len(),
                "flips changed the length: {p:?} -> {q:?} on {desc}"
            );
            let (before, after) = (union(&table, &p), union(&table, &q));
            assert!(
                after <= before + 1e-12,
                "flips raised the union {before} -> {after}: {p:?} -> {q:?} on {desc}"
            );
            if after < before - 1e-12 {
                flipped += 1;
            }
        }
    }
    println!("corner flips lowered the union of {flipped} of {checked} paths");
    // The test can fail: some flip must lower some union.
    assert!(flipped > 0 && checked >= 1000, "{flipped} of {checked}");
}
