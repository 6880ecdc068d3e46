//! `ksurv::defend` against brute force on tiny graphs: every placement, and for each every team
//! of simple paths, evaluated exactly; and the scorer, the defended problem and the defence
//! block's parsing against their references.

use ksurv::defend::{
    defend, defended, defended_json, parse_defence, take_defence, Defence, DefenceHazard,
    DefendOptions, Scorer, SearchMode, Sites,
};
use ksurv::eval::{evaluate, Method};
use ksurv::plan::{plan_report, Planner};
use ksurv::traps::hazard::{Profile, Shape};
use ksurv::{PlanOptions, Problem};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::path::Path;

/// A random connected graph of 12 vertices on a 4 × 3 lattice (grid edges, some dropped, some
/// diagonals added), start 0 and goal 11, with three fixed traps.
fn tiny_json(seed: u64, n: usize, k: usize) -> Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        let vertices: Vec<[f64; 2]> = (0..12).map(|i| [(i % 4) as f64, (i / 4) as f64]).collect();
        let mut edges = Vec::new();
        for i in 0..12usize {
            let (x, y) = (i % 4, i / 4);
            if x < 3 && rng.random::<f64>() < 0.85 {
                edges.push([i, i + 1]);
            }
            if y < 2 && rng.random::<f64>() < 0.85 {
                edges.push([i, i + 4]);
            }
            if x < 3 && y < 2 && rng.random::<f64>() < 0.3 {
                edges.push([i, i + 5]);
            }
        }
        let traps: Vec<Value> = (0..3)
            .map(|_| {
                let a = rng.random_range(1..11);
                let b = rng.random_range(1..11);
                json!({"vertices": [a, b], "p": rng.random_range(0.05..0.3)})
            })
            .collect();
        let v = json!({
            "map": {"graph": {"vertices": vertices, "edges": edges}},
            "traps": {"model": "fixed", "traps": traps},
            "robots": {"count": n, "start": 0, "goal": 11},
            "k": k
        });
        if let Ok(p) = Problem::from_json(&v, Path::new("."), "tiny") {
            if simple_paths(&p).len() >= 4 {
                return v;
            }
        }
    }
}

/// The vertex sets of the simple paths from robot 0's start to its goal, the minimal ones only
/// (a path through a superset of another's vertices is never better).
fn simple_paths(p: &Problem) -> Vec<Vec<u32>> {
    let g = &p.map.graph;
    let (s, t) = (p.robots[0].start, p.robots[0].goal);
    let mut out: Vec<Vec<u32>> = Vec::new();
    let mut stack = vec![s];
    fn dfs(g: &ksurv::graph::Graph, t: u32, stack: &mut Vec<u32>, out: &mut Vec<Vec<u32>>) {
        let v = *stack.last().unwrap();
        if v == t {
            out.push(stack.clone());
            return;
        }
        for &w in g.neighbors(v) {
            if !stack.contains(&w) {
                stack.push(w);
                dfs(g, t, stack, out);
                stack.pop();
            }
        }
    }
    dfs(g, t, &mut stack, &mut out);
    let sets: Vec<Vec<u32>> = out
        .iter()
        .map(|p| {
            let mut s = p.clone();
            s.sort_unstable();
            s
        })
        .collect();
    let subset = |a: &[u32], b: &[u32]| a.iter().all(|x| b.contains(x));
    (0..out.len())
        .filter(|&i| {
            !(0..out.len()).any(|j| {
                j != i && subset(&sets[j], &sets[i]) && (sets[j].len() < sets[i].len() || j < i)
            })
        })
        .map(|i| out[i].clone())
        .collect()
}

/// The defended problem as the test builds it: the hazards appended by hand, ids as `at`.
fn reference_problem(v: &Value, sites: &[u32], p: f64, lethality: &Value) -> Problem {
    let mut v = v.clone();
    let hz: Vec<Value> = sites
        .iter()
        .map(|s| json!({"at": s, "p": p, "lethality": lethality}))
        .collect();
    let traps = v["traps"].clone();
    v["traps"] = json!([traps, {"model": "hazards", "hazards": hz}]);
    Problem::from_json(&v, Path::new("."), "reference").unwrap()
}

