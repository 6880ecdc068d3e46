//! End-to-end checks of the render crate: SVG structure, PNG decoding and size, determinism,
//! GeoJSON content and Figure 6.

use ksurv::graph::{Graph, VertexId};
use ksurv::maps::grid::{build, GridFrame};
use ksurv::maps::{GeoInfo, Map, MapKind};
use ksurv::problem::{Problem, Robot, TrapSpec};
use ksurv_render::plot::{Figure6, Panel, Series};
use ksurv_render::png::parse_svg;
use ksurv_render::{figure6_svg, plan_geojson, render_svg, svg_to_png, RenderError, RenderOptions};
use rand::SeedableRng;
use std::collections::VecDeque;
use std::path::Path;

/// BFS shortest path from `s` to `g` (by edge count), avoiding `banned` vertices.
fn bfs(graph: &Graph, s: VertexId, g: VertexId, banned: &[VertexId]) -> Option<Vec<VertexId>> {
    let n = graph.num_vertices();
    let mut prev = vec![u32::MAX; n];
    let mut queue = VecDeque::from([s]);
    prev[s as usize] = s;
    while let Some(u) = queue.pop_front() {
        if u == g {
            let mut p = vec![g];
            while *p.last().unwrap() != s {
                p.push(prev[*p.last().unwrap() as usize]);
            }
            p.reverse();
            return Some(p);
        }
        for &v in graph.neighbors(u) {
            if prev[v as usize] == u32::MAX && !banned.contains(&v) {
                prev[v as usize] = u;
                queue.push_back(v);
            }
        }
    }
    None
}

/// Width and height attributes of the root element.
fn svg_size(svg: &str) -> (u32, u32) {
    let attr = |name: &str| -> u32 {
        let i = svg.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        svg[i..i + svg[i..].find('"').unwrap()].parse().unwrap()
    };
    (attr("width"), attr("height"))
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    (info.width, info.height)
}

/// The paper environment with five paths: three identical shortest paths and two detours.
fn paper_plan() -> (Problem, Vec<Vec<VertexId>>) {
    let problem = ksurv::paper::environment(1, 5, 2);
    let r = problem.robots[0];
    let g = &problem.map.graph;
    let p0 = bfs(g, r.start, r.goal, &[]).unwrap();
    // Detours: ban a vertex in the middle of the previous path.
    let p1 = bfs(g, r.start, r.goal, &[p0[p0.len() / 2]]).unwrap();
    let p2 = bfs(g, r.start, r.goal, &[p0[p0.len() / 2], p1[p1.len() / 3]]).unwrap();
    (problem, vec![p0.clone(), p0.clone(), p0, p1, p2])
}

#[test]
fn grid_svg_is_well_formed_with_paths_title_and_traps() {
    let (problem, paths) = paper_plan();
    let opts = RenderOptions {
        traps_seed: Some(11),
        title: Some("Paper <env> & co".into()),
        survivability: Some(0.5),
        ..Default::default()
    };
    let svg = render_svg(&problem, Some(&paths), &opts);
    let tree = parse_svg(&svg).expect("usvg parses the SVG");
    for i in 0..paths.len() {
        assert!(
            tree.node_by_id(&format!("path-{i}")).is_some(),
            "path-{i} missing"
        );
    }
    assert!(tree.node_by_id("path-5").is_none());
    assert_eq!(svg.matches("class=\"route\"").count(), 5);
    assert!(tree.node_by_id("title").is_some());
    assert!(
        svg.contains("Paper &lt;env&gt; &amp; co — n = 5, k = 2"),
        "escaped title line"
    );
    assert!(svg.contains("= 0.5000"));
    assert!(
        svg.contains("×3"),
        "three identical paths get a count label"
    );

    // The drawn traps are exactly the sampled realisation for that seed.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let active = problem
        .traps
        .sample_realisation(&problem.map.graph, &mut rng);
    assert!(!active.is_empty(), "seed 11 samples some traps");
    assert_eq!(svg.matches("<circle id=\"trap-").count(), active.len());
    let (c, r) = active[0].disc.expect("disc traps");
    // Cell grid: 840 / 50 = 16.8, rounded down to 16 whole px per cell at the default size; cell
    // (x, y) is centred at (x + ½) · 16 from the map's corner, which is centred horizontally below
    // a 56 px title.
    let left = ((svg_size(&svg).0 as f64 - 800.0) / 2.0).floor();
    let expect = format!(
        r#"cx="{}" cy="{}" r="80""#,
        left + 16.0 * (c[0] + 0.5),
        56.0 + 16.0 * (c[1] + 0.5)
    );
    assert_eq!(r, 5.0);
    assert!(svg.contains(&expect), "first trap drawn at {expect}");

    let no_traps = render_svg(&problem, Some(&paths), &RenderOptions::default());
    assert!(!no_traps.contains("class=\"trap\""));
    assert!(!no_traps.contains("Survive"));
}

