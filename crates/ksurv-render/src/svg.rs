//! Drawing a problem and its paths as SVG, in the spirit of the paper's Figures 2, 3 and 5.
//!
//! Layers, bottom to top: the map (grids: free cells light, obstacles dark, merged into
//! rectangles; graphs: edges in grey), vertex dots when the map is small enough for them to read,
//! the traps of one sampled realisation (translucent discs, or the covered vertices for non-disc
//! traps), the paths (each robot in its own colour; paths sharing an edge run side by side in
//! offset lanes, and identical paths get a `×c` count), start and goal markers, a title line with
//! `n`, `k` and `Survive_k`, and a legend.
//!
//! The picture is scaled so that its long side is about [`RenderOptions::size`] pixels whatever
//! the map's units (cells, metres, kilometres of roads); line widths and dot sizes follow the
//! map's own spacing (cell size, median edge length). Grid cells are row-down like an image;
//! world and geographic coordinates are y-up and are flipped so that north is up.
//!
//! Output is deterministic: numbers are printed with two decimals, and nothing depends on hash
//! order.

use ksurv::graph::{Graph, VertexId};
use ksurv::maps::grid::{GridFrame, GridInfo};
use ksurv::maps::MapKind;
use ksurv::problem::{Problem, TrapSpec};
use ksurv::traps::{ActiveTrap, ForbidScratch, TrapModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write;

/// Path colours: a qualitative palette (Tableau 10, with its red moved last and darkened so
/// that it is not confused with the red traps).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#17becf", "#8c564b", "#e377c2", "#bcbd22",
    "#7f7f7f", "#393b79",
];

/// Colour of trap discs and covered vertices.
pub const TRAP_COLOUR: &str = "#d62728";

/// Most lanes drawn side by side on one edge; further paths share lanes.
pub const MAX_LANES: usize = 8;

/// Vertex dots are drawn on maps with at most this many vertices (like the paper's 50 × 50
/// environment), unless [`RenderOptions::vertex_dots`] says otherwise.
pub const MAX_DOTTED_VERTICES: usize = 3000;

/// Most robots listed in the legend; larger plans get no legend.
pub const MAX_LEGEND_ROBOTS: usize = 24;

const FREE_COLOUR: &str = "#f3f2ec";
const OBSTACLE_COLOUR: &str = "#3b3b3b";
const EDGE_COLOUR: &str = "#a8a8a8";
const DOT_COLOUR: &str = "#b9b9b9";
const INK: &str = "#1a1a1a";
const MARGIN: f64 = 14.0;
const TITLE_HEIGHT: f64 = 56.0;
const LEGEND_ROW: f64 = 20.0;
const MIN_WIDTH: f64 = 560.0;

/// How to draw a problem.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Seed of the trap realisation to draw (ChaCha8); `None` draws no traps.
    pub traps_seed: Option<u64>,
    /// Title text, shown before `n = …, k = …` on the title line.
    pub title: Option<String>,
    /// `Survive_k` of the paths, shown on the title line when given.
    pub survivability: Option<f64>,
    /// The `k` of the title line; `None` takes the problem's `k`.
    pub k: Option<usize>,
    /// Target length of the map's long side, in pixels (default 840; with the title and legend the
    /// picture is then about 850–1000 pixels on its long side).
    pub size: f64,
    /// Draw a dot at every vertex; `None` (default) draws them on maps with at most
    /// [`MAX_DOTTED_VERTICES`] vertices whose spacing is at least 5 pixels.
    pub vertex_dots: Option<bool>,
    /// Draw the legend (robot colours, `Pr(P)` and length of each path) under the map, when
    /// there are paths and at most [`MAX_LEGEND_ROBOTS`] of them (default `true`).
    pub legend: bool,
    /// Is the map's y axis up? `None` (default): cell grids are row-down (y grows downwards like
    /// an image), every other map (world-metre grids, explicit graphs, OSM) is y-up.
    pub y_up: Option<bool>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            traps_seed: None,
            title: None,
            survivability: None,
            k: None,
            size: 840.0,
            vertex_dots: None,
            legend: true,
            y_up: None,
        }
    }
}

