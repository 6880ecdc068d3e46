//! A brute-force reference for hazards (docs/FORMATS.md), mixed with fixed and variable traps.
//!
//! The reference is naive on purpose: it enumerates every combination of trap outcomes and
//! every presence pattern of the hazards, and for each, every fate of every robot (a present
//! hazard kills robot `i` with probability `ℓ(d_i)`, independently). Distances, lethality
//! profiles and trap sets are computed here from the generated data, never by the library,
//! which sees only the JSON. Exact and inclusion–exclusion evaluation must agree to 1e-9 on
//! every instance; Monte Carlo's 95% intervals must cover the exact value at about their rate.
//! A failure prints its instance.

mod common;
use common::wilson;

use ksurv::eval::{evaluate, inclusion_exclusion, Method};
use ksurv::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::path::Path;

const TOL: f64 = 1e-9;

/// A lethality profile as the reference knows it, with its JSON.
#[derive(Clone, Debug)]
enum RefProfile {
    Step(f64),
    Linear(f64),
    Exponential(f64, f64),
    Table(Vec<f64>, Vec<f64>),
}

fn lethality(p: &RefProfile, peak: f64, d: f64) -> f64 {
    let base = match p {
        RefProfile::Step(r) => {
            if d <= r + 1e-9 {
                1.0
            } else {
                0.0
            }
        }
        RefProfile::Linear(r) => {
            if d < *r {
                1.0 - d / r
            } else {
                0.0
            }
        }
        RefProfile::Exponential(s, r) => {
            if d <= r + 1e-9 {
                (-d / s).exp()
            } else {
                0.0
            }
        }
        RefProfile::Table(ds, vs) => {
            let m = ds.len() - 1;
            if d > ds[m] + 1e-9 {
                0.0
            } else if d >= ds[m] {
                vs[m]
            } else {
                let i = (1..=m).find(|&i| d < ds[i]).unwrap();
                vs[i - 1] + (vs[i] - vs[i - 1]) * (d - ds[i - 1]) / (ds[i] - ds[i - 1])
            }
        }
    };
    (peak * base).min(1.0)
}

fn profile_json(p: &RefProfile, peak: f64) -> Value {
    let mut v = match p {
        RefProfile::Step(r) => json!({"profile": "step", "radius": r}),
        RefProfile::Linear(r) => json!({"profile": "linear", "radius": r}),
        RefProfile::Exponential(s, r) => json!({"profile": "exponential", "scale": s, "radius": r}),
        RefProfile::Table(ds, vs) => json!({"profile": "table", "distances": ds, "values": vs}),
    };
    if peak != 1.0 || p_is_step(p) {
        v["peak"] = json!(peak);
    }
    v
}

fn p_is_step(p: &RefProfile) -> bool {
    matches!(p, RefProfile::Step(_))
}

fn random_profile(rng: &mut ChaCha8Rng) -> (RefProfile, f64) {
    let radii = [0.5, 1.0, 1.5, 2.0, std::f64::consts::SQRT_2, 2.5, 3.0];
    let r = radii[rng.random_range(0..radii.len())];
    let profile = match rng.random_range(0..4) {
        0 => RefProfile::Step(r),
        1 => RefProfile::Linear(r),
        2 => RefProfile::Exponential(rng.random_range(0.3..2.0), r),
        _ => {
            let m = rng.random_range(1..4);
            let mut ds = vec![0.0];
            for _ in 0..m {
                let last = *ds.last().unwrap();
                ds.push(last + [0.5, 1.0, 0.7][rng.random_range(0..3)]);
            }
            let vs = (0..=m).map(|_| rng.random_range(0.0..1.0)).collect();
            RefProfile::Table(ds, vs)
        }
    };
    // A third of the peaks are 1 (a step of peak 1 is a fixed trap: robots die together).
    let peak = if rng.random_bool(0.35) {
        1.0
    } else {
        rng.random_range(0.05..1.0)
    };
    (profile, peak)
}

