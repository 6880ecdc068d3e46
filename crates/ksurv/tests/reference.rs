//! A brute-force reference for the survivor distribution, and the exactness edge cases.
//!
//! The reference is deliberately naive: it enumerates **every** trap realisation (for fixed traps
//! every subset of traps in effect, for variable traps every combination of one outcome per trap,
//! "none" included; the `disc` model is one fixed trap per vertex and `variable-disc` is expanded
//! into its explicit shapes as docs/FORMATS.md defines), multiplies the outcome probabilities, and counts the
//! paths whose vertex set misses the blocked vertices. Everything it needs (vertex ids, coordinates,
//! adjacency, trap sets) is derived from the random generator here, not from the library; the
//! library only sees the generated JSON, through `Problem::from_json`.
//!
//! Exact and inclusion–exclusion must agree with it to 1e-9 on every instance. Monte Carlo is
//! checked per instance against 4.5 standard errors (a 95% interval would fail on about 5% of
//! the instances by design), and its 95% Wilson intervals are checked for coverage over all
//! non-degenerate instances.

mod common;
use common::wilson;

use ksurv::eval::{evaluate, exact::ExactEvaluator, inclusion_exclusion, Method, MAX_EXACT_PATHS};
use ksurv::problem::Problem;
use ksurv::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// Agreement required of the exact methods.
const TOL: f64 = 1e-9;
/// The documented disc-membership tolerance.
const DISC_TOL: f64 = 1e-9;
/// Monte Carlo samples per instance.
const MC_SAMPLES: u64 = 20_000;
/// Monte Carlo bound, in standard errors.
const MC_SIGMAS: f64 = 4.5;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Model {
    Disc,
    VariableDisc,
    Fixed,
    Variable,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    MovingAi,
    Grid,
    Graph,
}

/// The map as the generator knows it.
struct RefMap {
    coords: Vec<[f64; 2]>,
    adj: Vec<Vec<usize>>,
    /// The `map` object of the problem file.
    json: Value,
    /// A MovingAI file to write next to the problem: (name, contents).
    file: Option<(String, String)>,
    /// Notations of each vertex (an id always works; grids also take `[x, y]`).
    names: Vec<Vec<Value>>,
    /// Blocked cells inside the grid (allowed in trap lists, where they are dropped).
    blocked: Vec<Value>,
}

/// One generated instance: the JSON the library sees and what the reference knows.
struct Instance {
    label: String,
    problem: Value,
    paths: Value,
    map_file: Option<(String, String)>,
    /// Path vertex ids, in robot order.
    path_ids: Vec<Vec<usize>>,
    /// Every trap's outcomes `(blocked vertex mask, probability)`, "none" included.
    outcomes: Vec<Vec<(u64, f64)>>,
    k: usize,
    nv: usize,
}

impl Instance {
    /// Everything needed to reproduce a failure.
    fn dump(&self) -> String {
        let mut s = format!(
            "instance {}\nproblem: {}\npaths: {}\n",
            self.label, self.problem, self.paths
        );
        if let Some((name, text)) = &self.map_file {
            s += &format!("{name}:\n{text}\n");
        }
        s
    }

    fn fail(&self, msg: impl std::fmt::Display) -> ! {
        panic!("{msg}\n{}", self.dump())
    }

    fn path_masks(&self) -> Vec<u64> {
        self.path_ids
            .iter()
            .map(|p| p.iter().fold(0u64, |m, &v| m | 1 << v))
            .collect()
    }
}

/// The brute force: `(d[j], survival of each path)` over every realisation.
fn brute_force(outcomes: &[Vec<(u64, f64)>], paths: &[u64]) -> (Vec<f64>, Vec<f64>) {
    let n = paths.len();
    let mut d = vec![0.0; n + 1];
    let mut survival = vec![0.0; n];
    let mut choice = vec![0usize; outcomes.len()];
    loop {
        let mut prob = 1.0;
        let mut blocked = 0u64;
        for (t, &c) in choice.iter().enumerate() {
            prob *= outcomes[t][c].1;
            blocked |= outcomes[t][c].0;
        }
        let mut alive = 0;
        for (i, &p) in paths.iter().enumerate() {
            if p & blocked == 0 {
                alive += 1;
                survival[i] += prob;
            }
        }
        d[alive] += prob;
        // Next realisation (odometer).
        let mut t = 0;
        loop {
            if t == choice.len() {
                return (d, survival);
            }
            choice[t] += 1;
            if choice[t] < outcomes[t].len() {
                break;
            }
            choice[t] = 0;
            t += 1;
        }
    }
}

