//! Unit tests of the Monte Carlo sampler against exact values and closed forms.

use super::*;
use crate::maps::MapSource;
use crate::traps::hazard::{Profile, Shape};
use crate::{Problem, VertexRef};

/// Problems of each sampler: fixed discs (the paper's), variable discs, a hazard field.
fn problems() -> Vec<(Problem, Vec<Vec<u32>>)> {
    let paper = crate::paper::environment(1, 5, 2);
    let rows: Vec<String> = (0..6)
        .map(|y| {
            (0..9)
                .map(|x| {
                    if x == 4 && (1..5).contains(&y) {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    let grid = |b: crate::ProblemBuilder| {
        b.source(MapSource::Grid {
            rows: rows.clone(),
            neighborhood: 4,
        })
        .robots(3, VertexRef::Cell(0, 2), VertexRef::Cell(8, 2))
        .k(1)
        .build()
        .unwrap()
    };
    let variable = grid(Problem::builder().variable_disc_traps(1.5, 0.05));
    let lethality = Profile {
        shape: Shape::Linear { radius: 2.0 },
        peak: 0.6,
    };
    let field = grid(Problem::builder().hazard_field(0.05, lethality));
    [paper, variable, field]
        .into_iter()
        .map(|p| {
            let paths = p.plan(&Default::default()).unwrap().paths;
            (p, paths)
        })
        .collect()
}

#[test]
fn estimate_with_gives_the_figures_of_estimate_and_each_sample() {
    // Sample counts past a chunk and not a multiple of it, to cover the last, short chunk.
    for (p, paths) in problems() {
        let fs = crate::eval::forbids(&p.traps, &p.map.graph, &paths);
        for samples in [1, 1000, 3 * CHUNK + 17] {
            let plain = estimate(&p.traps, &fs, samples, 9).unwrap();
            let flag = AtomicBool::new(false);
            let quiet = estimate_with::<u8>(&p.traps, &fs, samples, 9, Some(&flag), None).unwrap();
            assert_eq!(quiet, plain);
            let mut each = vec![u16::MAX; samples as usize];
            let e = estimate_with(&p.traps, &fs, samples, 9, None, Some(&mut each)).unwrap();
            assert_eq!(e, plain);
            let mut histogram = vec![0u64; paths.len() + 1];
            each.iter().for_each(|&s| histogram[s as usize] += 1);
            assert_eq!(histogram, plain.counts);
            // The first samples of a longer run are the samples of a shorter one.
            if samples > 1000 {
                let mut short = vec![0u8; 1000];
                estimate_with(&p.traps, &fs, 1000, 9, None, Some(&mut short)).unwrap();
                let long: Vec<u8> = each[..1000].iter().map(|&s| s as u8).collect();
                assert_eq!(short, long);
            }
        }
    }
}

#[test]
fn estimate_with_is_cancelled_by_its_flag() {
    let (p, paths) = problems().swap_remove(0);
    let fs = crate::eval::forbids(&p.traps, &p.map.graph, &paths);
    let flag = AtomicBool::new(true);
    let e = estimate_with::<u8>(&p.traps, &fs, 10 * CHUNK, 1, Some(&flag), None).unwrap_err();
    assert_eq!(e.to_string(), CANCELLED);
    // Set from another thread during a long estimate: it stops within a chunk or two.
    let flag = AtomicBool::new(false);
    let started = std::time::Instant::now();
    let e = std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(std::time::Duration::from_millis(100));
            flag.store(true, Ordering::Relaxed);
        });
        estimate_with::<u8>(&p.traps, &fs, MAX_SAMPLES, 1, Some(&flag), None)
    });
    assert_eq!(e.unwrap_err().to_string(), CANCELLED);
    assert!(started.elapsed() < std::time::Duration::from_secs(5));
}

#[test]
fn estimate_with_checks_the_survivors_slice() {
    let (p, paths) = problems().swap_remove(0);
    let fs = crate::eval::forbids(&p.traps, &p.map.graph, &paths);
    let mut short = vec![0u8; 9];
    let e = estimate_with(&p.traps, &fs, 10, 1, None, Some(&mut short)).unwrap_err();
    assert_eq!(e.to_string(), "9 survivor counts for 10 samples");
    let many: Vec<Arc<Forbid>> = (0..300).map(|i| fs[i % fs.len()].clone()).collect();
    let mut small = vec![0u8; 10];
    let e = estimate_with(&p.traps, &many, 10, 1, None, Some(&mut small)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the survivor counts' type cannot hold n = 300"
    );
    let mut wide = vec![0u16; 10];
    let e = estimate_with(&p.traps, &many, 10, 1, None, Some(&mut wide)).unwrap();
    assert_eq!(e, estimate(&p.traps, &many, 10, 1).unwrap());
}