#[test]
fn png_decodes_with_the_svg_size_and_is_deterministic() {
    let (problem, paths) = paper_plan();
    let opts = RenderOptions {
        traps_seed: Some(2),
        title: Some("t".into()),
        ..Default::default()
    };
    let svg = render_svg(&problem, Some(&paths), &opts);
    assert_eq!(
        svg,
        render_svg(&problem, Some(&paths), &opts),
        "same inputs, same SVG"
    );
    let (w, h) = svg_size(&svg);
    assert!((800..=1000).contains(&w.max(h)), "long side {w}x{h}");
    let png = svg_to_png(&svg).unwrap();
    assert_eq!(png_size(&png), (w, h));
    assert_eq!(png, svg_to_png(&svg).unwrap(), "same SVG, same PNG");
    let other = render_svg(
        &problem,
        Some(&paths),
        &RenderOptions {
            traps_seed: Some(3),
            ..opts.clone()
        },
    );
    assert_ne!(svg, other, "another trap seed draws other traps");
}

#[test]
fn text_is_rendered_with_the_embedded_font() {
    // A text-only picture is not blank: the embedded font supplies the glyphs.
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="60" height="30"><text x="2" y="22" font-size="20">Ag</text></svg>"#;
    let png = svg_to_png(svg).unwrap();
    let decoder = png::Decoder::new(std::io::Cursor::new(&png));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut buf).unwrap();
    let dark = buf.chunks(4).filter(|p| p[0] < 128).count();
    assert!(dark > 20, "{dark} dark pixels");
}

#[test]
fn bad_svg_and_sizes_are_errors() {
    assert!(matches!(svg_to_png("not svg"), Err(RenderError::Svg(_))));
    let huge = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100000" height="100000"/>"#;
    assert!(matches!(svg_to_png(huge), Err(RenderError::Size { .. })));
}

fn explicit_problem() -> Problem {
    // A 6 x 4 lattice, spacing 10, y up; fixed (non-disc) traps given as vertex lists.
    let (w, h) = (6usize, 4usize);
    let vertices: Vec<_> = (0..w * h)
        .map(|i| serde_json::json!([(i % w) as f64 * 10.0, (i / w) as f64 * 10.0]))
        .collect();
    let mut edges = Vec::new();
    for i in 0..w * h {
        if i % w + 1 < w {
            edges.push(serde_json::json!([i, i + 1]));
        }
        if i / w + 1 < h {
            edges.push(serde_json::json!([i, i + w]));
        }
    }
    let json = serde_json::json!({
        "map": {"graph": {"vertices": vertices, "edges": edges}},
        "traps": {"model": "fixed", "traps": [{"vertices": [7, 8], "p": 1.0}, {"vertices": [15], "p": 1.0}, {"vertices": [3], "p": 0.0}]},
        "robots": {"count": 3, "start": 0, "goal": w * h - 1},
        "k": 1
    });
    Problem::from_json(&json, Path::new("."), "<test>").unwrap()
}