impl RenderOptions {
    /// Default options that show a report's `k` and `Survive_k` on the title line.
    ///
    /// ```
    /// let p = ksurv::paper::environment(1, 1, 1);
    /// let paths = vec![vec![p.robots[0].start]];
    /// let eval = ksurv::eval::Evaluation { distribution: vec![0.25, 0.75], survival: vec![0.75], confidence_interval: None, evaluator: ksurv::eval::Evaluator::SubsetTransform };
    /// let report = ksurv::report::Report::new(&p, 1, &paths, &eval);
    /// let opts = ksurv_render::RenderOptions::for_report(&report);
    /// assert_eq!((opts.k, opts.survivability), (Some(1), Some(0.75)));
    /// ```
    pub fn for_report(report: &ksurv::report::Report) -> RenderOptions {
        RenderOptions {
            k: Some(report.k),
            survivability: Some(report.survivability),
            ..Default::default()
        }
    }
}

/// Map coordinates to pixels.
struct View {
    min: [f64; 2],
    max: [f64; 2],
    scale: f64,
    origin: [f64; 2],
    flip: bool,
}

impl View {
    fn px(&self, p: [f64; 2]) -> [f64; 2] {
        let x = self.origin[0] + (p[0] - self.min[0]) * self.scale;
        let y = if self.flip {
            self.origin[1] + (self.max[1] - p[1]) * self.scale
        } else {
            self.origin[1] + (p[1] - self.min[1]) * self.scale
        };
        [x, y]
    }

    fn width(&self) -> f64 {
        (self.max[0] - self.min[0]) * self.scale
    }

    fn height(&self) -> f64 {
        (self.max[1] - self.min[1]) * self.scale
    }

    /// The pixel rectangle `[x, y, w, h]` of a world-coordinate box.
    fn rect(&self, lo: [f64; 2], hi: [f64; 2]) -> [f64; 4] {
        let a = self.px(lo);
        let b = self.px(hi);
        [
            a[0].min(b[0]),
            a[1].min(b[1]),
            (a[0] - b[0]).abs(),
            (a[1] - b[1]).abs(),
        ]
    }
}

/// Appends `x` with at most two decimals and no trailing zeros.
fn num(out: &mut String, x: f64) {
    num_prec(out, x, 2);
}

/// Appends `x` with at most one decimal (for the many points of graph edges).
fn num1(out: &mut String, x: f64) {
    num_prec(out, x, 1);
}

fn num_prec(out: &mut String, x: f64, decimals: usize) {
    let x = if x.is_finite() { x } else { 0.0 };
    let start = out.len();
    let _ = write!(out, "{x:.decimals$}");
    while out.ends_with('0') {
        out.pop();
    }
    if out.ends_with('.') {
        out.pop();
    }
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

fn n2(x: f64) -> String {
    let mut s = String::new();
    num(&mut s, x);
    s
}

/// Escapes text for XML content and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// Path data builder.
#[derive(Default)]
struct D(String);

impl D {
    fn cmd(&mut self, c: char, p: [f64; 2]) {
        self.0.push(c);
        num(&mut self.0, p[0]);
        self.0.push(' ');
        num(&mut self.0, p[1]);
    }
    fn pt(&mut self, p: [f64; 2]) {
        self.0.push(' ');
        num(&mut self.0, p[0]);
        self.0.push(' ');
        num(&mut self.0, p[1]);
    }
    fn rect(&mut self, r: [f64; 4]) {
        self.cmd('M', [r[0], r[1]]);
        self.0.push('h');
        num(&mut self.0, r[2]);
        self.0.push('v');
        num(&mut self.0, r[3]);
        self.0.push('h');
        num(&mut self.0, -r[2]);
        self.0.push('z');
    }
    fn circle(&mut self, c: [f64; 2], r: f64) {
        self.cmd('M', [c[0] - r, c[1]]);
        let _ = write!(
            self.0,
            "a{0} {0} 0 1 0 {1} 0a{0} {0} 0 1 0 -{1} 0",
            n2(r),
            n2(2.0 * r)
        );
    }
}

fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        lo
    } else {
        x.max(lo).min(hi)
    }
}

