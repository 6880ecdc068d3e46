//! `POST /api/scene`: what the page draws of a problem, in the map's notation (cells on cell
//! grids, world metres on ROS maps, `[lon, lat]` on OSM maps, planar coordinates on explicit
//! graphs): the free cells of a grid (a byte a cell, base64) or a graph's vertices and edges,
//! the traps and hazards with a centre, and the robots' starts and goals.

use base64::Engine;
use ksurv::maps::grid::GridFrame;
use ksurv::maps::{Map, MapKind};
use ksurv::traps::{Membership, TrapModel};
use ksurv::Problem;
use serde_json::{json, Value};

/// Most traps or hazards listed one by one; past it a model is described, not listed.
const MAX_LISTED: usize = 20_000;
/// Most vertices of fixed traps listed.
const MAX_TRAP_VERTICES: usize = 200_000;

/// A planar point (the graph's coordinates) in the map's notation.
fn notation(map: &Map, xy: [f64; 2]) -> [f64; 2] {
    match &map.kind {
        MapKind::Geo(g) => g.unproject(xy),
        _ => xy,
    }
}

/// The scene of `problem`; `inline_grid` when its map is an inline grid (the page can paint it).
pub fn scene(problem: &Problem, inline_grid: bool) -> Value {
    let map = &problem.map;
    let g = &map.graph;
    let mut out = json!({
        "n": problem.n(),
        "k": problem.k,
        "robots": problem.robots.iter().map(|r| json!({
            "start": map.vertex_notation(r.start),
            "goal": map.vertex_notation(r.goal),
        })).collect::<Vec<_>>(),
        "editable": inline_grid,
    });
    let points: Vec<[f64; 2]> = (0..g.num_vertices() as u32)
        .map(|v| map.vertex_notation(v))
        .collect();
    match &map.kind {
        MapKind::Grid(info) => {
            let free: Vec<u8> = info
                .vertex_of_cell
                .iter()
                .map(|&v| u8::from(v != u32::MAX))
                .collect();
            let mut grid = json!({
                "width": info.width,
                "height": info.height,
                "neighborhood": info.neighborhood,
                "free": base64::engine::general_purpose::STANDARD.encode(&free),
            });
            let (frame, bounds) = match info.frame {
                GridFrame::Cells => (
                    "cells",
                    [
                        -0.5,
                        -0.5,
                        info.width as f64 - 0.5,
                        info.height as f64 - 0.5,
                    ],
                ),
                GridFrame::World { resolution, origin } => {
                    grid["origin"] = json!(origin);
                    grid["resolution"] = json!(resolution);
                    (
                        "world",
                        [
                            origin[0],
                            origin[1],
                            origin[0] + resolution * info.width as f64,
                            origin[1] + resolution * info.height as f64,
                        ],
                    )
                }
            };
            out["kind"] = json!("grid");
            out["frame"] = json!(frame);
            out["bounds"] = json!(bounds);
            out["grid"] = grid;
        }
        kind => {
            let geo = matches!(kind, MapKind::Geo(_));
            let mut edges = Vec::with_capacity(2 * g.num_edges());
            for (a, b, _) in g.edges() {
                edges.push(a);
                edges.push(b);
            }
            out["kind"] = json!(if geo { "geo" } else { "graph" });
            out["frame"] = json!(if geo { "lonlat" } else { "plane" });
            out["bounds"] = json!(bounds(&points));
            out["vertices"] = json!(points);
            out["edges"] = json!(edges);
        }
    }
    let mut traps = Vec::new();
    let mut vertex_traps = Vec::new();
    let mut uniform = Vec::new();
    describe(
        problem,
        &problem.traps,
        &points,
        &mut traps,
        &mut vertex_traps,
        &mut uniform,
    );
    out["traps"] = json!(traps);
    out["vertex_traps"] = json!(vertex_traps);
    out["uniform"] = match uniform.len() {
        0 => Value::Null,
        1 => uniform.pop().unwrap_or(Value::Null),
        _ => json!(uniform),
    };
    out
}

