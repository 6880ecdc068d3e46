//! The paths layer: robots on identical paths grouped into classes, edges shared by several
//! paths drawn as side-by-side lanes, the start and goal markers and the `×c` counts.

use super::draw::{add, clamp, intersect, len, mul, n2, num, sub, View, D};
use super::{INK, MAX_LANES, PALETTE};
use ksurv::graph::{Graph, VertexId};
use ksurv::problem::Problem;
use std::collections::{BTreeSet, HashMap, HashSet};
use std::fmt::Write;

/// The drawn paths: classes of robots on identical paths and the lanes of shared edges.
pub(super) struct Routes<'p> {
    paths: &'p [Vec<VertexId>],
    /// The robots of each class of identical paths, in robot order.
    classes: Vec<Vec<usize>>,
    /// The robots drawn: at most [`MAX_LANES`] of each class.
    drawn: Vec<usize>,
    /// Which drawn paths use each undirected edge, in robot order.
    users: HashMap<(VertexId, VertexId), Vec<usize>>,
    /// Stroke width of a path, in pixels.
    width: f64,
    /// Distance between neighbouring lanes, in pixels.
    pub(super) stride: f64,
}

impl<'p> Routes<'p> {
    /// Groups `paths` and plans their lanes for a map whose natural spacing is `unit` pixels.
    pub(super) fn new(paths: &'p [Vec<VertexId>], unit: f64) -> Routes<'p> {
        // Robots on identical paths form a class (robot order); at most MAX_LANES of each class
        // are drawn, since further copies would only repeat lanes. This keeps the work linear
        // in n.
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
        let mut width = clamp(unit * 0.3, 2.5, 5.0);
        if m_max > 1 {
            width = width.min((1.1 * unit / (m_max as f64 * 1.2)).max(2.5));
        }
        Routes {
            paths,
            classes,
            drawn,
            users,
            width,
            stride: width * 1.2,
        }
    }

    /// The white casing under all paths, then each drawn path in its robot's colour.
    ///
    /// Each path is streamed through its lanes ([`LaneLine`]) into a [`Pen`], which drops what
    /// a round-joined stroke draws already, so that a long walk costs the picture's segments,
    /// not its steps.
    pub(super) fn draw(&self, out: &mut String, graph: &Graph, view: &View) {
        let (path_w, stride) = (self.width, self.stride);
        let mut drawn: Vec<(usize, String)> = Vec::new();
        for &i in &self.drawn {
            let p = &self.paths[i];
            let mut line = LaneLine::new(2.5 * stride + path_w);
            let mut pen = Pen::default();
            for w in p.windows(2) {
                let (a, b) = (view.px(graph.coord(w[0])), view.px(graph.coord(w[1])));
                if w[0] == w[1] || len(sub(a, b)) < 1e-9 {
                    continue;
                }
                let (lo, hi) = (w[0].min(w[1]), w[0].max(w[1]));
                let us = &self.users[&(lo, hi)];
                let m = us.len().min(MAX_LANES);
                let slot = us.binary_search(&i).unwrap_or(0) % MAX_LANES;
                let o = (slot as f64 - (m as f64 - 1.0) / 2.0) * stride;
                let dir = sub(view.px(graph.coord(hi)), view.px(graph.coord(lo)));
                let nrm = mul([-dir[1], dir[0]], 1.0 / len(dir).max(1e-12));
                line.segment((a, b, mul(nrm, o)), &mut |q| pen.to(q));
            }
            line.finish(&mut |q| pen.to(q));
            let mut d = pen.d;
            if d.0.is_empty() {
                if let Some(&v) = p.first() {
                    let c = view.px(graph.coord(v));
                    d.cmd('M', c);
                    d.0.push_str("h0.01");
                }
            }
            if !d.0.is_empty() {
                drawn.push((i, d.0));
            }
        }
        if drawn.is_empty() {
            return;
        }
        let _ = write!(
            out,
            r#"<path id="casing" fill="none" stroke="white" stroke-opacity="0.9" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round" d=""#,
            n2(path_w + 2.0),
        );
        for (_, d) in &drawn {
            out.push_str(d);
        }
        out.push_str("\"/>\n<g id=\"paths\">\n");
        for (i, d) in drawn {
            let _ = writeln!(
                out,
                r#"<path id="path-{i}" class="route" fill="none" stroke="{}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round" d="{}"/>"#,
                PALETTE[i % PALETTE.len()],
                n2(path_w),
                d
            );
        }
        out.push_str("</g>\n");
    }

    /// The `×c` labels of identical paths, beside each class's middle vertex.
    pub(super) fn draw_counts(&self, out: &mut String, graph: &Graph, view: &View) {
        let mut labels: Vec<(usize, &[VertexId], usize)> = self
            .classes
            .iter()
            .map(|g| (g[0], self.paths[g[0]].as_slice(), g.len()))
            .filter(|&(_, p, count)| count > 1 && !p.is_empty())
            .collect();
        labels.sort_unstable();
        if labels.is_empty() {
            return;
        }
        out.push_str("<g id=\"counts\">\n");
        for (_, p, count) in labels {
            let c = view.px(graph.coord(p[p.len() / 2]));
            let off = self.stride * count.min(MAX_LANES) as f64 / 2.0 + 3.0;
            let _ = writeln!(
                out,
                r#"<text class="count" x="{}" y="{}" font-size="16" fill="{INK}" stroke="white" stroke-width="4" stroke-linejoin="round" paint-order="stroke">×{count}</text>"#,
                n2(c[0] + off),
                n2(c[1] - off),
            );
        }
        out.push_str("</g>\n");
    }
}

/// Start and goal markers, one per distinct vertex: white discs marked S, black squares G.
pub(super) fn draw_markers(out: &mut String, problem: &Problem, view: &View, marker_r: f64) {
    let graph = &problem.map.graph;
    let nv = graph.num_vertices();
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
}

/// A segment of a path in pixels, from, to, and its lane offset.
type Seg = ([f64; 2], [f64; 2], [f64; 2]);

/// The polyline of one path through pixel points, each segment shifted by its lane offset;
/// consecutive shifted segments meet at their miter point (or both ends when it would be far).
#[cfg(test)]
pub(super) fn lane_polyline(segs: &[Seg], limit: f64) -> Vec<[f64; 2]> {
    let mut pts = Vec::with_capacity(segs.len() + 1);
    let mut line = LaneLine::new(limit);
    for &s in segs {
        line.segment(s, &mut |q| pts.push(q));
    }
    line.finish(&mut |q| pts.push(q));
    pts
}

/// [`lane_polyline`] one segment at a time: the points are handed on as they are known, and
/// only the previous segment is kept.
pub(super) struct LaneLine {
    limit: f64,
    prev: Option<Seg>,
}

impl LaneLine {
    pub(super) fn new(limit: f64) -> LaneLine {
        LaneLine { limit, prev: None }
    }

