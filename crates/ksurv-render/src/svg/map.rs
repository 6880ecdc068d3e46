//! The map's layers: free cells and obstacles (grids) or edges (graphs), vertex dots, and one
//! sampled realisation of the traps.

use super::draw::{add, clamp, len, n2, num1, sub, View, D};
use super::{DOT_COLOUR, EDGE_COLOUR, OBSTACLE_COLOUR, TRAP_COLOUR};
use ksurv::graph::{Graph, VertexId};
use ksurv::maps::grid::GridInfo;
use ksurv::problem::Problem;
use ksurv::traps::{ActiveTrap, TrapModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Axis-aligned rectangles `(x0, y0, x1, y1)` (inclusive block indices) covering the blocked
/// blocks of a `bw × bh` block grid: horizontal runs, merged downwards while they repeat.
pub(super) fn merged_rects(
    bw: usize,
    bh: usize,
    blocked: impl Fn(usize, usize) -> bool,
) -> Vec<(usize, usize, usize, usize)> {
    let mut out = Vec::new();
    let mut open: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    for y in 0..bh {
        let mut next = BTreeMap::new();
        let mut x = 0;
        while x < bw {
            if !blocked(x, y) {
                x += 1;
                continue;
            }
            let x0 = x;
            while x < bw && blocked(x, y) {
                x += 1;
            }
            let run = (x0, x - 1);
            let y0 = open.remove(&run).unwrap_or(y);
            next.insert(run, y0);
        }
        for ((x0, x1), y0) in std::mem::replace(&mut open, next) {
            out.push((x0, y0, x1, y - 1));
        }
    }
    for ((x0, x1), y0) in open {
        out.push((x0, y0, x1, bh - 1));
    }
    out
}

/// World box of the cells `(x0, y0)..=(x1, y1)`.
pub(super) fn cell_box(
    g: &GridInfo,
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
) -> ([f64; 2], [f64; 2]) {
    let a = g.cell_coord(x0, y0);
    let b = g.cell_coord(x1, y1);
    let h = g.cell_size() / 2.0;
    (
        [a[0].min(b[0]) - h, a[1].min(b[1]) - h],
        [a[0].max(b[0]) + h, a[1].max(b[1]) + h],
    )
}

pub(super) fn draw_grid(out: &mut String, g: &GridInfo, view: &View) {
    // Cells smaller than a pixel are drawn in blocks of f × f cells, dark when at least half of
    // the block is blocked: the picture cannot show more, and the SVG stays small.
    let cell_px = g.cell_size() * view.scale;
    let f = if cell_px >= 1.0 {
        1
    } else {
        (1.0 / cell_px).ceil() as usize
    };
    let (bw, bh) = (g.width.div_ceil(f), g.height.div_ceil(f));
    let blocked = |bx: usize, by: usize| {
        if f == 1 {
            return !g.passable(bx, by);
        }
        let (mut b, mut all) = (0, 0);
        for y in by * f..((by + 1) * f).min(g.height) {
            for x in bx * f..((bx + 1) * f).min(g.width) {
                all += 1;
                b += usize::from(!g.passable(x, y));
            }
        }
        2 * b >= all
    };
    let mut d = D::default();
    for (x0, y0, x1, y1) in merged_rects(bw, bh, blocked) {
        let (lo, hi) = cell_box(
            g,
            x0 * f,
            y0 * f,
            ((x1 + 1) * f).min(g.width) - 1,
            ((y1 + 1) * f).min(g.height) - 1,
        );
        d.rect(view.rect(lo, hi));
    }
    if !d.0.is_empty() {
        let _ = writeln!(
            out,
            r#"<path id="obstacles" clip-path="url(#mapclip)" fill="{OBSTACLE_COLOUR}" d="{}"/>"#,
            d.0
        );
    }
}

/// Draws every edge once, as long polylines: edges are chained greedily (an Euler-style walk
/// from each vertex along unused edges), and chain points closer than 0.4 px to the previous
/// drawn point are skipped, so long roads of short OSM segments cost a few bytes per pixel.
pub(super) fn draw_edges(out: &mut String, graph: &Graph, view: &View, width: f64) {
    let n = graph.num_vertices();
    let mut offset = vec![0usize; n + 1];
    for u in 0..n {
        offset[u + 1] = offset[u] + graph.neighbors(u as VertexId).len();
    }
    let mut used = vec![false; offset[n]];
    let mut cursor = offset.clone();
    let mut d = String::new();
    let pt = |d: &mut String, p: [f64; 2]| {
        num1(d, p[0]);
        d.push(' ');
        num1(d, p[1]);
    };
    for u0 in 0..n {
        loop {
            while cursor[u0] < offset[u0 + 1] && used[cursor[u0]] {
                cursor[u0] += 1;
            }
            if cursor[u0] == offset[u0 + 1] {
                break;
            }
            let mut w = u0;
            let start = view.px(graph.coord(w as VertexId));
            d.push('M');
            pt(&mut d, start);
            d.push('L');
            let mut last = start;
            let mut pending = None;
            let mut first = true;
            loop {
                while cursor[w] < offset[w + 1] && used[cursor[w]] {
                    cursor[w] += 1;
                }
                if cursor[w] == offset[w + 1] {
                    break;
                }
                let arc = cursor[w];
                let x = graph.neighbors(w as VertexId)[arc - offset[w]] as usize;
                used[arc] = true;
                if let Ok(back) = graph
                    .neighbors(x as VertexId)
                    .binary_search(&(w as VertexId))
                {
                    used[offset[x] + back] = true;
                }
                let p = view.px(graph.coord(x as VertexId));
                if len(sub(p, last)) >= 0.4 {
                    if !first {
                        d.push(' ');
                    }
                    pt(&mut d, p);
                    first = false;
                    last = p;
                    pending = None;
                } else {
                    pending = Some(p);
                }
                w = x;
            }
            if let Some(p) = pending.filter(|_| !first) {
                d.push(' ');
                pt(&mut d, p);
            } else if first {
                // Every point of the chain fell within 0.4 px of its start: draw a dot.
                pt(&mut d, add(start, [0.1, 0.0]));
            }
        }
    }
    if !d.is_empty() {
        let _ = writeln!(
            out,
            r#"<path id="edges" fill="none" stroke="{EDGE_COLOUR}" stroke-width="{}" stroke-linecap="round" stroke-linejoin="round" d="{}"/>"#,
            n2(width),
            d
        );
    }
}

/// The vertex dots, one small circle per vertex.
pub(super) fn draw_dots(out: &mut String, graph: &Graph, view: &View, dot_r: f64) {
    let mut d = D::default();
    for &c in graph.coords() {
        d.circle(view.px(c), dot_r);
    }
    let _ = writeln!(
        out,
        r#"<path id="vertices" fill="{DOT_COLOUR}" d="{}"/>"#,
        d.0
    );
}

/// The traps in effect in the realisation drawn for `seed`: `TrapModel::sample_realisation`
/// with a ChaCha8 generator seeded by `seed`.
///
/// For the variable-disc model only centres and radii are drawn, so the covered vertices are
/// not listed (`vertices` is empty); the random draws are the same as those of
/// `sample_realisation`, which also lists them at `O(|V|)` per trap.
///
/// ```
/// let p = ksurv::paper::environment(1, 1, 1);
/// let traps = ksurv_render::svg::sample_traps(&p, 4);
/// assert!(traps.iter().all(|t| t.disc.map(|d| d.1) == Some(5.0)));
/// ```
pub fn sample_traps(problem: &Problem, seed: u64) -> Vec<ActiveTrap> {
    let graph = &problem.map.graph;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    match &problem.traps {
        TrapModel::VariableDisc(m) => {
            let mut out = Vec::new();
            let cap = ksurv::traps::disc::covering_radius(graph);
            for &c in graph.coords() {
                if rng.random::<f64>() < m.p {
                    let radius = ksurv::traps::disc::sample_radius(m, &mut rng, cap);
                    out.push(ActiveTrap {
                        disc: Some((c, radius)),
                        vertices: Vec::new(),
                    });
                }
            }
            out
        }
        model => model.sample_realisation(graph, &mut rng),
    }
}

/// The realisation drawn for `seed` (the traps of [`sample_traps`], and under soft hazards
/// their draws, as `Composite::sample_fates` makes them) and whether each robot on `paths`
/// arrives in it: a robot is lost when a trap in effect covers a vertex of its path (a disc:
/// any vertex within its radius, to 1e-9), or to a present hazard's draw.
///
/// ```
/// let p = ksurv::paper::environment(1, 2, 1);
/// let paths = p.plan(&Default::default()).unwrap().paths;
/// let (traps, arrived) = ksurv_render::svg::sample_fates(&p, &paths, 4);
/// assert_eq!(arrived.len(), 2);
/// assert!(traps.iter().all(|t| t.disc.is_some()));
/// ```
pub fn sample_fates(
    problem: &Problem,
    paths: &[Vec<VertexId>],
    seed: u64,
) -> (Vec<ActiveTrap>, Vec<bool>) {
    let graph = &problem.map.graph;
    if let Some(c) = problem.traps.composite().filter(|c| !c.field.is_empty()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        return c.sample_fates(graph, paths, &mut rng);
    }
    let active = sample_traps(problem, seed);
    let arrived = paths
        .iter()
        .map(|p| {
            !active.iter().any(|t| {
                t.disc.is_some_and(|(c, r)| {
                    p.iter().any(|&v| {
                        let q = graph.coord(v);
                        (q[0] - c[0]).hypot(q[1] - c[1]) <= r + ksurv::traps::DISC_TOLERANCE
                    })
                }) || p.iter().any(|v| t.vertices.contains(v))
            })
        })
        .collect();
    (active, arrived)
}

/// Draws one realisation's traps; returns how many, and under soft hazards (when paths are
/// drawn) which robots arrive in it.
pub(super) fn draw_traps(
    out: &mut String,
    problem: &Problem,
    paths: &[Vec<VertexId>],
    view: &View,
    seed: u64,
    dot_r: f64,
) -> (usize, Option<Vec<bool>>) {
    let (active, alive) = if paths.is_empty() {
        (sample_traps(problem, seed), None)
    } else {
        let (t, a) = sample_fates(problem, paths, seed);
        // Only soft hazards kill robots one by one; the picture marks them then.
        let soft = problem
            .traps
            .composite()
            .is_some_and(|c| !c.field.is_empty());
        (t, soft.then_some(a))
    };
    let graph = &problem.map.graph;
    let _ = writeln!(
        out,
        r#"<g id="traps" clip-path="url(#mapclip)" fill="{TRAP_COLOUR}" stroke="{TRAP_COLOUR}" stroke-width="1">"#
    );
    let nv = graph.num_vertices();
    for (i, t) in active.iter().enumerate() {
        match t.disc {
            Some((c, r)) => {
                let p = view.px(c);
                let rp = (r * view.scale).max(2.0 * dot_r).max(2.0);
                let _ = writeln!(
                    out,
                    r#"<circle id="trap-{i}" class="trap" cx="{}" cy="{}" r="{}" fill-opacity="0.17" stroke-opacity="0.6"/>"#,
                    n2(p[0]),
                    n2(p[1]),
                    n2(rp)
                );
                let s = clamp(rp * 0.15, 1.5, 4.0);
                let mut d = D::default();
                d.cmd('M', [p[0] - s, p[1] - s]);
                d.cmd('L', [p[0] + s, p[1] + s]);
                d.cmd('M', [p[0] - s, p[1] + s]);
                d.cmd('L', [p[0] + s, p[1] - s]);
                let _ = writeln!(
                    out,
                    r#"<path fill="none" stroke-opacity="0.8" d="{}"/>"#,
                    d.0
                );
            }
            None => {
                let mut d = D::default();
                for &v in t.vertices.iter().filter(|&&v| (v as usize) < nv) {
                    match problem.map.grid() {
                        Some(g) => {
                            let (x, y) = g.cell(v);
                            let (lo, hi) = cell_box(g, x, y, x, y);
                            d.rect(view.rect(lo, hi));
                        }
                        None => d.circle(view.px(graph.coord(v)), (3.0 * dot_r).max(3.0)),
                    }
                }
                let _ = writeln!(
                    out,
                    r#"<path id="trap-{i}" class="trap" fill-opacity="0.3" stroke-opacity="0.6" d="{}"/>"#,
                    d.0
                );
            }
        }
    }
    out.push_str("</g>\n");
    (active.len(), alive)
}