fn realisations(outcomes: &[Vec<(u64, f64)>]) -> f64 {
    outcomes.iter().map(|o| o.len() as f64).product()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn disc_mask(coords: &[[f64; 2]], c: usize, r: f64) -> u64 {
    (0..coords.len())
        .filter(|&u| dist(coords[u], coords[c]) <= r + DISC_TOL)
        .fold(0, |m, u| m | 1 << u)
}

/// A random grid with at most `max_cells` cells and at least one free cell.
fn gen_grid(rng: &mut ChaCha8Rng, max_cells: usize, kind: Kind) -> RefMap {
    let (w, h) = loop {
        let (w, h) = (rng.random_range(1..=5usize), rng.random_range(1..=5usize));
        if w * h <= max_cells {
            break (w, h);
        }
    };
    let mut free: Vec<bool> = (0..w * h).map(|_| rng.random::<f64>() >= 0.25).collect();
    if !free.iter().any(|&f| f) {
        free[rng.random_range(0..w * h)] = true;
    }
    let nb: u8 = if rng.random_bool(0.5) { 4 } else { 8 };
    let rows: Vec<String> = (0..h)
        .map(|y| {
            (0..w)
                .map(|x| {
                    let set: &[char] = if free[y * w + x] {
                        &['.', '.', 'G', 'S']
                    } else {
                        &['@', 'T', 'O', 'W']
                    };
                    set[rng.random_range(0..set.len())]
                })
                .collect()
        })
        .collect();
    let mut id = vec![usize::MAX; w * h];
    let mut coords = Vec::new();
    let mut names = Vec::new();
    let mut blocked = Vec::new();
    for y in 0..h {
        for x in 0..w {
            if free[y * w + x] {
                id[y * w + x] = coords.len();
                names.push(vec![json!(coords.len()), json!([x, y])]);
                coords.push([x as f64, y as f64]);
            } else {
                blocked.push(json!([x, y]));
            }
        }
    }
    let mut adj = vec![Vec::new(); coords.len()];
    let free_at = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && (x as usize) < w
            && (y as usize) < h
            && free[y as usize * w + x as usize]
    };
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            if !free_at(x, y) {
                continue;
            }
            for (dx, dy) in [
                (-1i64, -1i64),
                (0, -1),
                (1, -1),
                (-1, 0),
                (1, 0),
                (-1, 1),
                (0, 1),
                (1, 1),
            ] {
                let diagonal = dx != 0 && dy != 0;
                if !free_at(x + dx, y + dy)
                    || (diagonal && (nb == 4 || !free_at(x + dx, y) || !free_at(x, y + dy)))
                {
                    continue;
                }
                adj[id[(y * w as i64 + x) as usize]]
                    .push(id[((y + dy) * w as i64 + x + dx) as usize]);
            }
        }
    }
    let (json, file) = if kind == Kind::MovingAi {
        let eol = if rng.random_bool(0.2) { "\r\n" } else { "\n" };
        let mut text = format!("type octile{eol}height {h}{eol}width {w}{eol}map{eol}");
        text += &rows.join(eol);
        if rng.random_bool(0.7) {
            text += eol;
        }
        let name = format!("m{}.map", rng.random::<u32>());
        (
            json!({"movingai": name, "neighborhood": nb}),
            Some((name, text)),
        )
    } else if nb == 4 && rng.random_bool(0.5) {
        (json!({ "grid": rows }), None)
    } else {
        (json!({"grid": rows, "neighborhood": nb}), None)
    };
    RefMap {
        coords,
        adj,
        json,
        file,
        names,
        blocked,
    }
}

/// A random explicit graph with `1..=max_v` vertices on a quarter-unit lattice (so that many
/// distances are exact and land on disc boundaries), possibly disconnected.
fn gen_graph(rng: &mut ChaCha8Rng, max_v: usize, span: f64) -> RefMap {
    let nv = rng.random_range(1..=max_v);
    let steps = (span * 4.0) as u32;
    let coords: Vec<[f64; 2]> = (0..nv)
        .map(|_| {
            [
                rng.random_range(0..=steps) as f64 * 0.25,
                rng.random_range(0..=steps) as f64 * 0.25,
            ]
        })
        .collect();
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for v in 1..nv {
        if rng.random::<f64>() < 0.85 {
            edges.push((rng.random_range(0..v), v));
        }
    }
    for _ in 0..rng.random_range(0..=nv) {
        let (u, v) = (rng.random_range(0..nv), rng.random_range(0..nv));
        if u != v {
            edges.push((u, v));
        }
    }
    let mut adj = vec![Vec::new(); nv];
    for &(u, v) in &edges {
        if !adj[u].contains(&v) {
            adj[u].push(v);
            adj[v].push(u);
        }
    }
    let edges_json: Vec<Value> = edges
        .iter()
        .map(|&(u, v)| {
            if rng.random_bool(0.3) {
                json!([u, v, rng.random_range(1..=8) as f64 * 0.5])
            } else {
                json!([u, v])
            }
        })
        .collect();
    let json = json!({"graph": {"vertices": coords, "edges": edges_json}});
    RefMap {
        names: (0..nv).map(|v| vec![json!(v)]).collect(),
        coords,
        adj,
        json,
        file: None,
        blocked: Vec::new(),
    }
}

fn bfs(adj: &[Vec<usize>], from: usize, to: usize) -> Vec<usize> {
    let mut prev = vec![usize::MAX; adj.len()];
    prev[from] = from;
    let mut queue = VecDeque::from([from]);
    while let Some(u) = queue.pop_front() {
        for &v in &adj[u] {
            if prev[v] == usize::MAX {
                prev[v] = u;
                queue.push_back(v);
            }
        }
    }
    assert!(
        prev[to] != usize::MAX,
        "generator bug: {to} unreachable from {from}"
    );
    let mut path = vec![to];
    while *path.last().unwrap() != from {
        path.push(prev[*path.last().unwrap()]);
    }
    path.reverse();
    path
}

fn random_walk(
    rng: &mut ChaCha8Rng,
    adj: &[Vec<usize>],
    from: usize,
    max_steps: usize,
) -> Vec<usize> {
    let mut walk = vec![from];
    for _ in 0..rng.random_range(0..=max_steps) {
        let u = *walk.last().unwrap();
        if adj[u].is_empty() {
            break;
        }
        walk.push(adj[u][rng.random_range(0..adj[u].len())]);
    }
    walk
}

/// A walk from `s` to `g`: a random detour, then a shortest way to `g`.
fn random_path(rng: &mut ChaCha8Rng, adj: &[Vec<usize>], s: usize, g: usize) -> Vec<usize> {
    let mut path = random_walk(rng, adj, s, 5);
    let rest = bfs(adj, *path.last().unwrap(), g);
    path.extend_from_slice(&rest[1..]);
    path
}

