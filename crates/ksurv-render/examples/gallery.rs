//! Writes sample pictures of the renderer to a directory (default `/tmp`), to look at:
//! `render-paper.png` (the paper's environment, 5 paths, some coinciding), `render-berlin.png`
//! (a MovingAI city map), `render-world.png` (a world-metre grid, y up), `render-graph.png` (a
//! largish explicit graph), `render-geo.png` (a synthetic geographic road grid) and
//! `render-figure6.png`.
//!
//! `cargo run -p ksurv-render --example gallery [DIR]`

use ksurv::graph::{Graph, VertexId};
use ksurv::maps::grid::{build, GridFrame};
use ksurv::maps::{nearest_vertex, GeoInfo, Map, MapKind};
use ksurv::problem::{Problem, Robot, TrapSpec};
use ksurv_render::plot::{Figure6, Panel, Series};
use ksurv_render::{figure6_svg, render_svg, write_png, RenderOptions};
use std::collections::BinaryHeap;
use std::path::{Path, PathBuf};

/// Dijkstra from `s` to `g` where each vertex of `penal` costs `factor` times more to enter.
fn route(graph: &Graph, s: VertexId, g: VertexId, penal: &[f64]) -> Vec<VertexId> {
    let n = graph.num_vertices();
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    dist[s as usize] = 0.0;
    heap.push((std::cmp::Reverse(0u64), s));
    while let Some((std::cmp::Reverse(dk), u)) = heap.pop() {
        let d = f64::from_bits(dk);
        if d > dist[u as usize] {
            continue;
        }
        if u == g {
            break;
        }
        for (v, w) in graph.edges_of(u) {
            let nd = d + w * penal[v as usize];
            if nd < dist[v as usize] {
                dist[v as usize] = nd;
                prev[v as usize] = u;
                heap.push((std::cmp::Reverse(nd.to_bits()), v));
            }
        }
    }
    let mut p = vec![g];
    while *p.last().unwrap() != s {
        p.push(prev[*p.last().unwrap() as usize]);
    }
    p.reverse();
    p
}

/// `count` paths by the iterative penalty method (each used vertex costs `factor` more).
fn penalty_paths(
    graph: &Graph,
    s: VertexId,
    g: VertexId,
    count: usize,
    factor: f64,
) -> Vec<Vec<VertexId>> {
    let mut penal = vec![1.0; graph.num_vertices()];
    let mut out = Vec::new();
    for _ in 0..count {
        let p = route(graph, s, g, &penal);
        for &v in &p {
            penal[v as usize] *= factor;
        }
        out.push(p);
    }
    out
}