/// World bounding box of what is drawn: the grid's cells, or the graph's vertices with a margin.
fn bounds(problem: &Problem) -> ([f64; 2], [f64; 2]) {
    if let Some(g) = problem.map.grid() {
        if g.width > 0 && g.height > 0 {
            // Crop to the free cells (plus a margin) when they fill little of the grid, as on
            // ROS maps that are mostly unknown space; otherwise show the whole grid.
            let (mut x0, mut y0, mut x1, mut y1) = (0, 0, g.width - 1, g.height - 1);
            if !g.cell_of_vertex.is_empty() {
                let (mut lx, mut ly, mut hx, mut hy) = (usize::MAX, usize::MAX, 0, 0);
                for &c in &g.cell_of_vertex {
                    let (x, y) = (c as usize % g.width, c as usize / g.width);
                    (lx, ly, hx, hy) = (lx.min(x), ly.min(y), hx.max(x), hy.max(y));
                }
                let used = ((hx - lx + 1) * (hy - ly + 1)) as f64;
                if used < 0.6 * (g.width * g.height) as f64 {
                    let m = 3;
                    (x0, y0) = (lx.saturating_sub(m), ly.saturating_sub(m));
                    (x1, y1) = ((hx + m).min(g.width - 1), (hy + m).min(g.height - 1));
                }
            }
            let a = g.cell_coord(x0, y0);
            let b = g.cell_coord(x1, y1);
            let h = g.cell_size() / 2.0;
            return (
                [a[0].min(b[0]) - h, a[1].min(b[1]) - h],
                [a[0].max(b[0]) + h, a[1].max(b[1]) + h],
            );
        }
    }
    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    for c in problem.map.graph.coords() {
        for a in 0..2 {
            if c[a].is_finite() {
                min[a] = min[a].min(c[a]);
                max[a] = max[a].max(c[a]);
            }
        }
    }
    if !(min[0] <= max[0] && min[1] <= max[1]) {
        return ([0.0, 0.0], [1.0, 1.0]);
    }
    let span = (max[0] - min[0]).max(max[1] - min[1]);
    let pad = if span > 0.0 { 0.04 * span } else { 1.0 };
    ([min[0] - pad, min[1] - pad], [max[0] + pad, max[1] + pad])
}

/// Pixel length of the map's natural spacing: the cell size on grids, the median edge length
/// on graphs.
fn unit_px(problem: &Problem, view: &View) -> f64 {
    if let Some(g) = problem.map.grid() {
        return g.cell_size() * view.scale;
    }
    let graph = &problem.map.graph;
    let mut lens: Vec<f64> = graph
        .edges()
        .map(|(u, v, _)| {
            let (a, b) = (graph.coord(u), graph.coord(v));
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
        })
        .filter(|l| l.is_finite() && *l > 0.0)
        .collect();
    if lens.is_empty() {
        let span = view.width().max(view.height());
        return span / (graph.num_vertices().max(1) as f64).sqrt();
    }
    let mid = lens.len() / 2;
    let (_, m, _) = lens.select_nth_unstable_by(mid, f64::total_cmp);
    *m * view.scale
}