#[test]
fn explicit_graph_draws_edges_vertex_traps_and_is_y_up() {
    let problem = explicit_problem();
    let g = &problem.map.graph;
    let p0 = bfs(g, 0, 23, &[]).unwrap();
    let p1 = bfs(g, 0, 23, &[1]).unwrap();
    let paths = vec![p0.clone(), p1, p0];
    let svg = render_svg(
        &problem,
        Some(&paths),
        &RenderOptions {
            traps_seed: Some(0),
            ..Default::default()
        },
    );
    parse_svg(&svg).unwrap();
    assert!(svg.contains("id=\"edges\""));
    assert!(
        svg.contains("id=\"vertices\""),
        "small maps get vertex dots"
    );
    // p = 1 traps are always active, the p = 0 trap never: two vertex-set traps.
    assert_eq!(svg.matches("class=\"trap\"").count(), 2);
    assert!(
        !svg.contains("<circle id=\"trap-"),
        "non-disc traps are drawn as covered vertices"
    );
    assert!(svg.contains("×2"));
    // y up: the start (y = 0) is drawn below the goal (y = 30).
    let start_cy = attr_after(&svg, "class=\"start\"", "cy");
    let goal_y = attr_after(&svg, "class=\"goal\"", "y");
    assert!(
        start_cy > goal_y + 100.0,
        "start {start_cy} below goal {goal_y}"
    );
    // The legend gives Pr(P) of the paths; the trapped edge 7-8 is not on them all.
    assert!(svg.contains("robot 2 · Pr(P) = "));
}

fn attr_after(svg: &str, marker: &str, name: &str) -> f64 {
    let i = svg.find(marker).unwrap();
    let tag_start = svg[..i].rfind('<').unwrap();
    let tag = &svg[tag_start..tag_start + svg[tag_start..].find('>').unwrap()];
    let j = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
    tag[j..j + tag[j..].find('"').unwrap()].parse().unwrap()
}

#[test]
fn cell_grids_are_row_down_and_world_grids_y_up() {
    let free = vec![true; 10 * 5];
    let robots = vec![Robot { start: 0, goal: 49 }];
    let cells = Problem::new(
        build(10, 5, &free, 4, GridFrame::Cells).unwrap(),
        TrapSpec::Disc {
            radius: 1.0,
            p: 0.1,
        },
        robots.clone(),
        1,
        "t",
    )
    .unwrap();
    let world_map = build(
        10,
        5,
        &free,
        4,
        GridFrame::World {
            resolution: 0.5,
            origin: [3.0, -7.0],
        },
    )
    .unwrap();
    let world = Problem::new(
        world_map,
        TrapSpec::Disc {
            radius: 0.5,
            p: 0.1,
        },
        robots,
        1,
        "t",
    )
    .unwrap();
    // Vertex 0 is the top-left cell in both frames: drawn at the top in both.
    for p in [&cells, &world] {
        let svg = render_svg(p, None, &RenderOptions::default());
        parse_svg(&svg).unwrap();
        let start_cy = attr_after(&svg, "class=\"start\"", "cy");
        let goal_y = attr_after(&svg, "class=\"goal\"", "y");
        assert!(
            start_cy < goal_y,
            "top-left start {start_cy} above the bottom-right goal {goal_y}"
        );
        let (w, _) = svg_size(&svg);
        assert!(
            (800..=1000).contains(&w),
            "long side {w} px whatever the units"
        );
    }
    assert!(render_svg(&world, None, &RenderOptions::default()).contains("id=\"scalebar\""));
}

