//! Scaling benchmarks: how exact evaluation and planning grow with the number of
//! paths, the window width and the number of robots.
//!
//! * `window/m100_wW`: exact distribution of 100 distinct paths in a band where each trap
//!   blocks `W` consecutive paths (window width `W`), listed in a scrambled order so that the
//!   sweep must find the order itself. Target: `W = 16` in ≤ 50 ms.
//! * `plan/nN_kK`: the default heuristic plan on the paper's environment (seed 1) for `N`
//!   robots, generation included. Targets (whole process, 2 cores): n = 20 ≤ 1 s, n = 50 ≤ 5 s,
//!   n = 100 ≤ 20 s.
//!
//! Run: `cargo bench -p ksurv --bench scale -- --warm-up-time 1 --measurement-time 5`.

use criterion::{criterion_group, criterion_main, Criterion};
use ksurv::eval::window::{distribution, plan_sweep};
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::traps::{FixedTraps, Forbid, TrapModel};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

/// `m` paths; trap `t` blocks paths `t − span + 1 ..= t`; scrambled.
fn band(m: usize, span: usize) -> (TrapModel, Vec<Forbid>) {
    let nt = m + span;
    let model = TrapModel::Fixed(
        FixedTraps::new((0..nt).map(|t| (vec![t as u32], 0.01)).collect(), nt).unwrap(),
    );
    let mut forbids: Vec<Forbid> = (0..m)
        .map(|c| Forbid::Fixed((c..c + span).map(|t| t as u32).collect()))
        .collect();
    forbids.shuffle(&mut ChaCha8Rng::seed_from_u64(1));
    (model, forbids)
}

fn window(c: &mut Criterion) {
    let mut group = c.benchmark_group("window");
    group.sample_size(10);
    for w in [4, 8, 12, 16] {
        let (model, forbids) = band(100, w);
        let classes: Vec<&Forbid> = forbids.iter().collect();
        let weights = vec![1; 100];
        let sweep = plan_sweep(&model, &classes, &weights, None).unwrap();
        assert_eq!(sweep.width, w, "the sweep finds the band");
        group.bench_function(format!("m100_w{w}"), |b| {
            b.iter(|| {
                let sweep = plan_sweep(&model, &classes, &weights, None).unwrap();
                black_box(distribution(&model, &classes, &weights, &sweep).unwrap())
            })
        });
    }
    group.finish();
}

fn planner(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    for (n, k) in [
        (5, 1),
        (10, 1),
        (20, 1),
        (20, 10),
        (50, 1),
        (50, 25),
        (100, 1),
        (100, 50),
    ] {
        let problem = ksurv::paper::environment(1, n, k);
        group.bench_function(format!("n{n}_k{k}"), |b| {
            b.iter(|| black_box(plan(&problem, k, &HeuristicOptions::default()).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, window, planner);
criterion_main!(benches);