fn save(problem: &Problem, paths: &[Vec<VertexId>], title: &str, seed: u64, file: &Path) {
    let eval = ksurv::eval::evaluate(
        &problem.traps,
        &problem.map.graph,
        paths,
        problem.k,
        ksurv::eval::Method::Exact,
    )
    .ok();
    let opts = RenderOptions {
        traps_seed: Some(seed),
        title: Some(title.into()),
        survivability: eval.map(|e| e.survive_k(problem.k)),
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let svg = render_svg(problem, Some(paths), &opts);
    let t_svg = t.elapsed();
    write_png(&svg, file).expect("png");
    println!(
        "{}: svg {} bytes in {:?}, svg+png {:?}",
        file.display(),
        svg.len(),
        t_svg,
        t.elapsed()
    );
    std::fs::write(file.with_extension("svg"), svg).expect("svg");
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "/tmp".into()));

    // (a) The paper's environment: three robots on one route, two on detours.
    let paper = ksurv::paper::environment(1, 5, 1);
    let r = paper.robots[0];
    let alt = penalty_paths(&paper.map.graph, r.start, r.goal, 3, 2.0);
    let paths = vec![
        alt[0].clone(),
        alt[0].clone(),
        alt[0].clone(),
        alt[1].clone(),
        alt[2].clone(),
    ];
    save(
        &paper,
        &paths,
        "Paper environment, seed 1",
        7,
        &dir.join("render-paper.png"),
    );

    // (b) A MovingAI city map.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/movingai/Berlin_1_256.map");
    let map = ksurv::maps::grid::load_movingai(&root, 8).expect("Berlin map");
    let s = nearest_vertex(&map.graph, [8.0, 8.0]).unwrap();
    let g = nearest_vertex(&map.graph, [248.0, 240.0]).unwrap();
    let berlin = Problem::new(
        map,
        TrapSpec::Disc {
            radius: 5.0,
            p: 0.004,
        },
        vec![Robot { start: s, goal: g }; 4],
        2,
        "x",
    )
    .unwrap();
    let paths = penalty_paths(&berlin.map.graph, s, g, 4, 1.5);
    let paths = vec![
        paths[0].clone(),
        paths[0].clone(),
        paths[1].clone(),
        paths[3].clone(),
    ];
    save(
        &berlin,
        &paths,
        "Berlin_1_256",
        1,
        &dir.join("render-berlin.png"),
    );

    // (c) A world-metre grid (as a ROS map): a block in the top-left rows, a wall at the bottom.
    let (w, h) = (160, 100);
    let mut free = vec![true; w * h];
    for y in 0..h {
        for x in 0..w {
            let block = (8..30).contains(&x) && (6..20).contains(&y);
            let wall = y == 80 && (20..140).contains(&x);
            let pillar = (70..74).contains(&x) && (20..80).contains(&y);
            free[y * w + x] = !(block || wall || pillar);
        }
    }
    let map = build(
        w,
        h,
        &free,
        8,
        GridFrame::World {
            resolution: 0.05,
            origin: [-2.0, -3.0],
        },
    )
    .unwrap();
    let info = map.grid().unwrap();
    let (s, g) = (
        info.vertex_of_cell[5 * w + 5],
        info.vertex_of_cell[95 * w + 150],
    );
    let world = Problem::new(
        map,
        TrapSpec::Disc {
            radius: 0.3,
            p: 0.002,
        },
        vec![Robot { start: s, goal: g }; 3],
        1,
        "x",
    )
    .unwrap();
    let paths = penalty_paths(&world.map.graph, s, g, 3, 2.0);
    save(
        &world,
        &paths,
        "World frame (block top-left, wall near the bottom)",
        3,
        &dir.join("render-world.png"),
    );

    // (d) A largish explicit graph: a jittered 70 x 50 lattice with a third of the edges removed.
    let (gw, gh) = (70usize, 50usize);
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut vertices = Vec::new();
    for y in 0..gh {
        for x in 0..gw {
            vertices.push(serde_json::json!([
                x as f64 * 10.0 + rnd() * 6.0,
                y as f64 * 10.0 + rnd() * 6.0
            ]));
        }
    }
    let mut edges = Vec::new();
    for y in 0..gh {
        for x in 0..gw {
            let v = y * gw + x;
            if x + 1 < gw && rnd() < 0.7 {
                edges.push(serde_json::json!([v, v + 1]));
            }
            if y + 1 < gh && rnd() < 0.7 {
                edges.push(serde_json::json!([v, v + gw]));
            }
        }
    }
    let json = serde_json::json!({
        "map": {"graph": {"vertices": vertices, "edges": edges}},
        "traps": {"model": "disc", "radius": 25, "p": 0.002},
        "robots": {"count": 4, "start": 0, "goal": gw * gh - 1},
        "k": 2
    });
    match Problem::from_json(&json, Path::new("."), "<graph>") {
        Ok(graph) => {
            let r = graph.robots[0];
            let paths = penalty_paths(&graph.map.graph, r.start, r.goal, 4, 3.0);
            save(
                &graph,
                &paths,
                "Explicit graph, 3500 vertices",
                5,
                &dir.join("render-graph.png"),
            );
        }
        Err(e) => println!("graph problem: {e}"),
    }

    // (e) A synthetic geographic map: a 3 km road lattice in metres, shown y-up with a scale bar.
    let (gw, gh) = (60usize, 40usize);
    let coords: Vec<[f64; 2]> = (0..gw * gh)
        .map(|i| [(i % gw) as f64 * 50.0, (i / gw) as f64 * 50.0])
        .collect();
    let mut es = Vec::new();
    for i in 0..gw * gh {
        let (x, y) = (i % gw, i / gw);
        if x + 1 < gw && (y % 4 == 0 || x % 7 == 0 || rnd() < 0.3) {
            es.push((i as u32, (i + 1) as u32, 50.0));
        }
        if y + 1 < gh && (x % 5 == 0 || rnd() < 0.3) {
            es.push((i as u32, (i + gw) as u32, 50.0));
        }
    }
    let map = Map {
        graph: Graph::from_edges(coords, &es),
        kind: MapKind::Geo(GeoInfo {
            lon0: 7.42,
            lat0: 43.73,
        }),
    };
    let s = nearest_vertex(&map.graph, [0.0, 0.0]).unwrap();
    let g = nearest_vertex(&map.graph, [2950.0, 1800.0]).unwrap();
    match Problem::new(
        map,
        TrapSpec::Disc {
            radius: 150.0,
            p: 0.002,
        },
        vec![Robot { start: s, goal: g }; 3],
        1,
        "x",
    ) {
        Ok(geo) => {
            let paths = penalty_paths(&geo.map.graph, s, g, 3, 2.0);
            save(
                &geo,
                &paths,
                "Geographic (synthetic)",
                2,
                &dir.join("render-geo.png"),
            );
        }
        Err(e) => println!("geo problem: {e}"),
    }

    // Large maps, for timing: a 1024 x 1024 grid with 4000 random rectangles, and a 250 000-vertex
    // lattice graph.
    let side = 1024;
    let mut free = vec![true; side * side];
    for _ in 0..4000 {
        let (x0, y0) = (
            (rnd() * side as f64) as usize,
            (rnd() * side as f64) as usize,
        );
        let (bw, bh) = (1 + (rnd() * 20.0) as usize, 1 + (rnd() * 20.0) as usize);
        for y in y0..(y0 + bh).min(side) {
            for x in x0..(x0 + bw).min(side) {
                free[y * side + x] = false;
            }
        }
    }
    free[0] = true;
    free[side * side - 1] = true;
    let map = build(side, side, &free, 4, GridFrame::Cells).unwrap();
    let info = map.grid().unwrap();
    let comps = map.graph.components();
    let s = info.vertex_of_cell[0];
    let g = (0..map.graph.num_vertices() as u32)
        .rev()
        .find(|&v| comps[v as usize] == comps[s as usize])
        .unwrap();
    if let Ok(big) = Problem::new(
        map,
        TrapSpec::Disc {
            radius: 5.0,
            p: 0.0005,
        },
        vec![Robot { start: s, goal: g }; 2],
        1,
        "x",
    ) {
        let paths = penalty_paths(&big.map.graph, s, g, 2, 2.0);
        save(
            &big,
            &paths,
            "1024 x 1024 grid",
            1,
            &dir.join("render-big-grid.png"),
        );
    }
    let side = 500;
    let coords: Vec<[f64; 2]> = (0..side * side)
        .map(|i| {
            [
                (i % side) as f64 * 20.0 + rnd() * 8.0,
                (i / side) as f64 * 20.0 + rnd() * 8.0,
            ]
        })
        .collect();
    let mut es = Vec::new();
    for i in 0..side * side {
        if i % side + 1 < side && rnd() < 0.8 {
            es.push((i as u32, (i + 1) as u32, 20.0));
        }
        if i / side + 1 < side && rnd() < 0.8 {
            es.push((i as u32, (i + side) as u32, 20.0));
        }
    }
    let map = Map {
        graph: Graph::from_edges(coords, &es),
        kind: MapKind::Geo(GeoInfo {
            lon0: 7.42,
            lat0: 43.73,
        }),
    };
    let comps = map.graph.components();
    let s = 0;
    let g = (0..map.graph.num_vertices() as u32)
        .rev()
        .find(|&v| comps[v as usize] == comps[0])
        .unwrap();
    if let Ok(big) = Problem::new(
        map,
        TrapSpec::Disc {
            radius: 60.0,
            p: 0.0002,
        },
        vec![Robot { start: s, goal: g }; 3],
        1,
        "x",
    ) {
        let paths = penalty_paths(&big.map.graph, s, g, 3, 2.0);
        save(
            &big,
            &paths,
            "250 000-vertex graph",
            1,
            &dir.join("render-big-graph.png"),
        );
    }

    // Figure 6 with made-up numbers.
    let sel = [
        "random",
        "remote-clique",
        "remote-edge",
        "remote-pseudoforest",
        "survivability",
        "first-n",
    ];
    let mut panels = Vec::new();
    for k in 1..=4 {
        let mut series = Vec::new();
        for (gi, gen) in ["random-tree", "penalty"].iter().enumerate() {
            for (si, s) in sel.iter().enumerate() {
                if gi == 0 && *s == "first-n" {
                    continue;
                }
                let base = 0.97 - 0.06 * k as f64 - 0.01 * si as f64 + 0.01 * gi as f64;
                series.push(Series {
                    name: format!("{gen} + {s}"),
                    group: s.to_string(),
                    dashed: gi == 1,
                    values: [base, base + 0.01, base + 0.03 / k as f64],
                });
            }
        }
        panels.push(Panel { k, series });
    }
    let fig = Figure6 {
        title: Some("Figure 6 (made-up numbers)".into()),
        panels,
    };
    let svg = figure6_svg(&fig).expect("figure 6");
    write_png(&svg, &dir.join("render-figure6.png")).expect("png");
    std::fs::write(dir.join("render-figure6.svg"), svg).expect("svg");
    println!("figure 6 written");
}
