//! Library use: build a problem in code, evaluate hand-made paths, then plan.
//!
//! Run with `cargo run --release -p ksurv --example library`.

use ksurv::{Method, Neighborhood, PlanOptions, Problem};

fn main() -> Result<(), ksurv::Error> {
    // A 12 x 6 grid with a wall in the middle, open at the top and the bottom; three robots
    // cross it from cell (0, 3) to cell (11, 3) under disc traps, and two of them must arrive.
    let rows = [
        "............",
        ".....@......",
        ".....@......",
        ".....@......",
        ".....@......",
        "............",
    ];
    let problem = Problem::builder()
        .grid(&rows, Neighborhood::Four)
        .disc_traps(1.5, 0.05)
        .robots(3, (0, 3), (11, 3))
        .k(2)
        .build()?;

    // Hand-made paths, named by cells: two robots over the top, one along the bottom.
    let top = (0..=3).rev().map(|y| (0, y));
    let over = problem.path(
        top.chain((1..=11).map(|x| (x, 0)))
            .chain((1..=3).map(|y| (11, y))),
    )?;
    let bottom = (3..=5).map(|y| (0, y)).chain((1..=11).map(|x| (x, 5)));
    let under = problem.path(bottom.chain((3..=4).rev().map(|y| (11, y))))?;
    let hand = problem.evaluate(&[over.clone(), over, under], Method::Exact)?;
    let d = &hand.distribution;
    println!(
        "hand-made paths: Survive_2 = {:.6}, distribution {d:?}",
        hand.survive_k(2)
    );

    let plan = problem.plan(&PlanOptions::default())?;
    println!(
        "planned paths:   Survive_2 = {:.6}",
        plan.evaluation.survive_k(2)
    );
    for (i, p) in plan.paths.iter().enumerate() {
        let survival = plan.evaluation.survival[i];
        println!("  robot {i}: {} vertices, survival {survival:.4}", p.len());
    }
    Ok(())
}
