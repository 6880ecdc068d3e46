use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::traps::ForbidScratch;
use std::time::Duration;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seed: u64 = a[1].parse().unwrap();
    let k: usize = a[2].parse().unwrap();
    let tl: f64 = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let problem = ksurv::paper::environment(seed, 5, k);
    let g = &problem.map.graph;
    let base = HeuristicOptions {
        seed,
        ..Default::default()
    };
    let d = plan(&problem, k, &base).unwrap();
    let t = plan(
        &problem,
        k,
        &HeuristicOptions {
            time_limit: Some(Duration::from_secs_f64(tl)),
            ..base
        },
    )
    .unwrap();
    let mut s = ForbidScratch::default();
    if a.len() > 4 {
        let info = problem.map.grid().unwrap();
        let mut grid = vec![vec!['.'; 50]; 50];
        for y in 0..50 {
            for x in 0..50 {
                if !info.passable(x, y) {
                    grid[y][x] = '#';
                }
            }
        }
        for &v in &d.paths[0] {
            let (x, y) = info.cell(v);
            grid[y][x] = 'd';
        }
        for &v in &t.paths[0] {
            let (x, y) = info.cell(v);
            grid[y][x] = if grid[y][x] == 'd' { '*' } else { 't' };
        }
        for r in grid {
            println!("{}", r.into_iter().collect::<String>());
        }
    }
    for (name, out) in [("default", &d), ("tl", &t)] {
        println!("{name}: {:.5}", out.evaluation.survive_k(k));
        let mut seen: Vec<&Vec<u32>> = Vec::new();
        for p in &out.paths {
            if seen.contains(&p) {
                continue;
            }
            seen.push(p);
            let mult = out.paths.iter().filter(|q| *q == p).count();
            let f = problem.traps.forbid(g, p, &mut s);
            let shared: Vec<usize> = seen
                .iter()
                .map(|q| {
                    let fq = problem.traps.forbid(g, q, &mut s);
                    f.ids().iter().filter(|c| fq.ids().contains(c)).count()
                })
                .collect();
            println!(
                "  x{mult} len {} |F| {} overlap with earlier {:?}",
                p.len(),
                f.len(),
                shared
            );
        }
    }
}
#[allow(dead_code)]
fn x() {}