/// Axis-aligned rectangles `(x0, y0, x1, y1)` (inclusive block indices) covering the blocked
/// blocks of a `bw × bh` block grid: horizontal runs, merged downwards while they repeat.
fn merged_rects(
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
fn cell_box(g: &GridInfo, x0: usize, y0: usize, x1: usize, y1: usize) -> ([f64; 2], [f64; 2]) {
    let a = g.cell_coord(x0, y0);
    let b = g.cell_coord(x1, y1);
    let h = g.cell_size() / 2.0;
    (
        [a[0].min(b[0]) - h, a[1].min(b[1]) - h],
        [a[0].max(b[0]) + h, a[1].max(b[1]) + h],
    )
}

fn draw_grid(out: &mut String, g: &GridInfo, view: &View) {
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
fn draw_edges(out: &mut String, graph: &Graph, view: &View, width: f64) {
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
            for &c in graph.coords() {
                if rng.random::<f64>() < m.p {
                    let radius = ksurv::traps::disc::sample_radius(m, &mut rng);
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

fn draw_traps(out: &mut String, problem: &Problem, view: &View, seed: u64, dot_r: f64) -> usize {
    let graph = &problem.map.graph;
    let active = sample_traps(problem, seed);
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
    active.len()
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}
fn mul(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn len(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// Where the lines `p1 → p2` and `p3 → p4` cross, unless they are (nearly) parallel.
fn intersect(p1: [f64; 2], p2: [f64; 2], p3: [f64; 2], p4: [f64; 2]) -> Option<[f64; 2]> {
    let (d1, d2) = (sub(p2, p1), sub(p4, p3));
    let den = cross(d1, d2);
    if den.abs() < 1e-6 * len(d1) * len(d2) {
        return None;
    }
    let t = cross(sub(p3, p1), d2) / den;
    Some(add(p1, mul(d1, t)))
}

/// The polyline of one path through pixel points, each segment shifted by its lane offset;
/// consecutive shifted segments meet at their miter point (or both ends when it would be far).
fn lane_polyline(segs: &[([f64; 2], [f64; 2], [f64; 2])], limit: f64) -> Vec<[f64; 2]> {
    let mut pts = Vec::with_capacity(segs.len() + 1);
    for (j, &(a, b, off)) in segs.iter().enumerate() {
        let (a2, b2) = (add(a, off), add(b, off));
        if j == 0 {
            pts.push(a2);
            continue;
        }
        let (pa, pb, poff) = segs[j - 1];
        let (pa2, pb2) = (add(pa, poff), add(pb, poff));
        if len(sub(pb2, a2)) < 1e-6 {
            pts.push(a2);
        } else {
            match intersect(pa2, pb2, a2, b2) {
                Some(x) if len(sub(x, a)) <= limit => pts.push(x),
                _ => {
                    pts.push(pb2);
                    pts.push(a2);
                }
            }
        }
        if j == segs.len() - 1 {
            pts.push(b2);
        }
    }
    if segs.len() == 1 {
        let (_, b, off) = segs[0];
        pts.push(add(b, off));
    }
    pts
}

/// `Pr(P)` of each path, when it is cheap to compute (fixed and variable traps, or a small
/// variable-disc instance).
fn path_survival(problem: &Problem, paths: &[Vec<VertexId>]) -> Option<Vec<f64>> {
    let nv = problem.map.graph.num_vertices();
    if let TrapModel::VariableDisc(_) = problem.traps {
        let work: usize = paths.iter().map(|p| p.len().saturating_mul(nv)).sum();
        if work > 20_000_000 {
            return None;
        }
    }
    let mut scratch = ForbidScratch::default();
    Some(
        paths
            .iter()
            .map(|p| {
                let f = problem.traps.forbid(&problem.map.graph, p, &mut scratch);
                problem.traps.survival(&f)
            })
            .collect(),
    )
}

/// The legend line of each path: robot, `Pr(P)` when cheap to compute, length.
fn legend_texts(problem: &Problem, paths: &[Vec<VertexId>]) -> Vec<String> {
    let surv = path_survival(problem, paths);
    paths
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut text = format!("robot {i}");
            if let Some(s) = &surv {
                let _ = write!(text, " · Pr(P) = {}", fmt_prob(s[i]));
            }
            if let Some(l) = problem.map.graph.walk_length(p) {
                let _ = write!(text, " · length {}", n2(l));
            }
            text
        })
        .collect()
}

fn describe_map(problem: &Problem) -> String {
    let graph = &problem.map.graph;
    let (nv, ne) = (graph.num_vertices(), graph.num_edges());
    match &problem.map.kind {
        MapKind::Grid(g) => {
            let frame = match g.frame {
                GridFrame::Cells => String::new(),
                GridFrame::World { resolution, .. } => format!(", {} m cells", resolution),
            };
            format!(
                "{}×{} grid, {nv} free cells, {}-connected{frame}",
                g.width, g.height, g.neighborhood
            )
        }
        MapKind::Explicit => format!("graph, {nv} vertices, {ne} edges"),
        MapKind::Geo(_) => format!("OpenStreetMap roads, {nv} vertices, {ne} edges"),
    }
}

fn describe_traps(spec: &TrapSpec) -> String {
    match spec {
        TrapSpec::Disc { radius, p } => format!("fixed {radius}-disc traps, p = {p}"),
        TrapSpec::VariableDisc { mean_radius, p } => {
            format!("variable disc traps, mean radius {mean_radius}, p = {p}")
        }
        TrapSpec::Fixed(t) => format!("{} fixed traps", t.len()),
        TrapSpec::Variable(t) => format!("{} variable traps", t.len()),
    }
}

fn fmt_prob(p: f64) -> String {
    if p > 0.0 && p < 0.001 {
        format!("{p:.2e}")
    } else if (0.9995..1.0).contains(&p) {
        format!("{p:.6}")
    } else {
        format!("{p:.4}")
    }
}

/// A "nice" scale-bar length (1, 2 or 5 × 10^j map units) about `target_px` pixels long.
fn nice_length(scale: f64, target_px: f64) -> f64 {
    let raw = target_px / scale;
    let e = 10f64.powf(raw.log10().floor());
    [10.0, 5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * e)
        .find(|&l| l <= raw)
        .unwrap_or(e)
}

/// Draws `problem` with optional `paths` (one per robot, vertex ids) as a standalone SVG
/// document.
///
/// Vertex ids outside the graph are skipped; nothing here fails or panics on odd input. The
/// SVG has `width`/`height` in pixels, uses the font family [`crate::png::FONT_FAMILY`], and
/// gives each path an element `<path id="path-i" class="route">`, each drawn trap an element
/// of class `trap`.
///
/// Complexity: `O(|V| + |E| + Σ|P_i|)` plus the trap sampling (`O(#traps)`).
///
/// ```
/// use ksurv_render::{render_svg, RenderOptions};
/// let problem = ksurv::paper::environment(1, 2, 1);
/// let opts = RenderOptions { traps_seed: Some(3), title: Some("demo".into()), ..Default::default() };
/// let svg = render_svg(&problem, None, &opts);
/// assert!(svg.starts_with("<svg") && svg.contains("demo"));
/// ```
pub fn render_svg(
    problem: &Problem,
    paths: Option<&[Vec<VertexId>]>,
    opts: &RenderOptions,
) -> String {
    let graph = &problem.map.graph;
    let nv = graph.num_vertices();
    let (min, max) = bounds(problem);
    let span = (max[0] - min[0]).max(max[1] - min[1]);
    let size = clamp(opts.size, 50.0, 20_000.0);
    let mut scale = if span > 0.0 && span.is_finite() {
        size / span
    } else {
        1.0
    };
    // Grids with large cells get a whole number of pixels per cell: crisp cell edges, shorter
    // numbers.
    if let Some(g) = problem.map.grid() {
        let cell_px = scale * g.cell_size();
        if cell_px >= 8.0 {
            scale = cell_px.floor() / g.cell_size();
        }
    }
    let flip = opts.y_up.unwrap_or(!matches!(
        problem.map.grid().map(|g| g.frame),
        Some(GridFrame::Cells)
    ));
    let mut view = View {
        min,
        max,
        scale,
        origin: [0.0, TITLE_HEIGHT],
        flip,
    };
    let canvas_w = (view.width() + 2.0 * MARGIN).max(MIN_WIDTH).ceil();
    view.origin[0] = ((canvas_w - view.width()) / 2.0).floor();

    // Paths, with invalid vertex ids dropped.
    let paths: Vec<Vec<VertexId>> = paths
        .unwrap_or(&[])
        .iter()
        .map(|p| p.iter().copied().filter(|&v| (v as usize) < nv).collect())
        .collect();
    let show_legend = opts.legend && !paths.is_empty() && paths.len() <= MAX_LEGEND_ROBOTS;
    let texts = if show_legend {
        legend_texts(problem, &paths)
    } else {
        Vec::new()
    };
    // DejaVu Sans at 12 px averages about 6.3 px per character in these lines.
    let item_w =
        28.0 + 6.3 * texts.iter().map(|t| t.chars().count()).max().unwrap_or(0) as f64 + 18.0;
    let per_row = (((canvas_w - 2.0 * MARGIN) / item_w).floor() as usize).max(1);
    let legend_h = if show_legend {
        paths.len().div_ceil(per_row) as f64 * LEGEND_ROW + 8.0
    } else {
        0.0
    };
    // Maps in metres get a scale bar under the map.
    let metric = matches!(problem.map.kind, MapKind::Geo(_))
        || matches!(
            problem.map.grid().map(|g| g.frame),
            Some(GridFrame::World { .. })
        );
    let bar_h = if metric { 22.0 } else { 0.0 };
    let canvas_h = (TITLE_HEIGHT + view.height() + bar_h + MARGIN + legend_h).ceil();

    let unit = unit_px(problem, &view);
    let dot_r = clamp(unit * 0.1, 0.6, 2.5);
    let edge_w = clamp(unit * 0.06, 0.5, 1.5);
    let marker_r = clamp(unit * 0.55, 8.0, 12.0);

    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{font}">"#,
        w = canvas_w,
        h = canvas_h,
        font = crate::png::FONT_FAMILY
    );
    let map_rect = [view.origin[0], view.origin[1], view.width(), view.height()];
    let _ = writeln!(
        out,
        r#"<defs><clipPath id="mapclip"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
        n2(map_rect[0]),
        n2(map_rect[1]),
        n2(map_rect[2]),
        n2(map_rect[3])
    );
    let _ = writeln!(
        out,
        r#"<rect width="{canvas_w}" height="{canvas_h}" fill="white"/>"#
    );
    let _ = writeln!(
        out,
        r##"<rect id="map" x="{}" y="{}" width="{}" height="{}" fill="{}" stroke="#8a8a8a" stroke-width="1"/>"##,
        n2(map_rect[0]),
        n2(map_rect[1]),
        n2(map_rect[2]),
        n2(map_rect[3]),
        if problem.map.grid().is_some() {
            FREE_COLOUR
        } else {
            "#fbfbf8"
        }
    );

    match problem.map.grid() {
        Some(g) => draw_grid(&mut out, g, &view),
        None => draw_edges(&mut out, graph, &view, edge_w),
    }
    if opts
        .vertex_dots
        .unwrap_or(nv <= MAX_DOTTED_VERTICES && unit >= 5.0)
    {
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
    let traps_drawn = opts
        .traps_seed
        .map(|s| draw_traps(&mut out, problem, &view, s, dot_r));

    // Robots on identical paths form a class (robot order); at most MAX_LANES of each class are
    // drawn, since further copies would only repeat lanes. This keeps the work linear in n.
    let mut class_of: HashMap<&[VertexId], usize> = HashMap::new();
    let mut classes: Vec<Vec<usize>> = Vec::new();
    for (i, p) in paths.iter().enumerate() {
        let c = *class_of.entry(p.as_slice()).or_insert_with(|| {
            classes.push(Vec::new());
            classes.len() - 1
        });
        classes[c].push(i);
    }
    let mut drawn: Vec<usize> = classes
        .iter()
        .flat_map(|g| g.iter().copied().take(MAX_LANES))
        .collect();
    drawn.sort_unstable();

    // Lanes: which drawn paths use each undirected edge (in increasing robot order).
    let mut users: HashMap<(VertexId, VertexId), Vec<usize>> = HashMap::new();
    for &i in &drawn {
        let mut edges: Vec<(VertexId, VertexId)> = paths[i]
            .windows(2)
            .filter(|w| w[0] != w[1])
            .map(|w| (w[0].min(w[1]), w[0].max(w[1])))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        for e in edges {
            users.entry(e).or_default().push(i);
        }
    }
    let m_max = users
        .values()
        .map(Vec::len)
        .max()
        .unwrap_or(1)
        .min(MAX_LANES);
    let mut path_w = clamp(unit * 0.3, 2.5, 5.0);
    if m_max > 1 {
        path_w = path_w.min((1.1 * unit / (m_max as f64 * 1.2)).max(2.5));
    }
    let stride = path_w * 1.2;

    let mut routes = String::new();
    let mut casing = D::default();
    for &i in &drawn {
        let p = &paths[i];
        let mut segs = Vec::new();
        for w in p.windows(2) {
            let (a, b) = (view.px(graph.coord(w[0])), view.px(graph.coord(w[1])));
            if w[0] == w[1] || len(sub(a, b)) < 1e-9 {
                continue;
            }
            let (lo, hi) = (w[0].min(w[1]), w[0].max(w[1]));
            let us = &users[&(lo, hi)];
            let m = us.len().min(MAX_LANES);
            let slot = us.binary_search(&i).unwrap_or(0) % MAX_LANES;
            let o = (slot as f64 - (m as f64 - 1.0) / 2.0) * stride;
            let dir = sub(view.px(graph.coord(hi)), view.px(graph.coord(lo)));
            let nrm = mul([-dir[1], dir[0]], 1.0 / len(dir).max(1e-12));
            segs.push((a, b, mul(nrm, o)));
        }
        let mut d = D::default();
        if segs.is_empty() {
            if let Some(&v) = p.first() {
                let c = view.px(graph.coord(v));
                d.cmd('M', c);
                d.0.push_str("h0.01");
            }
        } else {
            let pts = lane_polyline(&segs, 2.5 * stride + path_w);
            d.cmd('M', pts[0]);
            d.0.push('L');
            for (j, &q) in pts[1..].iter().enumerate() {
                if j == 0 {
                    num(&mut d.0, q[0]);
                    d.0.push(' ');
                    num(&mut d.0, q[1]);
                } else {
                    d.pt(q);
                }
            }
        }
        if d.0.is_empty() {
            continue;
        }
        casing.0.push_str(&d.0);
        let _ = writeln!(
            routes,
            r#"<path id="path-{i}" class="route" fill="none" stroke="{}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round" d="{}"/>"#,
            PALETTE[i % PALETTE.len()],
            n2(path_w),
            d.0
        );
    }
    if !routes.is_empty() {
        let _ = writeln!(
            out,
            r#"<path id="casing" fill="none" stroke="white" stroke-opacity="0.9" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round" d="{}"/>"#,
            n2(path_w + 2.0),
            casing.0
        );
        let _ = writeln!(out, "<g id=\"paths\">\n{routes}</g>");
    }

    // Start and goal markers, one per distinct vertex.
    let starts: BTreeSet<VertexId> = problem
        .robots
        .iter()
        .map(|r| r.start)
        .filter(|&v| (v as usize) < nv)
        .collect();
    let goals: BTreeSet<VertexId> = problem
        .robots
        .iter()
        .map(|r| r.goal)
        .filter(|&v| (v as usize) < nv)
        .collect();
    let fs = n2(marker_r * 1.15);
    out.push_str("<g id=\"markers\">\n");
    for &s in &starts {
        let c = view.px(graph.coord(s));
        let _ = writeln!(
            out,
            r#"<circle class="start" cx="{x}" cy="{y}" r="{r}" fill="white" stroke="{INK}" stroke-width="2"/><text x="{x}" y="{y}" font-size="{fs}" text-anchor="middle" dominant-baseline="central" fill="{INK}">S</text>"#,
            x = n2(c[0]),
            y = n2(c[1]),
            r = n2(marker_r)
        );
    }
    for &g in &goals {
        let c = view.px(graph.coord(g));
        let _ = writeln!(
            out,
            r#"<rect class="goal" x="{}" y="{}" width="{s}" height="{s}" fill="{INK}" stroke="white" stroke-width="1.5"/><text x="{x}" y="{y}" font-size="{fs}" text-anchor="middle" dominant-baseline="central" fill="white">G</text>"#,
            n2(c[0] - marker_r),
            n2(c[1] - marker_r),
            s = n2(2.0 * marker_r),
            x = n2(c[0]),
            y = n2(c[1])
        );
    }
    out.push_str("</g>\n");

    // "×c" labels on identical paths.
    let mut labels: Vec<(usize, &[VertexId], usize)> = classes
        .iter()
        .map(|g| (g[0], paths[g[0]].as_slice(), g.len()))
        .filter(|&(_, p, count)| count > 1 && !p.is_empty())
        .collect();
    labels.sort_unstable();
    if !labels.is_empty() {
        out.push_str("<g id=\"counts\">\n");
        for (_, p, count) in labels {
            let c = view.px(graph.coord(p[p.len() / 2]));
            let off = stride * count.min(MAX_LANES) as f64 / 2.0 + 3.0;
            let _ = writeln!(
                out,
                r#"<text class="count" x="{}" y="{}" font-size="16" fill="{INK}" stroke="white" stroke-width="4" stroke-linejoin="round" paint-order="stroke">×{count}</text>"#,
                n2(c[0] + off),
                n2(c[1] - off),
            );
        }
        out.push_str("</g>\n");
    }

    // Title: "<title> — n = …, k = …, Survive_k = …", then a line describing map and traps.
    let k = opts.k.unwrap_or(problem.k);
    let mut line = String::new();
    if let Some(t) = &opts.title {
        let _ = write!(line, "{} — ", esc(t));
    }
    let _ = write!(line, "n = {}, k = {k}", problem.n());
    if let Some(s) = opts.survivability {
        let _ = write!(
            line,
            r#", Survive<tspan baseline-shift="sub" font-size="12">{k}</tspan> = {}"#,
            fmt_prob(s)
        );
    }
    let _ = writeln!(
        out,
        r#"<text id="title" x="{MARGIN}" y="24" font-size="17" fill="{INK}">{line}</text>"#
    );
    let mut info = format!(
        "{}; {}",
        describe_map(problem),
        describe_traps(&problem.trap_spec)
    );
    if let (Some(seed), Some(count)) = (opts.traps_seed, traps_drawn) {
        let _ = write!(
            info,
            "; one realisation (seed {seed}): {count} trap{}",
            if count == 1 { "" } else { "s" }
        );
    }
    let _ = writeln!(
        out,
        r##"<text id="info" x="{MARGIN}" y="44" font-size="12" fill="#555555">{}</text>"##,
        esc(&info)
    );

    // Scale bar under the right end of the map.
    if metric {
        let l = nice_length(scale, 120.0);
        let lp = l * scale;
        let (x, y) = (
            map_rect[0] + map_rect[2] - lp,
            map_rect[1] + map_rect[3] + 8.0,
        );
        let label = if l >= 1000.0 {
            format!("{} km", l / 1000.0)
        } else {
            format!("{l} m")
        };
        let _ = writeln!(
            out,
            r#"<g id="scalebar"><path d="M{} {}v5h{}v-5" fill="none" stroke="{INK}" stroke-width="1.5"/><text x="{}" y="{}" font-size="11" text-anchor="end" dominant-baseline="central" fill="{INK}">{label}</text></g>"#,
            n2(x),
            n2(y),
            n2(lp),
            n2(x - 6.0),
            n2(y + 4.0)
        );
    }

    if show_legend {
        out.push_str("<g id=\"legend\" font-size=\"12\">\n");
        let y0 = TITLE_HEIGHT + view.height() + bar_h + MARGIN;
        for i in 0..paths.len() {
            let (col, row) = (i % per_row, i / per_row);
            let x = MARGIN + col as f64 * item_w;
            let y = y0 + row as f64 * LEGEND_ROW + 10.0;
            let text = &texts[i];
            let _ = writeln!(
                out,
                r#"<path d="M{} {}h22" stroke="{}" stroke-width="4" stroke-linecap="round"/><text x="{}" y="{}" dominant-baseline="central" fill="{INK}">{}</text>"#,
                n2(x),
                n2(y),
                PALETTE[i % PALETTE.len()],
                n2(x + 28.0),
                n2(y),
                esc(text)
            );
        }
        out.push_str("</g>\n");
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_trimmed() {
        assert_eq!(n2(1.0), "1");
        assert_eq!(n2(1.5), "1.5");
        assert_eq!(n2(-0.001), "0");
        assert_eq!(n2(2.345678), "2.35");
        assert_eq!(n2(f64::NAN), "0");
    }

    #[test]
    fn rects_merge_runs_and_rows() {
        // Two identical runs in rows 0 and 1 merge; row 2 has a different run.
        let b = [
            [true, true, false],
            [true, true, false],
            [false, true, true],
        ];
        let r = merged_rects(3, 3, |x, y| b[y][x]);
        assert_eq!(r, vec![(0, 0, 1, 1), (1, 2, 2, 2)]);
    }

    #[test]
    fn lanes_meet_at_miters() {
        // An L-shaped path offset by 1 to the left of both segments meets at (1, -1)... here the
        // offsets are given directly: first segment up by 1, second segment right by 1.
        let segs = [
            ([0.0, 0.0], [10.0, 0.0], [0.0, -1.0]),
            ([10.0, 0.0], [10.0, 10.0], [1.0, 0.0]),
        ];
        let pts = lane_polyline(&segs, 5.0);
        assert_eq!(pts, vec![[0.0, -1.0], [11.0, -1.0], [11.0, 10.0]]);
    }

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(1.0, 120.0), 100.0);
        assert_eq!(nice_length(0.1, 120.0), 1000.0);
        assert_eq!(nice_length(0.05, 120.0), 2000.0);
    }
}
