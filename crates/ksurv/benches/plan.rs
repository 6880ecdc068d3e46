//! One plan per method row of the paper's experiment (docs/FORMATS.md): the environment of seed 1,
//! n = 5, w = 100, T = 3, k = 1, for each of the 12 rows of [`ksurv::experiment::rows`] (the
//! paper's 11 with its one-path local search, and ksurv's default). Each iteration is a full
//! [`plan`] call, generation included, as one row of `ksurv bench paper` measures it.
//!
//! Run: `cargo bench --bench plan -- --warm-up-time 1 --measurement-time 5` (plans take 0.1–3 s,
//! so criterion takes its minimum of 10 samples).

use criterion::{criterion_group, criterion_main, Criterion};
use ksurv::experiment::rows;
use ksurv::plan::heuristic::plan;
use std::hint::black_box;

const SEED: u64 = 1;

fn bench_rows(c: &mut Criterion) {
    let problem = ksurv::paper::environment(SEED, 5, 1);
    let mut group = c.benchmark_group("plan_k1");
    group.sample_size(10);
    for row in rows() {
        let opts = row.options(SEED);
        let id = row.name().replace(" + ", "+").replace(' ', "_");
        group.bench_function(id, |b| {
            b.iter(|| plan(black_box(&problem), 1, &opts).expect("plan"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_rows);
criterion_main!(benches);
