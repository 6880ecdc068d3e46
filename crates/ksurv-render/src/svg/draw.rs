//! Pixel geometry and SVG text: the [`View`] from map coordinates to pixels, the picture's
//! bounds and natural spacing, vector helpers, and numbers printed short and deterministic.

use ksurv::problem::Problem;
use std::fmt::Write;

/// Map coordinates to pixels.
pub(super) struct View {
    pub(super) min: [f64; 2],
    pub(super) max: [f64; 2],
    pub(super) scale: f64,
    pub(super) origin: [f64; 2],
    pub(super) flip: bool,
}

impl View {
    pub(super) fn px(&self, p: [f64; 2]) -> [f64; 2] {
        let x = self.origin[0] + (p[0] - self.min[0]) * self.scale;
        let y = if self.flip {
            self.origin[1] + (self.max[1] - p[1]) * self.scale
        } else {
            self.origin[1] + (p[1] - self.min[1]) * self.scale
        };
        [x, y]
    }

    pub(super) fn width(&self) -> f64 {
        (self.max[0] - self.min[0]) * self.scale
    }

    pub(super) fn height(&self) -> f64 {
        (self.max[1] - self.min[1]) * self.scale
    }

    /// The pixel rectangle `[x, y, w, h]` of a world-coordinate box.
    pub(super) fn rect(&self, lo: [f64; 2], hi: [f64; 2]) -> [f64; 4] {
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
pub(super) fn num(out: &mut String, x: f64) {
    num_prec(out, x, 2);
}

/// Appends `x` with at most one decimal (for the many points of graph edges).
pub(super) fn num1(out: &mut String, x: f64) {
    num_prec(out, x, 1);
}

pub(super) fn num_prec(out: &mut String, x: f64, decimals: usize) {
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

pub(super) fn n2(x: f64) -> String {
    let mut s = String::new();
    num(&mut s, x);
    s
}

/// Escapes text for XML content and attribute values.
pub(super) fn esc(s: &str) -> String {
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
pub(super) struct D(pub(super) String);

impl D {
    pub(super) fn cmd(&mut self, c: char, p: [f64; 2]) {
        self.0.push(c);
        num(&mut self.0, p[0]);
        self.0.push(' ');
        num(&mut self.0, p[1]);
    }
    pub(super) fn pt(&mut self, p: [f64; 2]) {
        self.0.push(' ');
        num(&mut self.0, p[0]);
        self.0.push(' ');
        num(&mut self.0, p[1]);
    }
    pub(super) fn rect(&mut self, r: [f64; 4]) {
        self.cmd('M', [r[0], r[1]]);
        self.0.push('h');
        num(&mut self.0, r[2]);
        self.0.push('v');
        num(&mut self.0, r[3]);
        self.0.push('h');
        num(&mut self.0, -r[2]);
        self.0.push('z');
    }
    pub(super) fn circle(&mut self, c: [f64; 2], r: f64) {
        self.cmd('M', [c[0] - r, c[1]]);
        let _ = write!(
            self.0,
            "a{0} {0} 0 1 0 {1} 0a{0} {0} 0 1 0 -{1} 0",
            n2(r),
            n2(2.0 * r)
        );
    }
}

pub(super) fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        lo
    } else {
        x.max(lo).min(hi)
    }
}

/// World bounding box of what is drawn: the grid's cells, or the graph's vertices with a margin.
pub(super) fn bounds(problem: &Problem) -> ([f64; 2], [f64; 2]) {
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
pub(super) fn unit_px(problem: &Problem, view: &View) -> f64 {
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

pub(super) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

pub(super) fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

pub(super) fn mul(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}

pub(super) fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

pub(super) fn len(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// Where the lines `p1 → p2` and `p3 → p4` cross, unless they are (nearly) parallel.
pub(super) fn intersect(
    p1: [f64; 2],
    p2: [f64; 2],
    p3: [f64; 2],
    p4: [f64; 2],
) -> Option<[f64; 2]> {
    let (d1, d2) = (sub(p2, p1), sub(p4, p3));
    let den = cross(d1, d2);
    if den.abs() < 1e-6 * len(d1) * len(d2) {
        return None;
    }
    let t = cross(sub(p3, p1), d2) / den;
    Some(add(p1, mul(d1, t)))
}