fn name(rng: &mut ChaCha8Rng, map: &RefMap, v: usize) -> Value {
    let ns = &map.names[v];
    ns[rng.random_range(0..ns.len())].clone()
}

/// A probability: usually in (0, 0.6), sometimes exactly 0 or 1.
fn gen_p(rng: &mut ChaCha8Rng) -> f64 {
    match rng.random_range(0..20) {
        0 => 0.0,
        1 => 1.0,
        _ => rng.random::<f64>() * 0.6,
    }
}

fn gen_instance(index: usize, model: Model, kind: Kind, dir: &Path) -> Instance {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0000 + index as u64);
    // Map sizes keep the realisation space small enough to enumerate.
    let (map, outcomes, traps_json) = loop {
        let map = match (kind, model) {
            (Kind::Graph, Model::VariableDisc) => gen_graph(&mut rng, 6, 2.0),
            (Kind::Graph, Model::Disc) => gen_graph(&mut rng, 12, 3.0),
            (Kind::Graph, _) => gen_graph(&mut rng, 14, 4.0),
            (_, Model::VariableDisc) => gen_grid(&mut rng, 6, kind),
            (_, Model::Disc) => gen_grid(&mut rng, 14, kind),
            (_, _) => gen_grid(&mut rng, 20, kind),
        };
        let nv = map.coords.len();
        let (outcomes, traps_json) = match model {
            Model::Disc => {
                let radii = [0.0, 0.5, 1.0, 1.5, std::f64::consts::SQRT_2, 2.0, 2.5];
                let r = radii[rng.random_range(0..radii.len())];
                let p = gen_p(&mut rng);
                let outs = (0..nv)
                    .map(|c| vec![(disc_mask(&map.coords, c, r), p), (0, 1.0 - p)])
                    .collect();
                (outs, json!({"model": "disc", "radius": r, "p": p}))
            }
            Model::VariableDisc => {
                let means = [0.0, 0.5, 1.0, 2.0, 3.5];
                let mean = means[rng.random_range(0..means.len())];
                let p = gen_p(&mut rng);
                let q = 1.0 / (1.0 + mean);
                let mut outs = Vec::new();
                for c in 0..nv {
                    let far = (0..nv)
                        .map(|u| dist(map.coords[u], map.coords[c]))
                        .fold(0.0, f64::max);
                    let rc = (0u32..).find(|&j| far <= j as f64 + DISC_TOL).unwrap();
                    let mut o: Vec<(u64, f64)> = (0..=rc)
                        .map(|j| {
                            let pj = if j < rc {
                                p * q * (1.0 - q).powi(j as i32)
                            } else {
                                p * (1.0 - q).powi(rc as i32)
                            };
                            (disc_mask(&map.coords, c, j as f64), pj)
                        })
                        .collect();
                    o.push((0, 1.0 - p));
                    outs.push(o);
                }
                (
                    outs,
                    json!({"model": "variable-disc", "mean_radius": mean, "p": p}),
                )
            }
            Model::Fixed => {
                let mut outs = Vec::new();
                let mut traps = Vec::new();
                for _ in 0..rng.random_range(0..=10) {
                    let mut mask = 0u64;
                    let mut vs = Vec::new();
                    for _ in 0..rng.random_range(0..=4) {
                        if !map.blocked.is_empty() && rng.random_bool(0.15) {
                            vs.push(map.blocked[rng.random_range(0..map.blocked.len())].clone());
                        } else {
                            let v = rng.random_range(0..nv);
                            mask |= 1 << v;
                            vs.push(name(&mut rng, &map, v));
                        }
                    }
                    let p = gen_p(&mut rng);
                    outs.push(vec![(mask, p), (0, 1.0 - p)]);
                    traps.push(json!({"vertices": vs, "p": p}));
                }
                (outs, json!({"model": "fixed", "traps": traps}))
            }
            Model::Variable => {
                let mut outs = Vec::new();
                let mut traps = Vec::new();
                for _ in 0..rng.random_range(0..=5) {
                    let count = rng.random_range(1..=3);
                    let weights: Vec<f64> =
                        (0..count).map(|_| rng.random::<f64>() + 0.05).collect();
                    let total = if rng.random_bool(0.2) {
                        1.0
                    } else {
                        rng.random::<f64>()
                    };
                    let sum: f64 = weights.iter().sum();
                    let mut o = Vec::new();
                    let mut shapes = Vec::new();
                    for w in weights {
                        let p = w / sum * total;
                        let mut mask = 0u64;
                        let mut vs = Vec::new();
                        for _ in 0..rng.random_range(1..=4) {
                            if !map.blocked.is_empty() && rng.random_bool(0.1) {
                                vs.push(
                                    map.blocked[rng.random_range(0..map.blocked.len())].clone(),
                                );
                            } else {
                                let v = rng.random_range(0..nv);
                                mask |= 1 << v;
                                vs.push(name(&mut rng, &map, v));
                            }
                        }
                        o.push((mask, p));
                        shapes.push(json!({"vertices": vs, "p": p}));
                    }
                    let used: f64 = o.iter().map(|x| x.1).sum();
                    o.push((0, (1.0 - used).max(0.0)));
                    outs.push(o);
                    traps.push(json!({ "shapes": shapes }));
                }
                (outs, json!({"model": "variable", "traps": traps}))
            }
        };
        if realisations(&outcomes) <= 40_000.0 {
            break (map, outcomes, traps_json);
        }
    };
    let nv = map.coords.len();
    let n = if index % 40 == 39 {
        6
    } else {
        rng.random_range(1..=5)
    };
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    let mut path_ids: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        let roll = rng.random::<f64>();
        if i > 0 && roll < 0.25 {
            let j = rng.random_range(0..i);
            pairs.push(pairs[j]);
            path_ids.push(path_ids[j].clone());
        } else if i > 0 && roll < 0.5 {
            let (s, g) = pairs[rng.random_range(0..i)];
            pairs.push((s, g));
            path_ids.push(random_path(&mut rng, &map.adj, s, g));
        } else {
            let s = rng.random_range(0..nv);
            let g = *random_walk(&mut rng, &map.adj, s, 6).last().unwrap();
            pairs.push((s, g));
            path_ids.push(random_path(&mut rng, &map.adj, s, g));
        }
    }
    let robots = if pairs.iter().all(|&p| p == pairs[0]) && rng.random_bool(0.5) {
        json!({"count": n, "start": name(&mut rng, &map, pairs[0].0), "goal": name(&mut rng, &map, pairs[0].1)})
    } else {
        Value::Array(
            pairs.iter().map(|&(s, g)| json!({"start": name(&mut rng, &map, s), "goal": name(&mut rng, &map, g)})).collect(),
        )
    };
    let paths_json: Vec<Value> = path_ids
        .iter()
        .map(|p| Value::Array(p.iter().map(|&v| name(&mut rng, &map, v)).collect()))
        .collect();
    let k = rng.random_range(1..=n);
    let problem = json!({"map": map.json, "traps": traps_json, "robots": robots, "k": k});
    if let Some((file, text)) = &map.file {
        std::fs::write(dir.join(file), text).expect("write map");
    }
    Instance {
        label: format!("#{index} ({model:?}, {kind:?})"),
        problem,
        paths: json!({ "paths": paths_json }),
        map_file: map.file,
        path_ids,
        outcomes,
        k,
        nv,
    }
}