/// A hazard as the reference knows it.
struct RefHazard {
    at: [f64; 2],
    p: f64,
    profile: RefProfile,
    peak: f64,
}

/// One instance: the problem JSON, the paths, and the reference's view.
struct Instance {
    label: String,
    problem: Value,
    paths: Vec<Vec<usize>>,
    coords: Vec<[f64; 2]>,
    /// Fixed and variable traps: outcomes `(blocked vertex mask, probability)`, "none" included.
    outcomes: Vec<Vec<(u64, f64)>>,
    hazards: Vec<RefHazard>,
    k: usize,
}

impl Instance {
    fn fail(&self, msg: impl std::fmt::Display) -> ! {
        panic!(
            "{msg}\ninstance {}\nproblem: {}\npaths: {:?}",
            self.label, self.problem, self.paths
        )
    }
}

/// A random grid of `w × h` with a few obstacles; returns rows, free-cell coordinates (ids
/// row-major) and adjacency (4-neighbourhood).
fn random_grid(rng: &mut ChaCha8Rng) -> (Vec<String>, Vec<[f64; 2]>, Vec<Vec<usize>>) {
    let (w, h) = (rng.random_range(2..5), rng.random_range(2..4));
    let mut blocked = vec![false; w * h];
    for b in blocked.iter_mut().skip(1) {
        *b = rng.random_bool(0.12);
    }
    let mut id = vec![usize::MAX; w * h];
    let mut coords = Vec::new();
    for y in 0..h {
        for x in 0..w {
            if !blocked[y * w + x] {
                id[y * w + x] = coords.len();
                coords.push([x as f64, y as f64]);
            }
        }
    }
    let mut adj = vec![Vec::new(); coords.len()];
    for y in 0..h {
        for x in 0..w {
            let a = id[y * w + x];
            if a == usize::MAX {
                continue;
            }
            for (dx, dy) in [(1usize, 0usize), (0, 1)] {
                let (nx, ny) = (x + dx, y + dy);
                if nx < w && ny < h && id[ny * w + nx] != usize::MAX {
                    let b = id[ny * w + nx];
                    adj[a].push(b);
                    adj[b].push(a);
                }
            }
        }
    }
    let rows = (0..h)
        .map(|y| {
            (0..w)
                .map(|x| if blocked[y * w + x] { '@' } else { '.' })
                .collect()
        })
        .collect();
    (rows, coords, adj)
}

/// A random simple path: a self-avoiding walk from a random vertex.
fn random_path(rng: &mut ChaCha8Rng, adj: &[Vec<usize>]) -> Vec<usize> {
    let mut path = vec![rng.random_range(0..adj.len())];
    let len = rng.random_range(0..5);
    for _ in 0..len {
        let last = *path.last().unwrap();
        let next: Vec<usize> = adj[last]
            .iter()
            .copied()
            .filter(|v| !path.contains(v))
            .collect();
        if next.is_empty() {
            break;
        }
        path.push(next[rng.random_range(0..next.len())]);
    }
    path
}

fn random_set(rng: &mut ChaCha8Rng, nv: usize) -> Vec<usize> {
    let mut s: Vec<usize> = (0..nv).filter(|_| rng.random_bool(0.3)).collect();
    if s.is_empty() {
        s.push(rng.random_range(0..nv));
    }
    s
}

fn mask(vs: &[usize]) -> u64 {
    vs.iter().fold(0, |m, &v| m | 1 << v)
}

