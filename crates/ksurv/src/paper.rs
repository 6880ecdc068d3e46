//! The paper's experimental environment (section VI.A, SPEC section 5).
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

/// The obstacle mask (`true` = free), row-major, for a seed.
pub fn layout(seed: u64) -> Vec<bool> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        let mut free = vec![true; SIDE * SIDE];
        for _ in 0..OBSTACLES {
            let w = rng.random_range(1..=5usize);
            let h = rng.random_range(1..=5usize);
            let x0 = rng.random_range(0..SIDE);
            let y0 = rng.random_range(0..SIDE);
            for y in y0..(y0 + h).min(SIDE) {
                for x in x0..(x0 + w).min(SIDE) {
                    free[y * SIDE + x] = false;
                }
            }
        }
        free[0] = true;
        free[SIDE * SIDE - 1] = true;
        let map = grid::build(SIDE, SIDE, &free, 4, GridFrame::Cells);
        let comps = map.graph.components();
        let info = map.grid().expect("grid");
        let (s, g) = (info.vertex_of_cell[0], info.vertex_of_cell[SIDE * SIDE - 1]);
        if comps[s as usize] == comps[g as usize] {
            return free;
        }
    }
}

/// The paper's environment for `seed` with `n` robots and parameter `k`.
///
/// ```
/// let p = ksurv::paper::environment(1, 5, 2);
/// assert_eq!(p.robots.len(), 5);
/// assert_eq!(p.map.graph.coord(p.robots[0].goal), [49.0, 49.0]);
/// ```
pub fn environment(seed: u64, n: usize, k: usize) -> Problem {
    let free = layout(seed);
    let map = grid::build(SIDE, SIDE, &free, 4, GridFrame::Cells);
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