/// A fresh temporary directory for this test process.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-reference-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Loads an instance through the public API (the JSON goes through text, as from a file).
fn load(inst: &Instance, dir: &Path) -> (Problem, Vec<Vec<u32>>) {
    let text = serde_json::to_string_pretty(&inst.problem).unwrap();
    let value: Value = serde_json::from_str(&text).unwrap();
    let problem = Problem::from_json(&value, dir, "problem.json")
        .unwrap_or_else(|e| inst.fail(format!("from_json: {e}")));
    if problem.map.graph.num_vertices() != inst.nv {
        inst.fail(format!(
            "the library sees {} vertices, the generator made {}",
            problem.map.graph.num_vertices(),
            inst.nv
        ));
    }
    if problem.k != inst.k {
        inst.fail("k was not read back");
    }
    let paths = problem
        .parse_paths(&inst.paths, "paths.json")
        .unwrap_or_else(|e| inst.fail(format!("parse_paths: {e}")));
    let want: Vec<Vec<u32>> = inst
        .path_ids
        .iter()
        .map(|p| p.iter().map(|&v| v as u32).collect())
        .collect();
    if paths != want {
        inst.fail(format!("paths resolved to {paths:?}, want {want:?}"));
    }
    (problem, paths)
}

/// `|a − b|`, infinite when either is NaN (so that `f64::max` cannot drop it).
fn gap(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    if d.is_nan() {
        f64::INFINITY
    } else {
        d
    }
}

fn survive(d: &[f64], k: usize) -> f64 {
    d[k..].iter().sum()
}