/// The attacker's optimum against a placement, by enumeration of teams of minimal paths.
fn brute_optimum(v: &Value, sites: &[u32], p: f64, lethality: &Value, paths: &[Vec<u32>]) -> f64 {
    let problem = reference_problem(v, sites, p, lethality);
    let (n, k) = (problem.n(), problem.k);
    let mut best = 0.0f64;
    let mut idx = vec![0usize; n];
    loop {
        let team: Vec<Vec<u32>> = idx.iter().map(|&i| paths[i].clone()).collect();
        let e = evaluate(&problem.traps, &problem.map.graph, &team, k, Method::Exact).unwrap();
        best = best.max(e.survive_k(k));
        // Next non-decreasing index tuple.
        let Some(i) = (0..n).rev().find(|&i| idx[i] + 1 < paths.len()) else {
            return best;
        };
        idx[i] += 1;
        for j in i + 1..n {
            idx[j] = idx[i];
        }
    }
}

fn placements(n: usize, b: usize) -> Vec<Vec<u32>> {
    let mut out = Vec::new();
    let mut c: Vec<usize> = (0..b).collect();
    loop {
        out.push(c.iter().map(|&i| i as u32).collect());
        let Some(i) = (0..b).rev().find(|&i| c[i] < n - b + i) else {
            return out;
        };
        c[i] += 1;
        for j in i + 1..b {
            c[j] = c[j - 1] + 1;
        }
    }
}

fn profile_of(v: &Value) -> Profile {
    ksurv::problem::parse_profile(v, "test", "lethality").unwrap()
}

/// Tiny graphs, B = 1..3: the exhaustive search's placement is the brute-force optimum, the
/// reported attacker value is the attacker's true optimum against it, and the double oracle
/// (never exhaustive) stays within 2 %.
#[test]
fn tiny_graphs_against_brute_force() {
    let lethalities = [
        json!({"profile": "step", "radius": 0.5}),
        json!({"profile": "step", "radius": 1.0}),
        json!({"profile": "linear", "radius": 1.5}),
    ];
    let mut worst_ratio = 1.0f64;
    for (case, (seed, n, k)) in [(1, 2, 1), (2, 2, 2), (3, 2, 1), (4, 3, 2)]
        .into_iter()
        .enumerate()
    {
        let v = tiny_json(seed, n, k);
        let lethality = &lethalities[case % 3];
        let problem = Problem::from_json(&v, Path::new("."), "tiny").unwrap();
        let paths = simple_paths(&problem);
        let sites: Vec<u32> = (1..11).collect();
        let hazard = DefenceHazard {
            p: 0.5,
            lethality: profile_of(lethality),
        };
        for budget in 1..=3usize {
            // Brute force: site indices are vertex ids minus one.
            let mut truth = std::collections::HashMap::new();
            let mut best = f64::INFINITY;
            for pl in placements(10, budget) {
                let vs: Vec<u32> = pl.iter().map(|&i| sites[i as usize]).collect();
                let x = brute_optimum(&v, &vs, 0.5, lethality, &paths);
                best = best.min(x);
                truth.insert(vs, x);
            }
            let defence = Defence {
                budget,
                sites: Sites::All,
                hazard: hazard.clone(),
            };
            for mode in [SearchMode::Auto, SearchMode::DoubleOracle] {
                let opts = DefendOptions {
                    search: mode,
                    ..Default::default()
                };
                let out = defend(&problem, &defence, &opts, &ksurv::progress::Silent).unwrap();
                let tag = format!("seed {seed} n {n} k {k} B {budget} {mode:?}");
                let chosen = truth[&out.sites];
                let r = &out.report;
                assert!(
                    (r.attacker_survivability - chosen).abs() < 1e-9,
                    "{tag}: reported {} against the true optimum {chosen}",
                    r.attacker_survivability
                );
                assert!(
                    chosen <= 1.02 * best + 1e-12,
                    "{tag}: {chosen} against the best placement's {best}"
                );
                worst_ratio = worst_ratio.max(chosen / best.max(1e-300));
                let ub = r.attacker_upper_bound.expect("certified on a tiny graph");
                assert!((ub - chosen).abs() < 1e-9, "{tag}: bound {ub}");
                if mode == SearchMode::Auto {
                    assert!(r.optimal, "{tag}: the exhaustive search proves the optimum");
                    assert!((chosen - best).abs() < 1e-9, "{tag}: {chosen} vs {best}");
                } else {
                    assert!(!r.optimal, "{tag}: only the exhaustive search proves");
                }
                assert_eq!(r.sites.len(), budget);
                assert!(
                    r.method.floor <= best + 1e-12,
                    "{tag}: floor {}",
                    r.method.floor
                );
                assert!(r.undefended_survivability >= r.attacker_survivability - 1e-12);
            }
        }
    }
    eprintln!("worst double-oracle ratio to the optimum: {worst_ratio}");
}

