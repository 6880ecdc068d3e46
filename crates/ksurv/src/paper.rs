//! The paper's experimental environment (section VI.A).
//!
//! A 50 × 50 4-connected grid with 80 axis-aligned rectangular obstacles, each with width and
//! height uniform in `1..=5` and a uniform top-left cell (clipped at the border), start `(0, 0)`
//! and goal `(49, 49)`; uniform fixed 5-disc traps with `p = 0.004`. The layout is drawn from a
//! ChaCha8 stream of the seed; the start and goal cells are kept free, and a layout in which they
//! are not connected is redrawn from the same stream.

use crate::maps::grid::{self, GridFrame};
use crate::problem::{Problem, Robot, TrapSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Side of the square grid.
pub const SIDE: usize = 50;
/// Number of rectangular obstacles.
pub const OBSTACLES: usize = 80;
/// Disc radius of the trap model.
pub const RADIUS: f64 = 5.0;
/// Probability of each disc centre.
pub const P: f64 = 0.004;

/// The mask is `side × side`, so the grid builds whenever `side²` is at most
/// [`MAX_CELLS`](crate::maps::MAX_CELLS).
const GRID: &str = "a side x side mask of at most MAX_CELLS cells";

/// The obstacle mask (`true` = free), row-major, for a seed.
pub fn layout(seed: u64) -> Vec<bool> {
    layout_sized(seed, SIDE, OBSTACLES)
}

/// [`layout`] on a `side × side` grid with `obstacles` rectangles (same rules: sides uniform
/// in 1..=5, uniform positions, redrawn until the corners are free and connected).
///
/// # Panics
///
/// This is a fixture of the experiments, not an input path: `side` must be in
/// `1..=2048` (so that the grid fits [`MAX_CELLS`](crate::maps::MAX_CELLS)).
pub fn layout_sized(seed: u64, side: usize, obstacles: usize) -> Vec<bool> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        let mut free = vec![true; side * side];
        for _ in 0..obstacles {
            let w = rng.random_range(1..=5usize);
            let h = rng.random_range(1..=5usize);
            let x0 = rng.random_range(0..side);
            let y0 = rng.random_range(0..side);
            for y in y0..(y0 + h).min(side) {
                for x in x0..(x0 + w).min(side) {
                    free[y * side + x] = false;
                }
            }
        }
        free[0] = true;
        free[side * side - 1] = true;
        let map = grid::build(side, side, &free, 4, GridFrame::Cells).expect(GRID);
        let comps = map.graph.components();
        let info = map.grid().expect("grid");
        let (s, g) = (info.vertex_of_cell[0], info.vertex_of_cell[side * side - 1]);
        if comps[s as usize] == comps[g as usize] {
            return free;
        }
    }
}

/// The paper's environment scaled to a `side × side` grid, for scaling studies: the same
/// obstacle density (80 rectangles per 2 500 cells), 5-disc traps, and `p = 0.004 · 50 / side`
/// so that a corner-to-corner route keeps about the paper's survival; `n` robots from corner
/// `(0, 0)` to corner `(side − 1, side − 1)`.
///
/// # Panics
///
/// As [`layout_sized`], and unless `1 ≤ k ≤ n`.
///
/// ```
/// let p = ksurv::paper::scaled(1, 80, 3, 1);
/// assert_eq!(p.n(), 3);
/// ```
pub fn scaled(seed: u64, side: usize, n: usize, k: usize) -> Problem {
    let free = layout_sized(seed, side, OBSTACLES * side * side / (SIDE * SIDE));
    let map = grid::build(side, side, &free, 4, GridFrame::Cells).expect(GRID);
    let info = map.grid().expect("grid");
    let robot = Robot {
        start: info.vertex_of_cell[0],
        goal: info.vertex_of_cell[side * side - 1],
    };
    let p = P * SIDE as f64 / side as f64;
    Problem::new(
        map,
        TrapSpec::Disc { radius: RADIUS, p },
        vec![robot; n],
        k,
        "<scaled paper environment>",
    )
    .expect("the scaled environment is valid")
}

/// The paper's environment for `seed` with `n` robots and parameter `k`.
///
/// # Panics
///
/// Unless `1 ≤ k ≤ n` (build other problems with [`Problem::builder`], which returns errors).
///
/// ```
/// let p = ksurv::paper::environment(1, 5, 2);
/// assert_eq!(p.robots.len(), 5);
/// assert_eq!(p.map.graph.coord(p.robots[0].goal), [49.0, 49.0]);
/// ```
pub fn environment(seed: u64, n: usize, k: usize) -> Problem {
    let free = layout(seed);
    let map = grid::build(SIDE, SIDE, &free, 4, GridFrame::Cells).expect(GRID);
    let info = map.grid().expect("grid");
    let robot = Robot {
        start: info.vertex_of_cell[0],
        goal: info.vertex_of_cell[SIDE * SIDE - 1],
    };
    Problem::new(
        map,
        TrapSpec::Disc {
            radius: RADIUS,
            p: P,
        },
        vec![robot; n],
        k,
        "<paper environment>",
    )
    .expect("the paper environment is valid")
}

/// The environment as inline grid rows (`.` free, `@` obstacle), e.g. to write a problem file.
pub fn rows(seed: u64) -> Vec<String> {
    layout(seed)
        .chunks(SIDE)
        .map(|r| r.iter().map(|&f| if f { '.' } else { '@' }).collect())
        .collect()
}
