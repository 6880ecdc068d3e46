//! Seeded random grids with disc traps of random weights, and a union weight summed afresh
//! from the vertices' trap lists: the shared ground of the safest-route moves' reference tests
//! ([`super::slide`], [`super::beam`]).

use crate::graph::{Graph, VertexId};
use crate::plan::safest::ArcTraps;
use crate::traps::TrapModel;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;
use std::ops::Range;

/// A random grid of `widths × heights` cells (4 neighbours, or 8 when `seed` is a multiple of
/// 3), each an obstacle with probability `obstacles` except the first and the last, with disc
/// traps of a radius in `radii` and random weights in `[0.01, 1)`.
pub(super) fn grid(
    rng: &mut ChaCha8Rng,
    seed: u64,
    widths: Range<usize>,
    heights: Range<usize>,
    obstacles: f64,
    radii: Range<f64>,
) -> (Graph, ArcTraps, Vec<f64>) {
    let (w, h) = (rng.random_range(widths), rng.random_range(heights));
    let mut rows: Vec<String> = (0..h)
        .map(|_| {
            (0..w)
                .map(|_| if rng.random_bool(obstacles) { '@' } else { '.' })
                .collect()
        })
        .collect();
    rows[0].replace_range(0..1, ".");
    rows[h - 1].replace_range(w - 1..w, ".");
    let neighbours = if seed.is_multiple_of(3) { 8 } else { 4 };
    let map = crate::maps::grid::from_rows(&rows, neighbours, "x", "grid").unwrap();
    let radius = rng.random_range(radii);
    let model = TrapModel::Fixed(crate::traps::disc::build_disc(&map, radius, 0.1));
    let table = ArcTraps::new(&map.graph, &model).unwrap();
    let base = (0..table.weight.len())
        .map(|_| rng.random_range(0.01..1.0))
        .collect();
    (map.graph, table, base)
}

/// The exact union weight of `route` under `base`, from the vertices' trap lists.
pub(super) fn union(table: &ArcTraps, base: &[f64], route: &[VertexId]) -> f64 {
    let traps: BTreeSet<u32> = route
        .iter()
        .flat_map(|&v| table.at.row(v as usize).iter().copied())
        .collect();
    traps.iter().map(|&c| base[c as usize]).sum()
}