/// The scorer's values against the exact evaluator on the defended problem: hard and soft
/// hazards, hard and soft traps, shared and distinct routes.
#[test]
fn scorer_matches_the_evaluator() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let grid = json!({
        "map": {"grid": ["..........", "..@@......", "......@...", "..........", "...@@@....", ".........."]},
        "robots": {"count": 4, "start": [0, 0], "goal": [9, 5]},
        "k": 2
    });
    let models = [
        json!({"model": "disc", "radius": 1.5, "p": 0.05}),
        json!([{"model": "disc", "radius": 1.0, "p": 0.03},
               {"model": "hazards", "hazards": [{"at": [4, 2], "p": 0.4, "lethality": {"profile": "linear", "radius": 2.5}}]}]),
    ];
    let profiles = [
        Profile::step(1.5),
        Profile {
            shape: Shape::Linear { radius: 2.0 },
            peak: 0.8,
        },
    ];
    for (mi, model) in models.iter().enumerate() {
        for k in [1, 2, 4] {
            let mut v = grid.clone();
            v["traps"] = model.clone();
            v["k"] = json!(k);
            let problem = Problem::from_json(&v, Path::new("."), "grid").unwrap();
            let sites = ksurv::defend::candidate_sites(&problem, &Sites::All).unwrap();
            let opts = PlanOptions {
                candidates: 20,
                ..Default::default()
            };
            let plan = plan_report(
                &problem,
                k,
                Planner::Heuristic,
                &opts,
                &ksurv::progress::Silent,
            )
            .unwrap();
            // The plan's paths, and the same with every robot on robot 0's route.
            let shared = vec![plan.paths[0].clone(); problem.n()];
            for paths in [plan.paths.clone(), shared] {
                for lethality in &profiles {
                    let hazard = DefenceHazard {
                        p: 0.6,
                        lethality: lethality.clone(),
                    };
                    let s = Scorer::new(&problem, &paths, &sites, &hazard).unwrap();
                    assert!(s.exact(), "model {mi} k {k}");
                    for b in 0..4 {
                        let pl: Vec<usize> =
                            (0..b).map(|_| rng.random_range(0..sites.len())).collect();
                        let mut vs: Vec<u32> = pl.iter().map(|&i| sites[i]).collect();
                        vs.sort_unstable();
                        vs.dedup();
                        let pl: Vec<usize> =
                            vs.iter().map(|v| sites.binary_search(v).unwrap()).collect();
                        let d = defended(&problem, &vs, &hazard).unwrap();
                        let e = evaluate(&d.traps, &d.map.graph, &paths, k, Method::Exact).unwrap();
                        let got = s.value(&pl).unwrap();
                        assert!(
                            (got - e.survive_k(k)).abs() < 1e-9,
                            "model {mi} k {k} {lethality:?} sites {vs:?}: {got} vs {}",
                            e.survive_k(k)
                        );
                        let partial = s.partial(&pl[..pl.len().saturating_sub(1)]);
                        if let Some(&last) = pl.last() {
                            assert!((s.with_site(&partial, last) - got).abs() < 1e-9);
                        }
                    }
                }
            }
        }
    }
}

