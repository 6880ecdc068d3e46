//! Hazard inputs (docs/FORMATS.md): every notation of the same hazards gives the same numbers,
//! a step of peak 1 is the classic disc bit for bit, zones are avoided, and every bad field
//! gets one error naming the file and the field.

use ksurv::eval::Method;
use ksurv::plan::heuristic::HeuristicOptions;
use ksurv::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-hazard-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn problem(v: &Value, base: &Path) -> Problem {
    Problem::from_json(v, base, "p.json").unwrap_or_else(|e| panic!("{e}\n{v}"))
}

fn eval_bits(p: &Problem, paths: &[Vec<u32>]) -> Vec<u64> {
    let e = p.evaluate(paths, Method::Exact).unwrap();
    e.distribution
        .iter()
        .chain(&e.survival)
        .map(|x| x.to_bits())
        .collect()
}

fn assert_close(a: &Problem, b: &Problem, paths: &[Vec<u32>], what: &str) {
    let (ea, eb) = (
        a.evaluate(paths, Method::Exact).unwrap(),
        b.evaluate(paths, Method::Exact).unwrap(),
    );
    for (x, y) in ea.distribution.iter().zip(&eb.distribution) {
        assert!(
            (x - y).abs() < 1e-12,
            "{what}: {:?} against {:?}",
            ea.distribution,
            eb.distribution
        );
    }
}

#[test]
fn a_step_of_peak_one_is_the_disc_bit_for_bit() {
    let map = json!({"movingai": root().join("data/movingai/random-32-32-10.map")});
    let robots = json!({"count": 4, "start": [1, 1], "goal": [30, 30]});
    for (radius, p, k) in [
        (2.0, 0.05, 1),
        (3.0, 0.01, 3),
        (std::f64::consts::SQRT_2, 0.2, 2),
    ] {
        let disc = problem(
            &json!({"map": map, "traps": {"model": "disc", "radius": radius, "p": p}, "robots": robots, "k": k}),
            Path::new("."),
        );
        let step = problem(
            &json!({"map": map, "traps": {"model": "disc", "p": p,
                "lethality": {"profile": "step", "radius": radius, "peak": 1}}, "robots": robots, "k": k}),
            Path::new("."),
        );
        let opts = HeuristicOptions {
            candidates: 20,
            ..Default::default()
        };
        let (a, b) = (disc.plan(&opts).unwrap(), step.plan(&opts).unwrap());
        assert_eq!(a.paths, b.paths, "radius {radius}");
        assert_eq!(
            a.evaluation.survive_k(k).to_bits(),
            b.evaluation.survive_k(k).to_bits()
        );
        assert_eq!(eval_bits(&disc, &a.paths), eval_bits(&step, &a.paths));
    }
}

/// Writes a grey PNG of `depth` bits.
fn write_png(path: &Path, w: usize, h: usize, samples: &[u16], depth: png::BitDepth) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(depth);
    let data: Vec<u8> = match depth {
        png::BitDepth::Sixteen => samples.iter().flat_map(|s| s.to_be_bytes()).collect(),
        _ => samples.iter().map(|&s| s as u8).collect(),
    };
    enc.write_header().unwrap().write_image_data(&data).unwrap();
}

/// The image forms of one risk map: (file name, maxval), written to `dir`.
fn write_forms(dir: &Path, w: usize, h: usize, grey: &[u8]) -> Vec<(String, u16, Vec<u16>)> {
    let mut out = Vec::new();
    // Plain PGM with maxval 1000, binary 8-bit and 16-bit PGM, 8-bit and 16-bit PNG.
    let s1000: Vec<u16> = grey
        .iter()
        .map(|&g| (u32::from(g) * 1000 / 255) as u16)
        .collect();
    let text: Vec<String> = s1000.iter().map(u16::to_string).collect();
    std::fs::write(
        dir.join("p2.pgm"),
        format!("P2 {w} {h} 1000\n{}\n", text.join(" ")),
    )
    .unwrap();
    out.push(("p2.pgm".to_string(), 1000, s1000));
    let mut p5 = format!("P5 {w} {h} 255\n").into_bytes();
    p5.extend_from_slice(grey);
    std::fs::write(dir.join("p5.pgm"), p5).unwrap();
    out.push((
        "p5.pgm".into(),
        255,
        grey.iter().map(|&g| u16::from(g)).collect(),
    ));
    let s16: Vec<u16> = grey
        .iter()
        .map(|&g| u16::from(g) * 257 + 3 * u16::from(g > 0))
        .collect();
    let mut p5b = format!("P5 {w} {h} 65535\n").into_bytes();
    p5b.extend(s16.iter().flat_map(|s| s.to_be_bytes()));
    std::fs::write(dir.join("p5-16.pgm"), p5b).unwrap();
    out.push(("p5-16.pgm".into(), 65535, s16.clone()));
    let s8: Vec<u16> = grey.iter().map(|&g| u16::from(g)).collect();
    write_png(&dir.join("g8.png"), w, h, &s8, png::BitDepth::Eight);
    out.push(("g8.png".into(), 255, s8));
    write_png(&dir.join("g16.png"), w, h, &s16, png::BitDepth::Sixteen);
    out.push(("g16.png".into(), 65535, s16));
    out
}