fn generate(seed: u64) -> Instance {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (rows, coords, adj) = random_grid(&mut rng);
    let nv = coords.len();
    let n = rng.random_range(1..5);
    let mut paths: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        if i > 0 && rng.random_bool(0.4) {
            let j = rng.random_range(0..i);
            paths.push(paths[j].clone()); // a shared route
        } else {
            paths.push(random_path(&mut rng, &adj));
        }
    }
    let mut models: Vec<Value> = Vec::new();
    let mut outcomes = Vec::new();
    let mut hazards = Vec::new();
    // The hazards: a field over every vertex (on the smallest maps) or a list of points.
    if nv <= 6 && rng.random_bool(0.3) {
        let (profile, peak) = random_profile(&mut rng);
        let p = rng.random_range(0.05..0.9);
        models.push(json!({"model": "disc", "p": p, "lethality": profile_json(&profile, peak)}));
        for &at in &coords {
            hazards.push(RefHazard {
                at,
                p,
                profile: profile.clone(),
                peak,
            });
        }
    } else {
        let mut list = Vec::new();
        for _ in 0..rng.random_range(1..6) {
            let (profile, peak) = random_profile(&mut rng);
            // Half the centres at cells, half anywhere (on obstacles too).
            let at = if rng.random_bool(0.5) {
                coords[rng.random_range(0..nv)]
            } else {
                [rng.random_range(-0.5..4.5), rng.random_range(-0.5..3.5)]
            };
            let p = if rng.random_bool(0.1) {
                1.0
            } else {
                rng.random_range(0.05..0.95)
            };
            list.push(json!({"at": at, "p": p, "lethality": profile_json(&profile, peak)}));
            hazards.push(RefHazard {
                at,
                p,
                profile,
                peak,
            });
        }
        models.push(json!({"model": "hazards", "hazards": list}));
    }
    let cell = |v: usize| json!([coords[v][0] as u64, coords[v][1] as u64]);
    if rng.random_bool(0.4) {
        let mut ts = Vec::new();
        for _ in 0..rng.random_range(1..3) {
            let s = random_set(&mut rng, nv);
            let p = rng.random_range(0.05..0.9);
            ts.push(json!({"vertices": s.iter().map(|&v| cell(v)).collect::<Vec<_>>(), "p": p}));
            outcomes.push(vec![(mask(&s), p), (0, 1.0 - p)]);
        }
        models.push(json!({"model": "fixed", "traps": ts}));
    }
    if rng.random_bool(0.3) {
        let mut ts = Vec::new();
        for _ in 0..rng.random_range(1..3) {
            let mut shapes = Vec::new();
            let mut o = Vec::new();
            let mut left = 1.0;
            for _ in 0..rng.random_range(1..3) {
                let s = random_set(&mut rng, nv);
                let p = rng.random_range(0.0..left * 0.8);
                left -= p;
                shapes.push(
                    json!({"vertices": s.iter().map(|&v| cell(v)).collect::<Vec<_>>(), "p": p}),
                );
                o.push((mask(&s), p));
            }
            o.push((0, left));
            outcomes.push(o);
            ts.push(json!({"shapes": shapes}));
        }
        models.push(json!({"model": "variable", "traps": ts}));
    }
    let traps = if models.len() == 1 && rng.random_bool(0.7) {
        models.pop().unwrap()
    } else {
        Value::Array(models)
    };
    let robots: Vec<Value> = paths
        .iter()
        .map(|p| json!({"start": cell(p[0]), "goal": cell(*p.last().unwrap())}))
        .collect();
    let k = rng.random_range(1..=n);
    Instance {
        label: format!("seed {seed}"),
        problem: json!({"map": {"grid": rows}, "traps": traps, "robots": robots, "k": k}),
        paths,
        coords,
        outcomes,
        hazards,
        k,
    }
}