/// The defended problem built in memory and the one parsed from its JSON are the same problem:
/// the same model, and the planner's plans bit for bit.
#[test]
fn defended_json_parses_to_the_defended_problem() {
    let mut v = json!({
        "map": {"grid": ["............", "...@@.......", "......@@....", "............", "..@.....@...", "............"]},
        "traps": {"model": "disc", "radius": 1.0, "p": 0.02},
        "robots": [{"start": [0, 0], "goal": [11, 5]}, {"start": [0, 5], "goal": [11, 0]}, {"start": [0, 0], "goal": [11, 5]}],
        "k": 2,
        "defence": {"budget": 2, "sites": [[5, 2], [6, 4], [9, 1]],
                    "hazard": {"p": 0.5, "lethality": {"profile": "linear", "radius": 2, "peak": 0.9}}}
    });
    let block = take_defence(&mut v).unwrap();
    let problem = Problem::from_json(&v, Path::new("."), "p.json").unwrap();
    let d = parse_defence(&block, &problem.map, "p.json").unwrap();
    let Sites::List(sites) = &d.sites else {
        panic!("a list")
    };
    let memory = defended(&problem, sites, &d.hazard).unwrap();
    let text = defended_json(&v, &problem, sites, &d.hazard).to_string();
    let parsed = Problem::from_json(
        &serde_json::from_str(&text).unwrap(),
        Path::new("."),
        "p.json",
    )
    .unwrap();
    assert_eq!(
        format!("{:?}", memory.trap_spec),
        format!("{:?}", parsed.trap_spec)
    );
    let opts = PlanOptions::default();
    let a = plan_report(
        &memory,
        2,
        Planner::Heuristic,
        &opts,
        &ksurv::progress::Silent,
    )
    .unwrap();
    let b = plan_report(
        &parsed,
        2,
        Planner::Heuristic,
        &opts,
        &ksurv::progress::Silent,
    )
    .unwrap();
    assert_eq!(a.paths, b.paths);
    assert_eq!(a.report.distribution, b.report.distribution);
    // A list of models stays a list, with the hazards last.
    let mut l = v.clone();
    l["traps"] =
        json!([v["traps"], {"model": "fixed", "traps": [{"vertices": [[3, 3]], "p": 0.1}]}]);
    let problem = Problem::from_json(&l, Path::new("."), "p.json").unwrap();
    let j = defended_json(&l, &problem, sites, &d.hazard);
    assert_eq!(j["traps"].as_array().unwrap().len(), 3);
    assert_eq!(j["traps"][2]["hazards"][1]["at"], json!([6, 4]));
    let parsed = Problem::from_json(&j, Path::new("."), "p.json").unwrap();
    let memory = defended(&problem, sites, &d.hazard).unwrap();
    assert_eq!(
        format!("{:?}", memory.trap_spec),
        format!("{:?}", parsed.trap_spec)
    );
}