    /// Adds the next segment, handing on the points it fixes.
    pub(super) fn segment(&mut self, seg: Seg, emit: &mut dyn FnMut([f64; 2])) {
        let (a, b, off) = seg;
        let (a2, b2) = (add(a, off), add(b, off));
        match self.prev {
            None => emit(a2),
            Some((pa, pb, poff)) => {
                let (pa2, pb2) = (add(pa, poff), add(pb, poff));
                if len(sub(pb2, a2)) < 1e-6 {
                    emit(a2);
                } else {
                    match intersect(pa2, pb2, a2, b2) {
                        Some(x) if len(sub(x, a)) <= self.limit => emit(x),
                        _ => {
                            emit(pb2);
                            emit(a2);
                        }
                    }
                }
            }
        }
        self.prev = Some(seg);
    }

    /// Hands on the end of the last segment.
    pub(super) fn finish(&mut self, emit: &mut dyn FnMut([f64; 2])) {
        if let Some((_, b, off)) = self.prev.take() {
            emit(add(b, off));
        }
    }
}

/// A point in hundredths of a pixel, the precision the SVG is written with.
type Key = (i32, i32);

fn key(p: [f64; 2]) -> Key {
    let q = |x: f64| (x * 100.0).round().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
    (q(p[0]), q(p[1]))
}

/// Writes a polyline into path data, leaving out what a stroke with round joins and caps has
/// drawn already. Such a stroke is the union of the stroked segments (each a capsule), so a
/// point equal to the last one (at the SVG's precision, a hundredth of a pixel) and a segment
/// already drawn, in either direction (a walk that goes back and forth), add nothing: they are
/// skipped, and the next new segment starts a new subpath (`M`). The picture is the same; its
/// size is that of the distinct segments drawn.
#[derive(Default)]
pub(super) struct Pen {
    pub(super) d: D,
    last: Option<([f64; 2], Key)>,
    /// Is the pen down at `last` (has the current subpath been started)?
    down: bool,
    /// Points written since the last `M` (the first `L` is written without a space).
    run: usize,
    drawn: HashSet<(Key, Key)>,
}

impl Pen {
    pub(super) fn to(&mut self, q: [f64; 2]) {
        let k = key(q);
        let Some((p, pk)) = self.last else {
            self.last = Some((q, k));
            return;
        };
        if pk == k {
            return;
        }
        self.last = Some((q, k));
        if !self.drawn.insert((pk.min(k), pk.max(k))) {
            self.down = false;
            return;
        }
        if !self.down {
            self.d.cmd('M', p);
            self.d.0.push('L');
            self.down = true;
            self.run = 0;
        }
        if self.run == 0 {
            num(&mut self.d.0, q[0]);
            self.d.0.push(' ');
            num(&mut self.d.0, q[1]);
        } else {
            self.d.pt(q);
        }
        self.run += 1;
    }
}

/// A cross, with the robot's number, halfway along each path whose robot is lost in the
/// realisation drawn (soft hazards decide each robot's fate apart).
pub(super) fn draw_lost(
    out: &mut String,
    graph: &Graph,
    view: &View,
    paths: &[Vec<VertexId>],
    alive: &[bool],
    marker_r: f64,
) {
    out.push_str("<g id=\"lost\">\n");
    // Lost robots met so far on each route (linear in the team, not quadratic).
    let mut lost_on: HashMap<&[VertexId], usize> = HashMap::new();
    for (i, p) in paths.iter().enumerate() {
        if alive.get(i).copied().unwrap_or(true) || p.is_empty() {
            continue;
        }
        let c = view.px(graph.coord(p[p.len() / 2]));
        // Robots on one route are set apart along a row.
        let seen = lost_on.entry(p.as_slice()).or_insert(0);
        let before = *seen as f64;
        *seen += 1;
        let (x, y) = (c[0] + before * 2.8 * marker_r, c[1]);
        let s = marker_r * 0.8;
        let colour = PALETTE[i % PALETTE.len()];
        let _ = writeln!(
            out,
            r#"<g class="lost"><circle cx="{x}" cy="{y}" r="{r}" fill="white" stroke="{colour}" stroke-width="2"/><path d="M{a} {b}L{c2} {d}M{a} {d}L{c2} {b}" stroke="{INK}" stroke-width="2"/><text x="{x}" y="{ty}" font-size="{fs}" text-anchor="middle" fill="{INK}">{i}</text></g>"#,
            x = n2(x),
            y = n2(y),
            r = n2(marker_r),
            a = n2(x - s / 1.5),
            b = n2(y - s / 1.5),
            c2 = n2(x + s / 1.5),
            d = n2(y + s / 1.5),
            ty = n2(y - marker_r * 1.4),
            fs = n2(marker_r * 1.1),
        );
    }
    out.push_str("</g>\n");
}
