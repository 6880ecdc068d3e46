//! A big random MovingAI grid at the paper's obstacle density, with a problem file, for the
//! "Big maps" measurements of BENCHMARKS.md:
//! `cargo run --release -p ksurv --example big_grid -- OUT_DIR [SIZE] [RADIUS] [P] [ROBOTS] [SEED]`.
//!
//! The grid is `SIZE × SIZE` (1000), 4-connected, with `32 · SIZE² / 1000` random rectangles of
//! sides `1..=5` placed uniformly (80 per 2 500 cells, the paper's density). Cells (0, 0) and
//! (SIZE−1, SIZE−1) are kept free, and the seed is advanced until they are connected. Writes
//! `OUT_DIR/big-SIZE.map` and `OUT_DIR/big-SIZE-rRADIUS.json` (disc traps of `RADIUS` (5) with
//! probability `P` (5e-5), `ROBOTS` (5) robots corner to corner, k = 1).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::fmt::Write as _;

/// The passability mask (row-major) of a random grid.
fn random_grid(size: usize, seed: u64) -> Vec<bool> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut free = vec![true; size * size];
    for _ in 0..size * size * 32 / 1000 {
        let (w, h) = (rng.random_range(1..=5usize), rng.random_range(1..=5usize));
        let (x0, y0) = (rng.random_range(0..size), rng.random_range(0..size));
        for y in y0..(y0 + h).min(size) {
            for x in x0..(x0 + w).min(size) {
                free[y * size + x] = false;
            }
        }
    }
    free[0] = true;
    free[size * size - 1] = true;
    free
}

/// Is the last cell reachable from the first by 4-connected moves?
fn connected(free: &[bool], size: usize) -> bool {
    let mut seen = vec![false; free.len()];
    let mut queue = VecDeque::from([0usize]);
    seen[0] = true;
    while let Some(c) = queue.pop_front() {
        let (x, y) = (c % size, c / size);
        let next = [
            (x > 0).then(|| c - 1),
            (x + 1 < size).then(|| c + 1),
            (y > 0).then(|| c - size),
            (y + 1 < size).then(|| c + size),
        ];
        for n in next.into_iter().flatten() {
            if free[n] && !seen[n] {
                seen[n] = true;
                queue.push_back(n);
            }
        }
    }
    seen[free.len() - 1]
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let out = std::path::PathBuf::from(arg(1, "."));
    let size: usize = arg(2, "1000").parse().expect("size");
    let radius: f64 = arg(3, "5").parse().expect("radius");
    let p: f64 = arg(4, "5e-5").parse().expect("p");
    let robots: usize = arg(5, "5").parse().expect("robots");
    let mut seed: u64 = arg(6, "1").parse().expect("seed");
    let free = loop {
        let free = random_grid(size, seed);
        if connected(&free, size) {
            break free;
        }
        seed += 1;
    };
    let mut map = format!("type octile\nheight {size}\nwidth {size}\nmap\n");
    for row in free.chunks(size) {
        map.extend(row.iter().map(|&f| if f { '.' } else { '@' }));
        map.push('\n');
    }
    std::fs::create_dir_all(&out).expect("output directory");
    let map_name = format!("big-{size}.map");
    std::fs::write(out.join(&map_name), map).expect("write map");
    let mut problem = String::new();
    writeln!(
        problem,
        "{{\"map\": {{\"movingai\": \"{map_name}\", \"neighborhood\": 4}}, \
         \"traps\": {{\"model\": \"disc\", \"radius\": {radius}, \"p\": {p:e}}}, \
         \"robots\": {{\"count\": {robots}, \"start\": [0, 0], \"goal\": [{g}, {g}]}}, \"k\": 1}}",
        g = size - 1
    )
    .expect("format");
    let name = format!("big-{size}-r{radius}.json");
    std::fs::write(out.join(&name), problem).expect("write problem");
    let n_free = free.iter().filter(|&&f| f).count();
    println!(
        "{}: {n_free} free cells, seed {seed}",
        out.join(name).display()
    );
}