#[test]
fn a_raster_in_each_form_equals_the_explicit_list() {
    let dir = temp_dir("raster");
    let rows = ["......", "..@@..", "......", ".@...."];
    let (w, h) = (6, 4);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let grey: Vec<u8> = (0..w * h)
        .map(|_| {
            if rng.random_bool(0.4) {
                rng.random_range(1..=255)
            } else {
                0
            }
        })
        .collect();
    let lethality = json!({"profile": "linear", "radius": 1.8, "peak": 0.7});
    let robots = json!([{"start": [0, 0], "goal": [5, 3]}, {"start": [0, 0], "goal": [5, 3]},
        {"start": [0, 3], "goal": [5, 0]}]);
    let base = json!({"map": {"grid": rows}, "robots": robots, "k": 2});
    let p_max = 0.6;
    let paths: Vec<Vec<u32>> = {
        let p = problem(
            &json!({"map": {"grid": rows}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
            "robots": robots, "k": 2}),
            &dir,
        );
        p.plan(&HeuristicOptions::default()).unwrap().paths
    };
    for (name, max, samples) in write_forms(&dir, w, h, &grey) {
        for negate in [false, true] {
            let mut raster = base.clone();
            raster["traps"] = json!({"model": "raster", "image": name, "p_max": p_max,
                "lethality": lethality, "negate": negate});
            let mut hazards = Vec::new();
            for (i, &s) in samples.iter().enumerate() {
                let v = if negate { max - s } else { s };
                if v > 0 {
                    hazards.push(
                        json!({"at": [i % w, i / w], "p": p_max * f64::from(v) / f64::from(max),
                        "lethality": lethality}),
                    );
                }
            }
            let mut list = base.clone();
            list["traps"] = json!({"model": "hazards", "hazards": hazards});
            let (a, b) = (problem(&raster, &dir), problem(&list, &dir));
            assert_eq!(
                eval_bits(&a, &paths),
                eval_bits(&b, &paths),
                "{name}, negate {negate}"
            );
        }
    }
    // A ROS map: the pixel's cell centre in world metres.
    std::fs::write(dir.join("m.pgm"), b"P2 3 2 255\n254 254 254\n254 254 254\n").unwrap();
    std::fs::write(
        dir.join("m.yaml"),
        "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    std::fs::write(dir.join("r.pgm"), b"P2 3 2 10\n0 5 0\n0 0 10\n").unwrap();
    let ros = json!({"map": {"ros": "m.yaml"}, "robots": {"count": 2, "start": [-0.75, 2.75], "goal": [0.25, 2.25]}, "k": 1});
    let leth = json!({"profile": "exponential", "scale": 0.4, "radius": 1.0});
    let mut a = ros.clone();
    a["traps"] = json!({"model": "raster", "image": "r.pgm", "p_max": 0.5, "lethality": leth});
    let mut b = ros.clone();
    b["traps"] = json!({"model": "hazards", "hazards": [
        {"at": [-0.25, 2.75], "p": 0.25, "lethality": leth},
        {"at": [0.25, 2.25], "p": 0.5, "lethality": leth}]});
    let (a, b) = (problem(&a, &dir), problem(&b, &dir));
    let paths = vec![vec![0, 1, 2, 5], vec![0, 3, 4, 5]];
    assert_close(&a, &b, &paths, "ROS raster");
}

fn osm(name: &str) -> Value {
    json!({"osm": root().join("data/osm").join(name)})
}

fn bautzen() -> Value {
    osm("bautzen.osm")
}

#[test]
fn geojson_points_equal_the_explicit_list_and_zones_are_avoided() {
    let dir = temp_dir("geojson");
    let map = osm("monaco.osm.gz");
    let probe = problem(
        &json!({"map": map, "traps": {"model": "disc", "radius": 30, "p": 0.001},
            "robots": {"count": 3, "start": 0, "goal": 1}, "k": 1}),
        &dir,
    );
    let g = &probe.map.graph;
    let nv = g.num_vertices() as u32;
    // Start and goal far apart; the plan between them without zones.
    let (s, t) = (
        0u32,
        (0..nv)
            .max_by(|&a, &b| {
                let d = |v: u32| {
                    let (c, o) = (g.coord(v), g.coord(0));
                    (c[0] - o[0]).hypot(c[1] - o[1])
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap(),
    );
    let name = |v: u32| probe.map.vertex_notation(v);
    let robots = json!({"count": 3, "start": name(s), "goal": name(t)});
    let leth = json!({"profile": "exponential", "scale": 40, "radius": 150, "peak": 0.8});
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let points: Vec<[f64; 2]> = (0..4)
        .map(|_| {
            let c = name(rng.random_range(0..nv));
            [
                c[0] + rng.random_range(-5e-4..5e-4),
                c[1] + rng.random_range(-5e-4..5e-4),
            ]
        })
        .collect();
    let features: Vec<Value> = points.iter().map(|p| json!({"type": "Feature",
        "geometry": {"type": "Point", "coordinates": p}, "properties": {"p": 0.3, "lethality": leth, "name": "site"}})).collect();
    std::fs::write(
        dir.join("sites.geojson"),
        json!({"type": "FeatureCollection", "features": features}).to_string(),
    )
    .unwrap();
    let a = problem(
        &json!({"map": map, "traps": {"model": "geojson", "file": "sites.geojson"}, "robots": robots, "k": 2}),
        &dir,
    );
    let hazards: Vec<Value> = points
        .iter()
        .map(|p| json!({"at": p, "p": 0.3, "lethality": leth}))
        .collect();
    // Through text, as the layer was (the same decimal parsing, so the same bits).
    let b = json!({"map": map, "traps": {"model": "hazards", "hazards": hazards}, "robots": robots, "k": 2});
    let b = problem(&serde_json::from_str(&b.to_string()).unwrap(), &dir);
    let plan = a.plan(&HeuristicOptions::default()).unwrap();
    assert_eq!(eval_bits(&a, &plan.paths), eval_bits(&b, &plan.paths));

    // A zone across the middle of the plain plan: the plan goes around it.
    let plain = problem(
        &json!({"map": map, "traps": {"model": "disc", "radius": 20, "p": 1e-4}, "robots": robots, "k": 1}),
        &dir,
    );
    let route = plain.plan(&HeuristicOptions::default()).unwrap().paths[0].clone();
    let e = 3e-4;
    let inside_of = |mid: [f64; 2], v: u32| {
        let c = name(v);
        (c[0] - mid[0]).abs() <= e && (c[1] - mid[1]).abs() <= e
    };
    // Another route exists when a search that never enters the zone reaches the goal.
    let detour = |mid: [f64; 2]| {
        let mut seen = vec![false; nv as usize];
        let mut stack = vec![s];
        seen[s as usize] = !inside_of(mid, s);
        while let Some(v) = stack.pop() {
            for &w in g.neighbors(v) {
                if !seen[w as usize] && !inside_of(mid, w) {
                    seen[w as usize] = true;
                    stack.push(w);
                }
            }
        }
        seen[t as usize] && !inside_of(mid, s) && !inside_of(mid, t)
    };
    let mid = (1..10)
        .map(|i| name(route[route.len() * i / 10]))
        .find(|&m| detour(m))
        .expect("a stretch of the route with a way around it");
    let inside = |v: u32| inside_of(mid, v);
    let ring = json!([
        [mid[0] - e, mid[1] - e],
        [mid[0] + e, mid[1] - e],
        [mid[0] + e, mid[1] + e],
        [mid[0] - e, mid[1] + e],
        [mid[0] - e, mid[1] - e]
    ]);
    let zone = json!({"type": "FeatureCollection", "features": [{"type": "Feature",
        "geometry": {"type": "Polygon", "coordinates": [ring]}, "properties": {"p": 0.9}}]});
    std::fs::write(dir.join("zone.geojson"), zone.to_string()).unwrap();
    let zoned = problem(
        &json!({"map": map, "traps": [{"model": "disc", "radius": 20, "p": 1e-4},
        {"model": "geojson", "file": "zone.geojson"}], "robots": robots, "k": 1}),
        &dir,
    );
    assert!(
        route.iter().any(|&v| inside(v)),
        "the zone covers the plain route"
    );
    let out = zoned.plan(&HeuristicOptions::default()).unwrap();
    for p in &out.paths {
        assert!(!p.iter().any(|&v| inside(v)), "a path crosses the zone");
    }
    assert!(out.evaluation.survive_k(1) > 0.5);
}

#[test]
fn every_bad_hazard_field_is_named() {
    let dir = temp_dir("errors");
    std::fs::write(dir.join("small.pgm"), b"P2 2 2 255\n0 1 2 3\n").unwrap();
    std::fs::write(dir.join("rgb.ppm"), b"P6 3 2 255\n").unwrap();
    std::fs::write(dir.join("nop.geojson"), json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}, "properties": {}}]}).to_string()).unwrap();
    let lin = json!({"profile": "linear", "radius": 2});
    let cases: Vec<(Value, &str)> = vec![
        (
            json!({"model": "disc", "p": 0.1, "lethality": {"profile": "cone", "radius": 2}}),
            "traps.lethality.profile: unknown profile `cone`",
        ),
        (
            json!({"model": "hazards", "hazards": [{"at": [0, 0], "p": 0.1, "lethality": lin}, {"at": [1, 1], "p": 0.1, "lethality": lin},
            {"at": [1, 0], "p": 0.1, "lethality": lin}, {"at": [2, 0], "p": 0.1, "lethality": {"profile": "linear", "radius": 0}}]}),
            "traps.hazards[3].lethality.radius: must be positive",
        ),
        (
            json!({"model": "disc", "p": 0.1, "lethality": {"profile": "step", "radius": 1, "peak": 0}}),
            "traps.lethality.peak",
        ),
        (
            json!({"model": "disc", "p": 0.1, "lethality": {"profile": "step", "radius": 1, "peak": 1.5}}),
            "traps.lethality.peak",
        ),
        (
            json!({"model": "disc", "p": 0.1, "lethality": {"profile": "table", "distances": [0, 2, 1], "values": [1, 0.5, 0]}}),
            "traps.lethality.distances: must increase",
        ),
        (
            json!({"model": "disc", "p": 0.1, "lethality": {"profile": "table", "distances": [0, 1], "values": [1, 1.5]}}),
            "traps.lethality.values",
        ),
        (
            json!({"model": "disc", "p": 0.1, "lethality": {"profile": "exponential", "radius": 1}}),
            "traps.lethality.scale: missing",
        ),
        (
            json!({"model": "disc", "p": 0.1, "radius": 1, "lethality": lin}),
            "traps.radius: give `radius`",
        ),
        (
            json!({"model": "disc", "p": 1.2, "lethality": lin}),
            "traps.p",
        ),
        (
            json!({"model": "raster", "image": "small.pgm", "p_max": 0.5, "lethality": lin}),
            "traps.image: the image is 2x2 pixels, the map 3x2",
        ),
        (
            json!({"model": "raster", "image": "rgb.ppm", "p_max": 0.5, "lethality": lin}),
            "traps.image",
        ),
        (
            json!({"model": "raster", "image": "small.pgm", "p_max": 1.5, "lethality": lin}),
            "traps.p_max: 1.5 is outside [0, 1]",
        ),
        (
            json!({"model": "raster", "image": "missing.pgm", "p_max": 0.5, "lethality": lin}),
            "traps.image",
        ),
        (
            json!({"model": "geojson", "file": "nop.geojson"}),
            "traps.model: a `geojson` model needs an OSM map",
        ),
        (
            json!([{"model": "disc", "radius": 1, "p": 0.1}, {"model": "hazards", "hazards": [{"at": [0], "p": 0.1, "lethality": lin}]}]),
            "traps[1].hazards[0].at",
        ),
        (
            json!({"model": "hazards", "hazards": [{"at": [0, 0], "p": 0.1, "lethality": lin, "colour": 1}]}),
            "traps.hazards[0].colour: unknown field",
        ),
        (json!([]), "traps: a list of models must not be empty"),
    ];
    for (traps, want) in cases {
        let v = json!({"map": {"grid": ["...", "..."]}, "traps": traps, "robots": {"count": 1, "start": [0, 0], "goal": [2, 1]}, "k": 1});
        let err = Problem::from_json(&v, &dir, "p.json")
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("p.json: ") && err.contains(want),
            "{traps}: got `{err}`, want `{want}`"
        );
        assert!(!err.contains('\n'), "one line: {err}");
    }
    // On an OSM map: a polygon without `p`.
    let v = json!({"map": bautzen(), "traps": {"model": "geojson", "file": "nop.geojson"}, "robots": {"count": 1, "start": 0, "goal": 1}, "k": 1});
    let err = Problem::from_json(&v, &dir, "p.json")
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(err.contains("features[0].properties.p: missing"), "{err}");
}