/// Every error of the defence block names its field.
#[test]
fn defence_block_errors() {
    let map =
        ksurv::maps::grid::from_rows(&["..@.".into(), "....".into()], 4, "p.json", "grid").unwrap();
    let hazard = json!({"p": 0.5, "lethality": {"profile": "step", "radius": 1}});
    let ok = json!({"budget": 1, "sites": "all", "hazard": hazard});
    assert!(parse_defence(&ok, &map, "p.json").is_ok());
    let cases = [
        (
            json!({"budget": 0, "sites": "all", "hazard": hazard}),
            "defence.budget: must be at least 1",
        ),
        (
            json!({"budget": -2, "sites": "all", "hazard": hazard}),
            "defence.budget: -2 is not a positive integer",
        ),
        (
            json!({"budget": 1.5, "sites": "all", "hazard": hazard}),
            "defence.budget: 1.5 is not a positive integer",
        ),
        (
            json!({"sites": "all", "hazard": hazard}),
            "defence.budget: missing required field",
        ),
        (
            json!({"budget": 1, "sites": "some", "hazard": hazard}),
            "defence.sites: must be \"all\" or a list of vertices",
        ),
        (
            json!({"budget": 1, "sites": [], "hazard": hazard}),
            "defence.sites: must name at least one site",
        ),
        (
            json!({"budget": 1, "sites": [[2, 0]], "hazard": hazard}),
            "defence.sites[0]: cell [2, 0] is blocked, not a free vertex",
        ),
        (
            json!({"budget": 1, "sites": [[0, 1], [9, 9]], "hazard": hazard}),
            "defence.sites[1]: cell [9, 9] is outside the 4x2 grid",
        ),
        (
            json!({"budget": 1, "sites": [[0, 1], [0, 1]], "hazard": hazard}),
            "defence.sites[1]: vertex 3 is already site [0]",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": hazard, "cost": 3}),
            "defence.cost: unknown field",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": {"p": 1.5, "lethality": hazard["lethality"]}}),
            "defence.hazard.p: probability 1.5 is outside [0, 1]",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": {"p": 0.5}}),
            "defence.hazard.lethality: missing required field",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": {"p": 0.5, "lethality": {"profile": "step", "radius": -1}}}),
            "defence.hazard.lethality.radius",
        ),
        (
            json!({"budget": 1, "sites": "all", "hazard": {"p": 0.5, "radius": 2, "lethality": hazard["lethality"]}}),
            "defence.hazard.radius: unknown field",
        ),
        (json!(3), "defence: must be a JSON object"),
    ];
    for (v, want) in cases {
        let e = parse_defence(&v, &map, "p.json").unwrap_err().to_string();
        assert!(e.starts_with("p.json: ") && e.contains(want), "{v}: {e}");
    }
}

/// A stop from the progress sink and a short time limit each end the search with a full
/// placement, reported as cut short; the attacker's plan is `ksurv plan`'s where no limit cut
/// it.
#[test]
fn stops_and_time_limits_keep_a_placement() {
    let problem = ksurv::paper::scaled(2, 20, 3, 1);
    let defence = Defence {
        budget: 3,
        sites: Sites::All,
        hazard: DefenceHazard {
            p: 0.5,
            lethality: Profile::step(2.0),
        },
    };
    let stop = |u: &ksurv::progress::Update| u.stage == ksurv::progress::Stage::Generation;
    let out = defend(&problem, &defence, &DefendOptions::default(), &stop).unwrap();
    assert_eq!(out.sites.len(), 3);
    assert!(out.report.method.stopped_early);
    let opts = DefendOptions {
        time_limit: Some(std::time::Duration::from_millis(300)),
        ..Default::default()
    };
    let out = defend(&problem, &defence, &opts, &ksurv::progress::Silent).unwrap();
    assert_eq!(out.sites.len(), 3);
    // The attacker is `ksurv plan` on the defended problem, unless the time limit cut its plan
    // short, which its report then says.
    let cut = match &out.report.attacker.method {
        Some(ksurv::report::MethodReport::Heuristic(m)) => m.stopped_early == Some(true),
        other => panic!("a heuristic attacker, got {other:?}"),
    };
    if cut {
        assert!(out.report.method.stopped_early);
        return;
    }
    assert!(out.report.attacker_survivability <= out.report.undefended_survivability);
    let again = plan_report(
        &out.problem,
        1,
        Planner::Heuristic,
        &PlanOptions::default(),
        &ksurv::progress::Silent,
    )
    .unwrap();
    assert_eq!(again.paths, out.paths);
}
