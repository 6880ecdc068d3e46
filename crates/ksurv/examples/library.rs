//! Library use: build a problem in code, evaluate hand-made paths, then plan.
//!
//! Run with `cargo run --release -p ksurv --example library`.

use ksurv::eval::{evaluate, Method};
use ksurv::maps::grid;
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::problem::{Problem, Robot, TrapSpec};

fn main() -> Result<(), ksurv::Error> {
    // A 12 x 6 grid with a wall in the middle, open at the top and the bottom.
    let rows: Vec<String> = [
        "............",
        ".....@......",
        ".....@......",
        ".....@......",
        ".....@......",
        "............",
    ]
    .iter()
    .map(|r| r.to_string())
    .collect();
    let map = grid::from_rows(&rows, 4, "<code>", "grid")?;
    let cell = |x: usize, y: usize| map.grid().expect("grid").vertex_of_cell[y * 12 + x];
    let (s, g) = (cell(0, 3), cell(11, 3));
    let robots = vec![Robot { start: s, goal: g }; 3];
    let problem = Problem::new(
        map.clone(),
        TrapSpec::Disc {
            radius: 1.5,
            p: 0.05,
        },
        robots,
        2,
        "<code>",
    )?;

    // Two robots over the top, one along the bottom.
    let top: Vec<_> = (0..=3)
        .rev()
        .map(|y| cell(0, y))
        .chain([(0, 0)].into_iter().skip(1).map(|(x, y)| cell(x, y)))
        .collect();
    let mut over = top;
    over.extend((1..=11).map(|x| cell(x, 0)));
    over.extend((1..=3).map(|y| cell(11, y)));
    let mut under: Vec<_> = (3..=5).map(|y| cell(0, y)).collect();
    under.extend((1..=11).map(|x| cell(x, 5)));
    under.extend((3..=4).rev().map(|y| cell(11, y)));
    let paths = vec![over.clone(), over, under];
    for (i, p) in paths.iter().enumerate() {
        problem
            .check_path(i, p)
            .map_err(|m| ksurv::Error::input("<code>", format!("paths[{i}]"), m))?;
    }
    let e = evaluate(
        &problem.traps,
        &problem.map.graph,
        &paths,
        problem.k,
        Method::Exact,
    )?;
    println!(
        "hand-made paths: Survive_2 = {:.6}, distribution {:?}",
        e.survive_k(2),
        e.distribution
    );

    let out = plan(&problem, problem.k, &HeuristicOptions::default())?;
    println!(
        "planned paths:   Survive_2 = {:.6}",
        out.evaluation.survive_k(2)
    );
    for (i, p) in out.paths.iter().enumerate() {
        println!(
            "  robot {i}: {} vertices, survival {:.4}",
            p.len(),
            out.evaluation.survival[i]
        );
    }
    Ok(())
}