/// The reference: `(distribution, survival of each path)`.
fn brute_force(inst: &Instance) -> (Vec<f64>, Vec<f64>) {
    let n = inst.paths.len();
    let masks: Vec<u64> = inst.paths.iter().map(|p| mask(p)).collect();
    // ℓ of each hazard on each path, at the path's closest approach.
    let leth: Vec<Vec<f64>> = inst
        .hazards
        .iter()
        .map(|h| {
            inst.paths
                .iter()
                .map(|p| {
                    let d = p
                        .iter()
                        .map(|&v| {
                            let c = inst.coords[v];
                            ((c[0] - h.at[0]).powi(2) + (c[1] - h.at[1]).powi(2)).sqrt()
                        })
                        .fold(f64::INFINITY, f64::min);
                    lethality(&h.profile, h.peak, d)
                })
                .collect()
        })
        .collect();
    let mut dist = vec![0.0; n + 1];
    let mut survival = vec![0.0; n];
    let mut choice = vec![0usize; inst.outcomes.len()];
    loop {
        let mut prob = 1.0;
        let mut blocked = 0u64;
        for (t, &c) in choice.iter().enumerate() {
            prob *= inst.outcomes[t][c].1;
            blocked |= inst.outcomes[t][c].0;
        }
        for present in 0u64..1 << inst.hazards.len() {
            let mut pr = prob;
            let mut live = vec![1.0; n];
            for (h, hz) in inst.hazards.iter().enumerate() {
                if present >> h & 1 == 1 {
                    pr *= hz.p;
                    for i in 0..n {
                        live[i] *= 1.0 - leth[h][i];
                    }
                } else {
                    pr *= 1.0 - hz.p;
                }
            }
            for i in 0..n {
                if masks[i] & blocked != 0 {
                    live[i] = 0.0;
                }
            }
            // Every fate of every robot.
            for fate in 0u64..1 << n {
                let mut pf = pr;
                for (i, &l) in live.iter().enumerate() {
                    pf *= if fate >> i & 1 == 1 { l } else { 1.0 - l };
                }
                dist[fate.count_ones() as usize] += pf;
                for (i, s) in survival.iter_mut().enumerate() {
                    if fate >> i & 1 == 1 {
                        *s += pf;
                    }
                }
            }
        }
        // Next combination of trap outcomes.
        let mut t = 0;
        loop {
            if t == choice.len() {
                return (dist, survival);
            }
            choice[t] += 1;
            if choice[t] < inst.outcomes[t].len() {
                break;
            }
            choice[t] = 0;
            t += 1;
        }
    }
}

fn load(inst: &Instance) -> (Problem, Vec<Vec<u32>>) {
    let problem = Problem::from_json(&inst.problem, Path::new("."), "hazards.json")
        .unwrap_or_else(|e| inst.fail(format!("parse: {e}")));
    let paths = inst
        .paths
        .iter()
        .map(|p| p.iter().map(|&v| v as u32).collect())
        .collect();
    (problem, paths)
}

#[test]
fn exact_methods_equal_the_enumeration() {
    let (mut soft, mut shared, mut mixed) = (0, 0, 0);
    for seed in 0..400 {
        let inst = generate(seed);
        let (problem, paths) = load(&inst);
        let (want, want_surv) = brute_force(&inst);
        let mut methods = vec![Method::Exact];
        if inclusion_exclusion::terms(paths.len()) <= inclusion_exclusion::MAX_TERMS {
            methods.push(Method::InclusionExclusion);
        }
        for m in methods {
            let got = evaluate(&problem.traps, &problem.map.graph, &paths, inst.k, m)
                .unwrap_or_else(|e| inst.fail(format!("{m:?}: {e}")));
            for (j, (g, w)) in got.distribution.iter().zip(&want).enumerate() {
                if (g - w).abs() > TOL {
                    inst.fail(format!("{m:?}: d[{j}] = {g}, enumeration {w}"));
                }
            }
            for (i, (g, w)) in got.survival.iter().zip(&want_surv).enumerate() {
                if (g - w).abs() > TOL {
                    inst.fail(format!("{m:?}: survival[{i}] = {g}, enumeration {w}"));
                }
            }
        }
        soft += usize::from(
            inst.hazards
                .iter()
                .any(|h| h.peak < 1.0 || !p_is_step(&h.profile)),
        );
        shared += usize::from((1..paths.len()).any(|i| paths[..i].contains(&paths[i])));
        mixed += usize::from(inst.problem["traps"].is_array());
    }
    println!("soft {soft}, shared routes {shared}, model lists {mixed}");
    assert!(
        soft >= 200 && shared >= 80 && mixed >= 80,
        "coverage: soft {soft}, shared {shared}, lists {mixed}"
    );
}

