//! The search's fallback for a response its [`Scorer`] declines (a team past [`MAX_LATTICE`]
//! lattice points): the values come from the evaluator on the defended problem, and the
//! greedy ranks the sites by proxy. Checked against an independent reference, the sum over
//! which placed hazards are present of the chance that at least `k` robots, each surviving
//! independently given them, get through (the problem has no other trap).

use super::oracle::{Attacker, Tracker};
use super::search::Game;
use super::{DefenceHazard, Scorer, MAX_LATTICE};
use crate::graph::VertexId;
use crate::plan::heuristic::HeuristicOptions;
use crate::problem::Problem;
use crate::progress::Silent;
use crate::traps::hazard::{Profile, Shape};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::time::Duration;

const N: usize = 14;
const K: usize = 10;

/// Start 0 and goal 1 far below and above a row of `N` vertices `2..2 + N` at `(i, 0)`; robot
/// `i` goes through vertex `2 + i`, so every robot has its own route.
fn fan() -> (Problem, Vec<Vec<VertexId>>) {
    let mut vertices = vec![
        serde_json::json!([6.5, -20.0]),
        serde_json::json!([6.5, 20.0]),
    ];
    let mut edges = Vec::new();
    for i in 0..N {
        vertices.push(serde_json::json!([i as f64, 0.0]));
        edges.push(serde_json::json!([0, 2 + i]));
        edges.push(serde_json::json!([2 + i, 1]));
    }
    let json = serde_json::json!({
        "map": {"graph": {"vertices": vertices, "edges": edges}},
        "traps": {"model": "fixed", "traps": []},
        "robots": {"count": N, "start": 0, "goal": 1},
        "k": K
    });
    let problem = Problem::from_json(&json, std::path::Path::new("."), "fan.json").unwrap();
    let paths = (0..N).map(|i| vec![0, 2 + i as VertexId, 1]).collect();
    (problem, paths)
}

fn hazard() -> DefenceHazard {
    DefenceHazard {
        p: 0.6,
        lethality: Profile {
            shape: Shape::Linear { radius: 2.5 },
            peak: 1.0,
        },
    }
}

/// The reference: robot `i` meets a hazard at site vertex `2 + j` at distance `|i − j|`.
fn reference(placement: &[usize], h: &DefenceHazard) -> f64 {
    let mut total = 0.0;
    for present in 0..1usize << placement.len() {
        let mut pr = 1.0;
        let mut alive = [1.0f64; N];
        for (b, &j) in placement.iter().enumerate() {
            if present >> b & 1 == 1 {
                pr *= h.p;
                for (i, a) in alive.iter_mut().enumerate() {
                    *a *= 1.0 - h.lethality.lethality(i.abs_diff(j) as f64);
                }
            } else {
                pr *= 1.0 - h.p;
            }
        }
        // Chance that at least K of the independent robots survive.
        let mut dist = vec![1.0f64];
        for &a in &alive {
            let mut next = vec![0.0; dist.len() + 1];
            for (c, &d) in dist.iter().enumerate() {
                next[c] += d * (1.0 - a);
                next[c + 1] += d * a;
            }
            dist = next;
        }
        total += pr * dist[K..].iter().sum::<f64>();
    }
    total
}

#[test]
fn the_fallback_scores_a_team_past_the_lattice_exactly() {
    let (problem, paths) = fan();
    let h = hazard();
    let sites: Vec<VertexId> = (2..2 + N as VertexId).collect();
    let scorer = Scorer::new(&problem, &paths, &sites, &h).unwrap();
    const { assert!(1usize << N > MAX_LATTICE) };
    assert!(!scorer.exact(), "the scorer declines {N} soft routes");
    assert_eq!(scorer.value(&[0]), None);
    assert!((scorer.undefended - 1.0).abs() < 1e-12);

    let tracker = Tracker::new(&Silent, problem.n());
    let att = Attacker::new(&problem, &sites, &h, HeuristicOptions::default(), &tracker);
    let mut g = Game {
        att,
        pool: Vec::new(),
        budget: 3,
        direct: HashMap::new(),
        exact_responses: None,
        end: None,
        plan_time: Duration::ZERO,
        rng: ChaCha8Rng::seed_from_u64(1),
    };
    g.add(&paths).unwrap();
    let placements: [&[usize]; 6] = [&[], &[0], &[6], &[0, 13], &[5, 6, 7], &[2, 6, 10]];
    for p in placements {
        let want = reference(p, &h);
        let got = g.objective(p).unwrap();
        assert!(
            (got - want).abs() < 1e-9,
            "placement {p:?}: {got} against {want}"
        );
        // The order of the sites does not matter, and the value is kept.
        let mut rev = p.to_vec();
        rev.reverse();
        assert_eq!(g.objective(&rev).unwrap(), got, "placement {p:?}");
    }

    // The greedy on the kept response alone (no re-plans): each step the site of least exact
    // value among the proxy's shortlist, which here holds the middle sites.
    let chosen = g.greedy(Vec::new(), 0, &tracker).unwrap();
    assert_eq!(chosen.len(), 3);
    let value = g.objective(&chosen).unwrap();
    assert!((value - reference(&chosen, &h)).abs() < 1e-9, "{chosen:?}");
    // No placement of three sites does better by more than a greedy's usual margin, and the
    // greedy beats the worst placement by far.
    let mut best = f64::INFINITY;
    let mut worst = 0.0f64;
    for a in 0..N {
        for b in a + 1..N {
            for c in b + 1..N {
                let v = reference(&[a, b, c], &h);
                best = best.min(v);
                worst = worst.max(v);
            }
        }
    }
    assert!(
        value <= best * 1.05,
        "greedy {chosen:?} {value} against the best {best}"
    );
    assert!(value < worst - 0.05, "greedy {value}, worst {worst}");
}