#[test]
fn odd_paths_do_not_panic() {
    let (problem, _) = paper_plan();
    let paths = vec![
        vec![],
        vec![0],
        vec![0, 0, 1],
        vec![0, 999_999, 1],
        vec![5, 900],
    ];
    let svg = render_svg(
        &problem,
        Some(&paths),
        &RenderOptions {
            traps_seed: Some(1),
            ..Default::default()
        },
    );
    parse_svg(&svg).unwrap();
    // The empty path draws nothing; the others are drawn.
    assert_eq!(svg.matches("class=\"route\"").count(), 4);
}

#[test]
fn movingai_map_renders_small_and_fast() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/movingai/Berlin_1_256.map");
    let map = ksurv::maps::grid::load_movingai(&file, 8).unwrap();
    let s = ksurv::maps::nearest_vertex(&map.graph, [8.0, 8.0]).unwrap();
    let g = ksurv::maps::nearest_vertex(&map.graph, [248.0, 240.0]).unwrap();
    let problem = Problem::new(
        map,
        TrapSpec::Disc {
            radius: 5.0,
            p: 0.004,
        },
        vec![Robot { start: s, goal: g }; 2],
        1,
        "x",
    )
    .unwrap();
    let p = bfs(&problem.map.graph, s, g, &[]).unwrap();
    let svg = render_svg(
        &problem,
        Some(&[p.clone(), p]),
        &RenderOptions {
            traps_seed: Some(1),
            ..Default::default()
        },
    );
    assert!(svg.len() < 400_000, "{} bytes", svg.len());
    assert!(
        !svg.contains("id=\"vertices\""),
        "no dots on a 47 540-vertex map"
    );
    let png = svg_to_png(&svg).unwrap();
    assert_eq!(png_size(&png), svg_size(&svg));
}

fn geo_problem() -> Problem {
    let geo = GeoInfo {
        lon0: 7.42,
        lat0: 43.73,
    };
    let coords = vec![[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]];
    let graph = Graph::from_edges(
        coords,
        &[(0, 1, 100.0), (1, 2, 100.0), (2, 3, 100.0), (3, 0, 100.0)],
    );
    let map = Map {
        graph,
        kind: MapKind::Geo(geo),
    };
    Problem::new(
        map,
        TrapSpec::Disc {
            radius: 30.0,
            p: 0.05,
        },
        vec![Robot { start: 0, goal: 2 }; 2],
        1,
        "geo",
    )
    .unwrap()
}

#[test]
fn geojson_has_lon_lat_linestrings_and_properties() {
    let problem = geo_problem();
    let paths = vec![vec![0, 1, 2], vec![0, 3, 2]];
    let eval = ksurv::eval::evaluate(
        &problem.traps,
        &problem.map.graph,
        &paths,
        1,
        ksurv::eval::Method::Exact,
    )
    .unwrap();
    let report = ksurv::report::Report::new(&problem, 1, &paths, &eval);
    let text = plan_geojson(&problem, &report).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["type"], "FeatureCollection");
    let features = v["features"].as_array().unwrap();
    assert_eq!(features.len(), 2);
    for (i, f) in features.iter().enumerate() {
        assert_eq!(f["geometry"]["type"], "LineString");
        let coords = f["geometry"]["coordinates"].as_array().unwrap();
        assert_eq!(coords.len(), 3);
        let lon = coords[2][0].as_f64().unwrap();
        let lat = coords[2][1].as_f64().unwrap();
        // 100 m east and north of (7.42, 43.73).
        assert!(
            (lon - 7.42124).abs() < 1e-4 && (lat - 43.7309).abs() < 1e-4,
            "{lon} {lat}"
        );
        assert_eq!(f["properties"]["robot"], i);
        assert_eq!(f["properties"]["length_m"], 200.0);
        assert_eq!(
            f["properties"]["survival"].as_f64().unwrap(),
            eval.survival[i]
        );
    }
    assert_eq!(text, plan_geojson(&problem, &report).unwrap());

    // Geographic maps are drawn y-up with a scale bar.
    let svg = render_svg(&problem, Some(&paths), &RenderOptions::default());
    parse_svg(&svg).unwrap();
    assert!(svg.contains("id=\"scalebar\"") && svg.contains("OpenStreetMap"));
}