#[test]
fn all_methods_match_brute_force_on_random_instances() {
    let dir = temp_dir("random");
    let models = [
        Model::Disc,
        Model::VariableDisc,
        Model::Fixed,
        Model::Variable,
    ];
    let kinds = [Kind::MovingAi, Kind::Grid, Kind::Graph];
    // KSURV_REFERENCE_INSTANCES raises the count for a longer hunt (e.g. 5000 in release).
    let count = std::env::var("KSURV_REFERENCE_INSTANCES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(240usize);
    let mut worst = [0.0f64; 2]; // exact, inclusion-exclusion
    let mut worst_sigma = 0.0f64;
    let (mut nondegenerate, mut covered) = (0usize, 0usize);
    let mut seen = std::collections::BTreeSet::new();
    let mut duplicates = 0;
    let mut different_pairs = 0;
    for index in 0..count {
        let (model, kind) = (models[index % 4], kinds[index / 4 % 3]);
        let inst = gen_instance(index, model, kind, &dir);
        let (problem, paths) = load(&inst, &dir);
        let n = paths.len();
        seen.insert(format!(
            "{model:?}/{kind:?}/{}",
            inst.problem["map"]["neighborhood"]
        ));
        duplicates += (1..n).any(|i| paths[..i].contains(&paths[i])) as usize;
        different_pairs += problem.robots.iter().any(|r| *r != problem.robots[0]) as usize;

        let (want, want_survival) = brute_force(&inst.outcomes, &inst.path_masks());
        let total: f64 = want.iter().sum();
        if (total - 1.0).abs() > 1e-12 {
            inst.fail(format!("reference bug: distribution sums to {total}"));
        }
        let graph = &problem.map.graph;
        for (slot, method) in [Method::Exact, Method::InclusionExclusion]
            .into_iter()
            .enumerate()
        {
            let e = evaluate(&problem.traps, graph, &paths, problem.k, method)
                .unwrap_or_else(|e| inst.fail(format!("{method:?}: {e}")));
            if e.distribution.len() != n + 1 {
                inst.fail(format!(
                    "{method:?}: distribution has {} entries for n = {n}",
                    e.distribution.len()
                ));
            }
            let mut err = 0.0f64;
            for j in 0..=n {
                err = err.max(gap(e.distribution[j], want[j]));
                err = err.max(gap(e.survive_k(j), survive(&want, j)));
            }
            for (got, want) in e.survival.iter().zip(&want_survival) {
                err = err.max(gap(*got, *want));
            }
            if err > TOL {
                inst.fail(format!(
                    "{method:?}: error {err:e}\n got {:?} survival {:?}\nwant {want:?} survival {want_survival:?}",
                    e.distribution, e.survival
                ));
            }
            worst[slot] = worst[slot].max(err);
        }

        let method = Method::MonteCarlo {
            samples: MC_SAMPLES,
            seed: index as u64,
        };
        let e = evaluate(&problem.traps, graph, &paths, problem.k, method)
            .unwrap_or_else(|e| inst.fail(format!("monte carlo: {e}")));
        for j in 0..=n {
            let (s, got) = (survive(&want, j), e.survive_k(j));
            let se = (s * (1.0 - s) / MC_SAMPLES as f64).max(0.0).sqrt();
            if gap(got, s) > MC_SIGMAS * se + 1e-12 {
                inst.fail(format!("monte carlo Survive_{j} = {got}, exact {s}: more than {MC_SIGMAS} standard errors ({se:e}) off"));
            }
            if se > 0.0 {
                worst_sigma = worst_sigma.max((got - s).abs() / se);
            }
        }
        for (got, want) in e.survival.iter().zip(&want_survival) {
            if gap(*got, *want) > TOL {
                inst.fail("monte carlo: per-path survival must be exact");
            }
        }
        let ci = e
            .confidence_interval
            .unwrap_or_else(|| inst.fail("monte carlo without confidence_interval"));
        let x = (e.survive_k(problem.k) * MC_SAMPLES as f64).round();
        let mine = wilson(x, MC_SAMPLES as f64);
        if (ci[0] - mine[0]).abs() > 1e-12 || (ci[1] - mine[1]).abs() > 1e-12 {
            inst.fail(format!("Wilson interval {ci:?}, recomputed {mine:?}"));
        }
        let s = survive(&want, problem.k);
        if s > 1e-3 && s < 1.0 - 1e-3 {
            nondegenerate += 1;
            covered += (ci[0] <= s && s <= ci[1]) as usize;
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    let coverage = covered as f64 / nondegenerate as f64;
    println!(
        "{count} instances; worst error: exact {:e}, inclusion-exclusion {:e}; Monte Carlo worst {worst_sigma:.2} standard errors; \
         Wilson 95% coverage {covered}/{nondegenerate} = {coverage:.3}; {duplicates} with duplicate paths, {different_pairs} with different pairs",
        worst[0], worst[1]
    );
    println!("covered: {seen:?}");
    // 4 models x (MovingAI 4/8, inline 4/8 or default, explicit graph).
    assert!(seen.len() >= 4 * 4, "coverage of models and maps: {seen:?}");
    assert!(
        duplicates >= 20 && different_pairs >= 20,
        "duplicates {duplicates}, different pairs {different_pairs}"
    );
    // About 95% expected; with 100+ instances, 88% is more than 3 standard deviations below.
    assert!(
        nondegenerate >= 100,
        "only {nondegenerate} non-degenerate instances"
    );
    assert!(
        coverage >= 0.88,
        "Wilson 95% intervals cover the exact value in only {covered}/{nondegenerate}"
    );
}

// ---- Exactness edge cases -------------------------------------------------------------------

/// A 2x3 grid `0 1 2 / 3 4 5`, as JSON, with the given traps and robots.
fn small_problem(traps: Value, robots: Value, k: usize) -> Problem {
    let json = json!({"map": {"grid": ["...", "..."]}, "traps": traps, "robots": robots, "k": k});
    Problem::from_json(&json, Path::new("."), "edge.json").unwrap_or_else(|e| panic!("{e}"))
}

/// Brute force on a problem whose traps are explicit (`fixed` or `variable`) or `disc`.
fn brute_force_of(problem: &Problem, paths: &[Vec<u32>]) -> Vec<f64> {
    use ksurv::traps::TrapModel;
    let outcomes: Vec<Vec<(u64, f64)>> = match &problem.traps {
        TrapModel::Fixed(f) => (0..f.p.len())
            .map(|t| {
                vec![
                    (
                        f.members_of(t, &mut Vec::new())
                            .iter()
                            .fold(0, |m, &v| m | 1 << v),
                        f.p[t],
                    ),
                    (0, 1.0 - f.p[t]),
                ]
            })
            .collect(),
        TrapModel::Variable(v) => (0..v.num_traps())
            .map(|t| {
                let r = v.shape_range[t] as usize..v.shape_range[t + 1] as usize;
                let mut o: Vec<(u64, f64)> = r
                    .map(|s| {
                        (
                            v.members.row(s).iter().fold(0, |m, &x| m | 1 << x),
                            v.shape_p[s],
                        )
                    })
                    .collect();
                let used: f64 = o.iter().map(|x| x.1).sum();
                o.push((0, (1.0 - used).max(0.0)));
                o
            })
            .collect(),
        TrapModel::VariableDisc(_) | TrapModel::Composite(_) => unreachable!("not used here"),
    };
    let masks: Vec<u64> = paths
        .iter()
        .map(|p| p.iter().fold(0, |m, &v| m | 1 << v))
        .collect();
    brute_force(&outcomes, &masks).0
}

fn all_methods(problem: &Problem, paths: &[Vec<u32>]) -> Vec<(Method, Vec<f64>)> {
    let mut methods = vec![Method::Exact];
    if inclusion_exclusion::terms(paths.len()) <= inclusion_exclusion::MAX_TERMS {
        methods.push(Method::InclusionExclusion);
    }
    methods
        .into_iter()
        .map(|m| {
            (
                m,
                evaluate(&problem.traps, &problem.map.graph, paths, problem.k, m)
                    .unwrap_or_else(|e| panic!("{m:?}: {e}"))
                    .distribution,
            )
        })
        .collect()
}

fn assert_close(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (a, b) in got.iter().zip(want) {
        assert!((a - b).abs() <= TOL, "{what}: got {got:?}, want {want:?}");
    }
}

#[test]
fn certain_and_impossible_traps() {
    // Path A = 0-1-2 meets the p = 1 trap {1}; path B = 0-3-4-5-2 meets the p = 0 trap {4}
    // and the p = 0.5 trap {5}; path C = 0 (start = goal) meets nothing.
    let traps = json!({"model": "fixed", "traps": [
        {"vertices": [[1, 0]], "p": 1.0}, {"vertices": [[1, 1]], "p": 0.0}, {"vertices": [[2, 1]], "p": 0.5}]});
    let robots = json!([{"start": 0, "goal": 2}, {"start": 0, "goal": 2}, {"start": 0, "goal": 0}]);
    let problem = small_problem(traps, robots, 1);
    let paths = vec![vec![0, 1, 2], vec![0, 3, 4, 5, 2], vec![0]];
    for (m, d) in all_methods(&problem, &paths) {
        assert_close(&d, &[0.0, 0.5, 0.5, 0.0], &format!("{m:?}"));
    }
    // Uniform p = 1 (every vertex a certain disc) and uniform p = 0.
    for (p, want) in [(1.0, vec![1.0, 0.0, 0.0]), (0.0, vec![0.0, 0.0, 1.0])] {
        let problem = small_problem(
            json!({"model": "disc", "radius": 1, "p": p}),
            json!({"count": 2, "start": 0, "goal": 5}),
            1,
        );
        let paths = vec![vec![0, 1, 2, 5], vec![0, 3, 4, 5]];
        for (m, d) in all_methods(&problem, &paths) {
            assert_close(&d, &want, &format!("disc p = {p}, {m:?}"));
        }
    }
    // A variable trap whose one shape is certain.
    let traps = json!({"model": "variable", "traps": [{"shapes": [{"vertices": [4], "p": 1.0}]},
        {"shapes": [{"vertices": [1], "p": 0.25}, {"vertices": [3], "p": 0.75}]}]});
    let problem = small_problem(traps, json!({"count": 3, "start": 0, "goal": 2}), 1);
    let paths = vec![vec![0, 1, 2], vec![0, 3, 4, 5, 2], vec![0, 3, 0, 1, 2]];
    let want = brute_force_of(&problem, &paths);
    assert_close(&want, &[0.25, 0.75, 0.0, 0.0], "reference");
    for (m, d) in all_methods(&problem, &paths) {
        assert_close(&d, &want, &format!("{m:?}"));
    }
}

#[test]
fn one_path() {
    let traps = json!({"model": "fixed", "traps": [{"vertices": [1, 2], "p": 0.3}, {"vertices": [2], "p": 0.2}, {"vertices": [3], "p": 0.9}]});
    let problem = small_problem(traps, json!([{"start": 0, "goal": 2}]), 1);
    let paths = vec![vec![0, 1, 2]];
    for (m, d) in all_methods(&problem, &paths) {
        assert_close(&d, &[1.0 - 0.7 * 0.8, 0.7 * 0.8], &format!("{m:?}"));
    }
}

#[test]
fn identical_paths_collapse() {
    for traps in [
        json!({"model": "disc", "radius": 1, "p": 0.1}),
        json!({"model": "fixed", "traps": [{"vertices": [1], "p": 0.3}, {"vertices": [4], "p": 0.6}]}),
        json!({"model": "variable", "traps": [{"shapes": [{"vertices": [1], "p": 0.3}, {"vertices": [4], "p": 0.6}]}]}),
        json!({"model": "variable-disc", "mean_radius": 1, "p": 0.1}),
    ] {
        let problem = small_problem(traps.clone(), json!({"count": 6, "start": 0, "goal": 2}), 3);
        let paths = vec![vec![0, 1, 2]; 6];
        let alone = problem
            .traps
            .survival(&ksurv::eval::forbids(&problem.traps, &problem.map.graph, &paths[..1])[0]);
        let mut want = vec![0.0; 7];
        want[0] = 1.0 - alone;
        want[6] = alone;
        for (m, d) in all_methods(&problem, &paths) {
            assert_close(&d, &want, &format!("{traps} {m:?}"));
        }
    }
}

#[test]
fn paths_meeting_no_trap_always_arrive() {
    let traps = json!({"model": "fixed", "traps": [{"vertices": [[1, 1]], "p": 0.5}, {"vertices": [], "p": 0.7}]});
    let problem = small_problem(traps, json!({"count": 3, "start": 0, "goal": 2}), 3);
    let paths = vec![vec![0, 1, 2], vec![0, 1, 0, 1, 2], vec![0, 1, 2]];
    for (m, d) in all_methods(&problem, &paths) {
        assert_eq!(d, vec![0.0, 0.0, 0.0, 1.0], "{m:?}");
    }
    let traps = json!({"model": "variable", "traps": [{"shapes": [{"vertices": [5], "p": 1.0}]}]});
    let problem = small_problem(traps, json!({"count": 3, "start": 0, "goal": 2}), 3);
    for (m, d) in all_methods(&problem, &paths) {
        assert_eq!(d, vec![0.0, 0.0, 0.0, 1.0], "{m:?}");
    }
}

#[test]
fn twenty_four_paths_work_and_twenty_five_are_refused() {
    // 24 walks 0 → 5 on the 2x3 grid, built from a few detours, under three models.
    let detours: [&[u32]; 6] = [
        &[0, 1, 2, 5],
        &[0, 3, 4, 5],
        &[0, 1, 4, 5],
        &[0, 3, 4, 1, 2, 5],
        &[0, 1, 0, 3, 4, 5],
        &[0, 1, 4, 3, 4, 5],
    ];
    let paths: Vec<Vec<u32>> = (0..24)
        .map(|i| detours[(i * 7 + i / 5) % 6].to_vec())
        .collect();
    for traps in [
        json!({"model": "disc", "radius": 0.5, "p": 0.05}),
        json!({"model": "fixed", "traps": [{"vertices": [1], "p": 0.3}, {"vertices": [3, 2], "p": 0.1}, {"vertices": [4], "p": 1.0}]}),
        json!({"model": "variable", "traps": [{"shapes": [{"vertices": [1], "p": 0.3}, {"vertices": [4], "p": 0.6}]},
            {"shapes": [{"vertices": [2, 3], "p": 0.5}]}]}),
    ] {
        let problem = small_problem(
            traps.clone(),
            json!({"count": 24, "start": 0, "goal": 5}),
            12,
        );
        let e = evaluate(
            &problem.traps,
            &problem.map.graph,
            &paths,
            12,
            Method::Exact,
        )
        .unwrap();
        assert_close(
            &e.distribution,
            &brute_force_of(&problem, &paths),
            &format!("n = 24, {traps}"),
        );

        let problem = small_problem(
            traps.clone(),
            json!({"count": 25, "start": 0, "goal": 5}),
            12,
        );
        let mut paths25 = paths.clone();
        paths25.push(detours[0].to_vec());
        // 25 robots on a few distinct routes: robots on identical paths share one weighted slot,
        // so this is still exact; only more than 24 *distinct* paths are refused.
        let e = evaluate(
            &problem.traps,
            &problem.map.graph,
            &paths25,
            12,
            Method::Exact,
        )
        .unwrap();
        assert_close(
            &e.distribution,
            &brute_force_of(&problem, &paths25),
            &format!("n = 25 on few routes, {traps}"),
        );
        assert!(matches!(
            ExactEvaluator::new(&problem.traps, MAX_EXACT_PATHS + 1),
            Err(Error::Limit(_))
        ));
    }
}

#[test]
fn inclusion_exclusion_refuses_politely_past_its_term_limit() {
    assert!(inclusion_exclusion::terms(6) <= inclusion_exclusion::MAX_TERMS);
    assert!(inclusion_exclusion::terms(7) > inclusion_exclusion::MAX_TERMS);
    let traps = json!({"model": "fixed", "traps": [{"vertices": [1], "p": 0.3}, {"vertices": [4], "p": 0.2}]});
    let problem = small_problem(traps, json!({"count": 7, "start": 0, "goal": 2}), 1);
    let paths: Vec<Vec<u32>> = (0..7)
        .map(|i| {
            if i % 2 == 0 {
                vec![0, 1, 2]
            } else {
                vec![0, 3, 4, 5, 2]
            }
        })
        .collect();
    let start = std::time::Instant::now();
    let err = evaluate(
        &problem.traps,
        &problem.map.graph,
        &paths,
        1,
        Method::InclusionExclusion,
    )
    .unwrap_err();
    assert!(
        start.elapsed().as_secs_f64() < 1.0,
        "refusing must be immediate"
    );
    assert!(matches!(err, Error::Limit(_)), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains("n = 7") && msg.contains("2^24") && msg.contains("the exact method"),
        "{msg}"
    );
    // A single Survive_k past the limit is refused too, while small ones still work.
    let fs = ksurv::eval::forbids(&problem.traps, &problem.map.graph, &paths);
    assert!(matches!(
        inclusion_exclusion::survive_k(&problem.traps, &fs, 3),
        Err(Error::Limit(_))
    ));
    let s1 = inclusion_exclusion::survive_k(&problem.traps, &fs, 1).unwrap();
    let exact = evaluate(&problem.traps, &problem.map.graph, &paths, 1, Method::Exact).unwrap();
    assert!((s1 - exact.survive_k(1)).abs() <= TOL);
    // n = 6 is inside the limit and agrees with the brute force.
    let problem = small_problem(
        problem_traps_json(),
        json!({"count": 6, "start": 0, "goal": 2}),
        1,
    );
    let paths6: Vec<Vec<u32>> = paths[..6].to_vec();
    let e = evaluate(
        &problem.traps,
        &problem.map.graph,
        &paths6,
        1,
        Method::InclusionExclusion,
    )
    .unwrap();
    assert_close(
        &e.distribution,
        &brute_force_of(&problem, &paths6),
        "n = 6 inclusion-exclusion",
    );
}

fn problem_traps_json() -> Value {
    json!({"model": "fixed", "traps": [{"vertices": [1], "p": 0.3}, {"vertices": [4, 2], "p": 0.2}, {"vertices": [3], "p": 0.45}]})
}

#[test]
fn inclusion_exclusion_refuses_many_paths_without_overflow() {
    // C(n, k) overflows 128 bits for n in the hundreds; the refusal must not depend on it.
    let traps = json!({"model": "fixed", "traps": [{"vertices": [1], "p": 0.3}]});
    for n in [64usize, 65, 130, 200, 1000, 25] {
        let problem = small_problem(traps.clone(), json!({"count": n, "start": 0, "goal": 2}), 1);
        let paths = vec![vec![0u32, 1, 2]; n];
        let err = evaluate(
            &problem.traps,
            &problem.map.graph,
            &paths,
            1,
            Method::InclusionExclusion,
        )
        .unwrap_err();
        assert!(matches!(err, Error::Limit(_)), "n = {n}: {err:?}");
        assert!(
            inclusion_exclusion::terms(n) > inclusion_exclusion::MAX_TERMS,
            "n = {n}"
        );
        // A single Survive_k is refused too, even when C(n, k) is small (k = n: one term), rather
        // than enumerating (or allocating for) all 2^n subsets.
        let fs = ksurv::eval::forbids(&problem.traps, &problem.map.graph, &paths);
        for k in [n, 1, n - 1] {
            let r = inclusion_exclusion::survive_k(&problem.traps, &fs, k);
            assert!(matches!(r, Err(Error::Limit(_))), "n = {n}, k = {k}: {r:?}");
        }
    }
}

#[test]
fn many_distinct_paths_agree_with_brute_force() {
    // 14 paths with pairwise different forbidden sets, so the exact evaluator's transforms run
    // over 2^14 entries (past their cache-blocked low bits).
    use ksurv::traps::{FixedTraps, TrapModel};
    let nv = 16usize;
    let graph = ksurv::graph::Graph::from_edges((0..nv).map(|v| [v as f64, 0.0]).collect(), &[]);
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    // Path i holds vertex i (met by trap i alone) and maybe the shared vertices 14 and 15.
    let paths: Vec<Vec<u32>> = (0..14u32)
        .map(|i| {
            [i, 14, 15]
                .into_iter()
                .filter(|&v| v == i || rng.random_bool(0.5))
                .collect()
        })
        .collect();
    for case in ["non-uniform", "uniform", "with a certain trap"] {
        let mut traps: Vec<(Vec<u32>, f64)> = (0..14u32)
            .map(|v| (vec![v], rng.random::<f64>() * 0.3))
            .collect();
        traps.push((vec![14, 3], 0.2));
        traps.push((vec![15], 0.4));
        match case {
            "uniform" => traps.iter_mut().for_each(|t| t.1 = 0.125),
            "with a certain trap" => traps[5].1 = 1.0,
            _ => {}
        }
        let model = TrapModel::Fixed(FixedTraps::new(traps.clone(), nv).unwrap());
        let fs = ksurv::eval::forbids(&model, &graph, &paths);
        let distinct: std::collections::HashSet<_> = fs.iter().map(|f| &**f).collect();
        assert_eq!(distinct.len(), 14, "{case}: forbidden sets must differ");
        let outcomes: Vec<Vec<(u64, f64)>> = traps
            .iter()
            .map(|(vs, p)| vec![(vs.iter().fold(0, |m, &v| m | 1 << v), *p), (0, 1.0 - p)])
            .collect();
        let masks: Vec<u64> = paths
            .iter()
            .map(|p| p.iter().fold(0, |m, &v| m | 1 << v))
            .collect();
        let (want, _) = brute_force(&outcomes, &masks);
        let got = evaluate(&model, &graph, &paths, 1, Method::Exact)
            .unwrap()
            .distribution;
        assert_close(&got, &want, case);
    }
}

#[test]
fn subset_transforms_match_their_definitions() {
    use ksurv::eval::exact::{mobius_supersets, zeta_subsets};
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for m in [0usize, 1, 5, 11, 12, 14] {
        let a: Vec<i64> = (0..1usize << m).map(|_| rng.random_range(-5..=5)).collect();
        let mut z = a.clone();
        zeta_subsets(&mut z, m);
        let mut f: Vec<f64> = a.iter().map(|&x| x as f64).collect();
        mobius_supersets(&mut f, m);
        // Spot-check the definitions on a sample of sets (all of them for small m).
        for u in (0..1usize << m).step_by(1.max((1 << m) / 300)) {
            let zs: i64 = (0..1usize << m).filter(|s| s & !u == 0).map(|s| a[s]).sum();
            assert_eq!(z[u], zs, "zeta, m = {m}, U = {u}");
            let ms: f64 = (0..1usize << m)
                .filter(|s| s & u == u)
                .map(|s| {
                    if (s ^ u).count_ones() % 2 == 0 {
                        a[s] as f64
                    } else {
                        -a[s] as f64
                    }
                })
                .sum();
            assert_eq!(f[u], ms, "mobius, m = {m}, T = {u}");
        }
    }
}

#[test]
fn different_forbidden_sets_with_equal_sums_stay_apart() {
    // {1, 5, 6} and {2, 3, 7} have equal lengths, sums (12) and sums of squares (62): a cheap
    // fingerprint cannot tell them apart, the class test must.
    use ksurv::traps::{FixedTraps, TrapModel};
    let graph = ksurv::graph::Graph::from_edges((0..8).map(|v| [v as f64, 0.0]).collect(), &[]);
    let traps: Vec<(Vec<u32>, f64)> = (0..8u32)
        .map(|v| (vec![v], 0.1 + 0.05 * v as f64))
        .collect();
    let outcomes: Vec<Vec<(u64, f64)>> = traps
        .iter()
        .map(|(vs, p)| vec![(1 << vs[0], *p), (0, 1.0 - p)])
        .collect();
    for uniform in [false, true] {
        let mut traps = traps.clone();
        let mut outcomes = outcomes.clone();
        if uniform {
            traps.iter_mut().for_each(|t| t.1 = 0.3);
            outcomes
                .iter_mut()
                .for_each(|o| *o = vec![(o[0].0, 0.3), (0, 0.7)]);
        }
        let model = TrapModel::Fixed(FixedTraps::new(traps, 8).unwrap());
        let paths = vec![vec![1, 5, 6], vec![2, 3, 7], vec![1, 5, 6]];
        let masks: Vec<u64> = paths
            .iter()
            .map(|p| p.iter().fold(0, |m, &v| m | 1 << v))
            .collect();
        let (want, _) = brute_force(&outcomes, &masks);
        let got = evaluate(&model, &graph, &paths, 1, Method::Exact)
            .unwrap()
            .distribution;
        assert_close(&got, &want, &format!("uniform = {uniform}"));
    }
}
