//! The Rust side of BENCHMARKS.md's "Python overhead": plans one problem file REPEAT times with
//! the library (`Problem::plan`, default options but k) and prints the wall time of each plan.
//! `plan_timing.py` does the same through the Python package.
//!
//! `cargo run --release --manifest-path python/Cargo.toml --example plan_timing -- PROBLEM K REPEAT`

use ksurv::{PlanOptions, Problem};
use std::time::Instant;

fn main() -> Result<(), ksurv::Error> {
    let a: Vec<String> = std::env::args().collect();
    let path = a.get(1).map_or("docs/demo-problem.json", String::as_str);
    let k: usize = a.get(2).map_or(1, |s| s.parse().expect("K"));
    let repeat: usize = a.get(3).map_or(20, |s| s.parse().expect("REPEAT"));
    let mut problem = Problem::from_file(path.as_ref())?;
    problem.k = k;
    let mut ms = Vec::with_capacity(repeat);
    let mut survivability = 0.0;
    for _ in 0..repeat {
        let t = Instant::now();
        let plan = problem.plan(&PlanOptions::default())?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
        survivability = plan.evaluation.survive_k(k);
    }
    println!("survivability {survivability}");
    println!(
        "ms {}",
        ms.iter()
            .map(|m| format!("{m:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    Ok(())
}