fn bounds(points: &[[f64; 2]]) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in points {
        b[0] = b[0].min(p[0]);
        b[1] = b[1].min(p[1]);
        b[2] = b[2].max(p[0]);
        b[3] = b[3].max(p[1]);
    }
    if !b[0].is_finite() {
        return [0.0, 0.0, 1.0, 1.0];
    }
    b
}

/// Lists a model's traps with a centre, its fixed traps' vertices, and describes the models
/// that put a trap at every vertex.
fn describe(
    problem: &Problem,
    model: &TrapModel,
    points: &[[f64; 2]],
    traps: &mut Vec<Value>,
    vertex_traps: &mut Vec<Value>,
    uniform: &mut Vec<Value>,
) {
    let map = &problem.map;
    match model {
        TrapModel::Fixed(f) => match (&f.membership, &f.disc) {
            (m, Some((centres, r)))
                if matches!(m, Membership::Disc(_)) || centres.len() == points.len() =>
            {
                // A trap about every vertex (the `disc` model).
                let p = f.p.first().copied().unwrap_or(0.0);
                uniform.push(json!({"model": "disc", "radius": r, "p": p}));
            }
            (_, Some((centres, r))) if centres.len() <= MAX_LISTED => {
                for (i, &c) in centres.iter().enumerate() {
                    traps.push(json!({
                        "at": points[c as usize], "radius": r, "p": f.p[i],
                        "profile": "step", "peak": 1.0,
                    }));
                }
            }
            _ => {
                let mut buf = Vec::new();
                let mut listed = 0;
                for t in 0..f.p.len() {
                    let members = f.members_of(t, &mut buf);
                    listed += members.len();
                    if listed > MAX_TRAP_VERTICES {
                        uniform.push(json!({"model": "fixed", "traps": f.p.len(), "listed": t}));
                        break;
                    }
                    vertex_traps.push(json!({
                        "vertices": members.iter().map(|&v| points[v as usize]).collect::<Vec<_>>(),
                        "p": f.p[t],
                    }));
                }
            }
        },
        TrapModel::VariableDisc(m) => {
            uniform.push(json!({"model": "variable-disc", "mean_radius": m.mean_radius, "p": m.p}));
        }
        TrapModel::Variable(v) => {
            uniform.push(json!({"model": "variable", "traps": v.num_traps()}));
        }
        TrapModel::Composite(c) => {
            for part in &c.parts {
                describe(problem, part, points, traps, vertex_traps, uniform);
            }
            let hz = &c.field.hazards;
            let one = |h: &ksurv::traps::hazard::Hazard| (h.profile, h.p.to_bits());
            if hz.len() == points.len() && hz.windows(2).all(|w| one(&w[0]) == one(&w[1])) {
                // A hazard about every vertex (the `disc` model with a lethality profile).
                if let Some(h) = hz.first() {
                    let prof = &c.field.profiles[h.profile as usize];
                    uniform.push(json!({
                        "model": "disc", "p": h.p, "radius": prof.reach(),
                        "profile": profile_name(&prof.shape), "peak": prof.peak,
                    }));
                }
                return;
            }
            if hz.len() > MAX_LISTED {
                uniform.push(json!({"model": "hazards", "hazards": hz.len()}));
                return;
            }
            for h in hz {
                let prof = &c.field.profiles[h.profile as usize];
                traps.push(json!({
                    "at": notation(map, h.at),
                    "radius": prof.reach(),
                    "p": h.p,
                    "profile": profile_name(&prof.shape),
                    "peak": prof.peak,
                }));
            }
        }
    }
}

fn profile_name(shape: &ksurv::traps::hazard::Shape) -> &'static str {
    use ksurv::traps::hazard::Shape;
    match shape {
        Shape::Step { .. } => "step",
        Shape::Linear { .. } => "linear",
        Shape::Exponential { .. } => "exponential",
        Shape::Table { .. } => "table",
    }
}