#[test]
fn monte_carlo_intervals_cover_the_exact_value() {
    let samples = 20_000u64;
    let (mut covered, mut counted) = (0, 0);
    for seed in 1000..1200 {
        let inst = generate(seed);
        let (problem, paths) = load(&inst);
        let (want, _) = brute_force(&inst);
        let exact: f64 = want[inst.k..].iter().sum();
        if !(1e-3..1.0 - 1e-3).contains(&exact) {
            continue;
        }
        let mc = Method::MonteCarlo { samples, seed };
        let got = evaluate(&problem.traps, &problem.map.graph, &paths, inst.k, mc)
            .unwrap_or_else(|e| inst.fail(format!("{e}")));
        let est = got.survive_k(inst.k);
        let [lo, hi] = got
            .confidence_interval
            .expect("Monte Carlo gives an interval");
        // The library's interval must be the Wilson interval of its own estimate.
        let [wlo, whi] = wilson((est * samples as f64).round(), samples as f64);
        assert!(
            (lo - wlo).abs() < 1e-9 && (hi - whi).abs() < 1e-9,
            "interval of seed {seed}"
        );
        let sigma = (exact * (1.0 - exact) / samples as f64).sqrt();
        if (est - exact).abs() > 4.5 * sigma {
            inst.fail(format!(
                "Monte Carlo {est} is {:.1} standard errors from {exact}",
                (est - exact).abs() / sigma
            ));
        }
        counted += 1;
        covered += usize::from(lo <= exact && exact <= hi);
    }
    let rate = covered as f64 / counted as f64;
    println!("coverage {covered}/{counted} = {rate:.3}");
    assert!(
        counted >= 100 && rate >= 0.88,
        "coverage {covered}/{counted}"
    );
}

/// Past the exact evaluator's 24 robots, evaluation falls back to Monte Carlo, flagged as not
/// exact, with an interval around the true value: 30 robots on one route past one hazard
/// survive it independently, so `Survive_k = 1 − p + p · Pr(Binomial(30, 1 − ℓ) ≥ k)`.
#[test]
fn past_the_exact_limit_monte_carlo_takes_over() {
    let (p, l, n, k) = (0.3f64, 0.4f64, 30usize, 20usize);
    let json = json!({"map": {"grid": ["....."]},
        "traps": {"model": "hazards", "hazards": [{"at": [2, 0], "p": p,
            "lethality": {"profile": "step", "radius": 1, "peak": l}}]},
        "robots": {"count": n, "start": [0, 0], "goal": [4, 0]}, "k": k});
    let problem = Problem::from_json(&json, Path::new("."), "many.json").unwrap();
    let paths = vec![vec![0u32, 1, 2, 3, 4]; n];
    let got = evaluate(&problem.traps, &problem.map.graph, &paths, k, Method::Exact).unwrap();
    assert!(!got.evaluator.is_exact());
    let binom = |n: usize, j: usize| (0..j).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64);
    let tail: f64 = (k..=n)
        .map(|j| binom(n, j) * (1.0 - l).powi(j as i32) * l.powi((n - j) as i32))
        .sum();
    let want = 1.0 - p + p * tail;
    let [lo, hi] = got.confidence_interval.unwrap();
    assert!(lo <= want && want <= hi, "{want} outside [{lo}, {hi}]");
}

/// An empty list of hazards is a model that kills no one (alone, in a list, and to plan with).
#[test]
fn an_empty_hazard_list_kills_no_one() {
    for traps in [
        json!({"model": "hazards", "hazards": []}),
        json!([{"model": "hazards", "hazards": []}, {"model": "disc", "radius": 1, "p": 0.1}]),
    ] {
        let v = json!({"map": {"grid": ["........", "........", "........", "........"]}, "traps": traps,
                       "robots": {"count": 2, "start": [0, 0], "goal": [7, 3]}, "k": 1});
        let p = Problem::from_json(&v, Path::new("."), "empty.json").expect("parses");
        let plan = p.plan(&Default::default()).expect("plans");
        let only_hazards = v["traps"].is_object();
        assert_eq!(plan.evaluation.survive_k(1) == 1.0, only_hazards, "{traps}");
    }
}
