//! Unit tests of the safest-route search and the exact union scores.

use super::{ArcTraps, Outside};
use crate::graph::VertexId;
use crate::traps::TrapModel;
use rand::{Rng, SeedableRng};

/// The window weights kept by [`Outside`] as vertices join and leave are, bit for bit, the
/// sums over the traps that no outside vertex meets, computed afresh.
#[test]
fn kept_window_weights_are_fresh_sums() {
    let rows: Vec<String> = ["........", ".@@.....", "....@...", "........", "..@....."]
        .iter()
        .map(|r| r.to_string())
        .collect();
    let map = crate::maps::grid::from_rows(&rows, 8, "x", "grid").unwrap();
    let g = &map.graph;
    let model = TrapModel::Fixed(crate::traps::disc::build_disc(&map, 1.5, 0.1));
    let table = ArcTraps::new(g, &model).unwrap();
    let nv = g.num_vertices() as VertexId;
    for seed in 0..50u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let charge: Vec<f64> = (0..table.weight.len())
            .map(|_| rng.random_range(0.01..3.0))
            .collect();
        let mut out = Outside::new(&table, g.arc_lengths(), charge.clone());
        let mut outside = vec![0u32; nv as usize];
        for _ in 0..40 {
            let v = rng.random_range(0..nv);
            let add = outside[v as usize] == 0 || rng.random_bool(0.5);
            if add {
                outside[v as usize] += 1;
            } else {
                outside[v as usize] -= 1;
            }
            out.moved(v, add);
            // All weights were kept from the moves before: this one must have renewed them.
            for arc in 0..g.num_arcs() {
                let mut fresh = g.arc_lengths()[arc];
                for &c in table.new.row(arc) {
                    let met = (0..nv)
                        .any(|u| outside[u as usize] > 0 && table.at.row(u as usize).contains(&c));
                    if !met {
                        fresh += charge[c as usize];
                    }
                }
                assert_eq!(
                    out.weight(arc),
                    fresh,
                    "seed {seed}, arc {arc}, outside {outside:?}"
                );
            }
        }
        out.reset();
        for arc in 0..g.num_arcs() {
            let full = table
                .new
                .row(arc)
                .iter()
                .fold(g.arc_lengths()[arc], |x, &c| x + charge[c as usize]);
            assert_eq!(out.weight(arc), full, "seed {seed}, arc {arc} after reset");
        }
    }
}