#[test]
fn geojson_refuses_other_maps_and_bad_reports() {
    let (problem, paths) = paper_plan();
    let eval = ksurv::eval::evaluate(
        &problem.traps,
        &problem.map.graph,
        &paths,
        1,
        ksurv::eval::Method::Exact,
    )
    .unwrap();
    let report = ksurv::report::Report::new(&problem, 1, &paths, &eval);
    assert!(matches!(
        plan_geojson(&problem, &report),
        Err(RenderError::NotGeographic(_))
    ));

    let geo = geo_problem();
    let paths = vec![vec![0, 1, 2], vec![0, 3, 2]];
    let eval = ksurv::eval::evaluate(
        &geo.traps,
        &geo.map.graph,
        &paths,
        1,
        ksurv::eval::Method::Exact,
    )
    .unwrap();
    let mut report = ksurv::report::Report::new(&geo, 1, &paths, &eval);
    report.paths[1].coords.clear();
    report.paths[1].vertices.push(77);
    assert!(matches!(
        plan_geojson(&geo, &report),
        Err(RenderError::Mismatch(_))
    ));
}

#[test]
fn figure6_renders_four_panels_with_a_legend() {
    let methods = [
        ("random-tree + random", "random", false),
        ("penalty + random", "random", true),
        ("penalty + first-n", "first-n", true),
    ];
    let panels = (1..=4)
        .map(|k| Panel {
            k,
            series: methods
                .iter()
                .enumerate()
                .map(|(m, (name, group, dashed))| Series {
                    name: name.to_string(),
                    group: group.to_string(),
                    dashed: *dashed,
                    values: [
                        0.5 + 0.01 * m as f64,
                        0.6,
                        if k == 4 { f64::NAN } else { 0.7 },
                    ],
                })
                .collect(),
        })
        .collect();
    let fig = Figure6 {
        title: Some("Figure 6 test".into()),
        panels,
    };
    let svg = figure6_svg(&fig).unwrap();
    assert_eq!(svg, figure6_svg(&fig).unwrap());
    parse_svg(&svg).unwrap();
    for k in 1..=4 {
        assert!(svg.contains(&format!("k = {k}")));
    }
    for (name, _, _) in methods {
        assert_eq!(svg.matches(name).count(), 1, "{name} once, in the legend");
    }
    for phase in ksurv_render::plot::PHASES {
        assert!(svg.contains(phase));
    }
    let png = svg_to_png(&svg).unwrap();
    assert_eq!(png_size(&png), (1200, 840));
    assert!(figure6_svg(&Figure6::default())
        .unwrap()
        .contains("no data"));
}

#[test]
fn variable_disc_traps_match_the_library_realisation() {
    let json = serde_json::json!({
        "map": {"grid": ["..........", "..........", "..........", ".........."]},
        "traps": {"model": "variable-disc", "mean_radius": 2.0, "p": 0.3},
        "robots": {"count": 1, "start": [0, 0], "goal": [9, 3]},
        "k": 1
    });
    let problem = Problem::from_json(&json, Path::new("."), "<test>").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let full = problem
        .traps
        .sample_realisation(&problem.map.graph, &mut rng);
    let ours = ksurv_render::svg::sample_traps(&problem, 9);
    assert!(!full.is_empty());
    let discs = |t: &[ksurv::traps::ActiveTrap]| t.iter().map(|t| t.disc).collect::<Vec<_>>();
    assert_eq!(discs(&full), discs(&ours));
    let svg = render_svg(
        &problem,
        None,
        &RenderOptions {
            traps_seed: Some(9),
            ..Default::default()
        },
    );
    assert_eq!(svg.matches("<circle id=\"trap-").count(), full.len());
}
