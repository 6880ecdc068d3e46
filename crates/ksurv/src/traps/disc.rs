//! Disc geometry: building the uniform fixed r-disc model without quadratic work, and the
//! distances that the implicit variable-disc model needs.
//!
//! On grids the disc is a fixed set of cell offsets, applied to every free cell. On other maps a
//! uniform spatial hash with buckets of about `r` limits each query to nearby vertices. Small
//! models are materialised as lists; big ones stay implicit ([`ImplicitDisc`]) and compute the
//! discs a plan touches on demand.
//! Membership is `‖xy(u) − xy(c)‖ ≤ r + 1e-9` in map coordinates.

use super::{Csr, FixedTraps, ForbidScratch, Membership, VariableDisc, DISC_TOLERANCE};
use crate::graph::{Graph, VertexId};
use crate::maps::{Map, MapKind};
use rand::Rng;

/// An estimate of the total number of memberships `Σ_c |F_c|` of the r-disc model, without
/// building it: exact per-offset count on grids (an upper bound), a sample of 64 centres on
/// other maps.
pub fn membership_estimate(map: &Map, radius: f64) -> f64 {
    let n = map.graph.num_vertices();
    if n == 0 {
        return 0.0;
    }
    match &map.kind {
        MapKind::Grid(info) => {
            let r = (radius / info.cell_size()).min((info.width + info.height) as f64);
            let area = (std::f64::consts::PI * (r + 1.0).powi(2)).min(n as f64);
            area * n as f64
        }
        _ => {
            let hash = SpatialHash::new(map.graph.coords(), radius.min(1e12));
            let step = (n / 64).max(1);
            let (mut total, mut samples) = (0usize, 0usize);
            for c in (0..n).step_by(step) {
                let mut count = 0usize;
                hash.for_each_within(
                    map.graph.coords(),
                    map.graph.coord(c as VertexId),
                    radius + DISC_TOLERANCE,
                    |_| count += 1,
                );
                total += count;
                samples += 1;
            }
            total as f64 / samples as f64 * n as f64
        }
    }
}

/// Most vertices one disc of the `disc` model may hold, on average over the map: 2^16 (a radius
/// of about 144 cells on an open grid). Planning reads whole discs per path vertex, so this bounds
/// the work per vertex; the memberships in all are not bounded, since big maps keep the discs
/// implicit. Every disc is at most the whole map, and a path's forbidden set at most `|V|` ids.
pub const MAX_DISC_SIZE: usize = 1 << 16;

/// Discs are kept as explicit lists (fastest to read) up to this many memberships in all,
/// 2^24 (128 MiB for the member and incidence lists), and implicit ([`ImplicitDisc`]) past it.
pub const EXPLICIT_DISC_MEMBERSHIPS: usize = 1 << 24;

/// Builds the uniform fixed r-disc model: one trap `F_c` per vertex `c`, with probability `p`;
/// explicit up to [`EXPLICIT_DISC_MEMBERSHIPS`] memberships, implicit past it.
///
/// Complexity (explicit): `O(|V| · |disc|)` on grids; `O(|V| · k)` with `k` vertices per 3×3
/// block of buckets on other maps. Implicit: `O(|V|)`.
///
/// ```
/// let map = ksurv::maps::grid::from_rows(&["...".into(), "...".into()], 4, "x", "grid").unwrap();
/// let m = ksurv::traps::disc::build_disc(&map, 1.0, 0.1);
/// assert_eq!(m.members_of(0, &mut vec![]), &[0, 1, 3]);
/// ```
pub fn build_disc(map: &Map, radius: f64, p: f64) -> FixedTraps {
    let explicit = membership_estimate(map, radius) <= EXPLICIT_DISC_MEMBERSHIPS as f64;
    build_disc_as(map, radius, p, explicit)
}

/// [`build_disc`] with the representation chosen: explicit lists or the implicit disc.
pub fn build_disc_as(map: &Map, radius: f64, p: f64, explicit: bool) -> FixedTraps {
    let n = map.graph.num_vertices();
    if n == 0 {
        return FixedTraps {
            p: Vec::new(),
            log_q: Vec::new(),
            membership: Membership::Explicit {
                members: Csr::default(),
                incidence: Csr::default(),
            },
            disc: None,
        };
    }
    let disc = ImplicitDisc::new(map, radius);
    let membership = if explicit {
        // Disc membership is symmetric, so the incidence index is the member index itself.
        let rows = disc.to_csr(n);
        Membership::Explicit {
            incidence: rows.clone(),
            members: rows,
        }
    } else {
        Membership::Disc(disc)
    };
    FixedTraps {
        p: vec![p; n],
        log_q: vec![(-p).ln_1p(); n],
        membership,
        disc: Some(((0..n as VertexId).collect(), radius)),
    }
}

/// The r-disc about every vertex, computed on demand.
#[derive(Debug, Clone)]
pub enum ImplicitDisc {
    /// On grids: a fixed set of cell offsets.
    Grid(GridDisc),
    /// On other maps: radius queries to a spatial hash.
    Graph {
        /// Vertex coordinates.
        coords: Vec<[f64; 2]>,
        /// Buckets of about the radius.
        hash: SpatialHash,
        /// The radius (without tolerance).
        radius: f64,
    },
}

/// The grid form of [`ImplicitDisc`].
#[derive(Debug, Clone)]
pub struct GridDisc {
    /// Cell offsets `(dx, dy)` within the radius, by `dy` then `dx` (so rows come out sorted).
    offsets: Vec<(i32, i32)>,
    /// The same as row-major cell index steps.
    linear: Vec<i64>,
    /// Largest `|dx|` or `|dy|` of an offset.
    reach: i64,
    width: usize,
    height: usize,
    vertex_of_cell: Vec<VertexId>,
    cell_of_vertex: Vec<u32>,
    /// For a step `(sx, sy)` ∈ {−1, 0, 1}², at index `3(sy + 1) + sx + 1`: the offsets of the
    /// disc about the new cell that the disc about the old cell lacks (the disc's front).
    fronts: Vec<Vec<(i32, i32)>>,
}

impl GridDisc {
    fn push_cells(&self, x: i64, y: i64, offsets: &[(i32, i32)], out: &mut Vec<u32>) {
        let (w, h) = (self.width as i64, self.height as i64);
        for &(dx, dy) in offsets {
            let (xx, yy) = (x + dx as i64, y + dy as i64);
            if xx >= 0 && yy >= 0 && xx < w && yy < h {
                let v = self.vertex_of_cell[(yy * w + xx) as usize];
                if v != u32::MAX {
                    out.push(v);
                }
            }
        }
    }

    fn xy(&self, v: VertexId) -> (i64, i64) {
        let c = self.cell_of_vertex[v as usize] as usize;
        ((c % self.width) as i64, (c / self.width) as i64)
    }

    fn row_into(&self, c: VertexId, out: &mut Vec<u32>) {
        out.clear();
        let (x, y) = self.xy(c);
        let r = self.reach;
        if x >= r && y >= r && x + r < self.width as i64 && y + r < self.height as i64 {
            let cell = self.cell_of_vertex[c as usize] as i64;
            for &d in &self.linear {
                let v = self.vertex_of_cell[(cell + d) as usize];
                if v != u32::MAX {
                    out.push(v);
                }
            }
        } else {
            self.push_cells(x, y, &self.offsets, out);
        }
    }

    /// Per-vertex charge of traps `p` by row prefix sums (see [`FixedTraps::vertex_charge`]).
    fn charge(&self, p: &[f64], weight: impl Fn(f64) -> f64) -> Vec<f64> {
        let (w, h) = (self.width, self.height);
        // The disc's rows: (dy, largest dx), dx running over -hx..=hx.
        let mut spans: Vec<(i64, i64)> = Vec::new();
        for &(dx, dy) in &self.offsets {
            match spans.last_mut() {
                Some((y, hx)) if *y == dy as i64 => *hx = (*hx).max(dx as i64),
                _ => spans.push((dy as i64, dx as i64)),
            }
        }
        // Sum over the disc about each vertex of a per-cell value, given its row prefix sums.
        let disc_sum = |pre: &[f64], v: usize| -> f64 {
            let (x, y) = self.xy(v as VertexId);
            let mut s = 0.0;
            for &(dy, hx) in &spans {
                let yy = y + dy;
                if yy < 0 || yy >= h as i64 {
                    continue;
                }
                let row = &pre[yy as usize * (w + 1)..(yy as usize + 1) * (w + 1)];
                let (lo, hi) = (
                    (x - hx).max(0) as usize,
                    ((x + hx).min(w as i64 - 1) + 1) as usize,
                );
                s += row[hi] - row[lo];
            }
            s
        };
        let prefix = |value: &dyn Fn(VertexId) -> f64| -> Vec<f64> {
            let mut pre = vec![0.0; h * (w + 1)];
            for y in 0..h {
                for x in 0..w {
                    let v = self.vertex_of_cell[y * w + x];
                    let a = if v == u32::MAX { 0.0 } else { value(v) };
                    pre[y * (w + 1) + x + 1] = pre[y * (w + 1) + x] + a;
                }
            }
            pre
        };
        let n = self.cell_of_vertex.len();
        // Disc sizes are small integers, summed exactly.
        let ones = prefix(&|_| 1.0);
        let size: Vec<f64> = (0..n).map(|v| disc_sum(&ones, v)).collect();
        let spread = prefix(&|v| weight(p[v as usize]) / size[v as usize]);
        (0..n).map(|v| disc_sum(&spread, v).max(0.0)).collect()
    }
}

impl ImplicitDisc {
    /// The discs of `radius` on `map` (membership `‖xy(u) − xy(c)‖ ≤ r + 1e-9`).
    ///
    /// Complexity: `O(|V|)` (copies of the map's cell index or coordinates).
    pub fn new(map: &Map, radius: f64) -> ImplicitDisc {
        let graph = &map.graph;
        match &map.kind {
            MapKind::Grid(info) => {
                let cs = info.cell_size();
                // Offsets past the grid's extent never land on a cell: clamping keeps a huge
                // radius (1e308) from overflowing `reach` and from looping over empty offsets.
                let extent = info.width.max(info.height) as f64;
                let reach = (radius / cs).floor().min(extent) as i64 + 1;
                let mut offsets = Vec::new();
                for dy in -reach..=reach {
                    for dx in -reach..=reach {
                        if ((dx * dx + dy * dy) as f64).sqrt() * cs <= radius + DISC_TOLERANCE {
                            offsets.push((dx as i32, dy as i32));
                        }
                    }
                }
                let w = info.width as i64;
                let set: std::collections::HashSet<(i32, i32)> = offsets.iter().copied().collect();
                let mut fronts = Vec::with_capacity(9);
                for sy in -1..=1 {
                    for sx in -1..=1 {
                        // An offset `o` of the new cell is new unless `o + step` is an offset
                        // of the old one.
                        fronts.push(
                            offsets
                                .iter()
                                .copied()
                                .filter(|&(dx, dy)| !set.contains(&(dx + sx, dy + sy)))
                                .collect(),
                        );
                    }
                }
                ImplicitDisc::Grid(GridDisc {
                    linear: offsets
                        .iter()
                        .map(|&(dx, dy)| dy as i64 * w + dx as i64)
                        .collect(),
                    reach: offsets
                        .iter()
                        .map(|&(dx, dy)| (dx.abs().max(dy.abs())) as i64)
                        .max()
                        .unwrap_or(0),
                    offsets,
                    width: info.width,
                    height: info.height,
                    vertex_of_cell: info.vertex_of_cell.clone(),
                    cell_of_vertex: info.cell_of_vertex.clone(),
                    fronts,
                })
            }
            _ => ImplicitDisc::Graph {
                coords: graph.coords().to_vec(),
                hash: SpatialHash::new(graph.coords(), radius),
                radius,
            },
        }
    }

    /// The vertices of the disc about `c` (equally: the discs containing `c`), sorted, into
    /// `out` (cleared first).
    pub fn row_into(&self, c: VertexId, out: &mut Vec<u32>) {
        match self {
            ImplicitDisc::Grid(g) => g.row_into(c, out),
            ImplicitDisc::Graph {
                coords,
                hash,
                radius,
            } => {
                out.clear();
                let xy = coords[c as usize];
                hash.for_each_within(coords, xy, radius + DISC_TOLERANCE, |v| out.push(v));
                out.sort_unstable();
            }
        }
    }

    /// Calls `f` with lists whose union is the union of the discs about `path`'s vertices (the
    /// path's Minkowski sum with the disc). On grids, a step to a neighbouring cell yields only
    /// the disc's front, so a path costs `O(|disc| + |P| · r)`.
    pub fn path_rows(&self, path: &[VertexId], buf: &mut Vec<u32>, mut f: impl FnMut(&[u32])) {
        let mut prev: Option<VertexId> = None;
        for &v in path {
            match (self, prev) {
                (_, Some(u)) if u == v => continue,
                (ImplicitDisc::Grid(g), Some(u)) => {
                    let ((x0, y0), (x, y)) = (g.xy(u), g.xy(v));
                    let (sx, sy) = (x - x0, y - y0);
                    if sx.abs() <= 1 && sy.abs() <= 1 {
                        buf.clear();
                        g.push_cells(x, y, &g.fronts[(3 * (sy + 1) + sx + 1) as usize], buf);
                    } else {
                        g.row_into(v, buf);
                    }
                }
                _ => self.row_into(v, buf),
            }
            f(buf);
            prev = Some(v);
        }
    }

    /// Every row, as lists (`O(Σ_c |F_c|)`).
    pub fn to_csr(&self, n: usize) -> Csr {
        let mut csr = Csr::default();
        let mut row = Vec::new();
        for c in 0..n as VertexId {
            self.row_into(c, &mut row);
            csr.push_row(&row);
        }
        csr
    }

    /// The per-vertex charge on grids by prefix sums, `None` on other maps.
    pub fn grid_charge(&self, p: &[f64], weight: impl Fn(f64) -> f64) -> Option<Vec<f64>> {
        match self {
            ImplicitDisc::Grid(g) => Some(g.charge(p, weight)),
            ImplicitDisc::Graph { .. } => None,
        }
    }
}

/// A uniform bucket grid over points, for radius queries.
#[derive(Debug, Clone)]
pub struct SpatialHash {
    min: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    buckets: Csr,
}

impl SpatialHash {
    /// Buckets `points` with a cell size of about `cell` (enlarged so that there are at most
    /// about `4·len` buckets).
    ///
    /// ```
    /// let pts = vec![[0.0, 0.0], [1.0, 0.0], [5.0, 5.0]];
    /// let h = ksurv::traps::disc::SpatialHash::new(&pts, 1.0);
    /// let mut found = vec![];
    /// h.for_each_within(&pts, [0.0, 0.0], 1.0, |v| found.push(v));
    /// found.sort();
    /// assert_eq!(found, vec![0, 1]);
    /// ```
    pub fn new(points: &[[f64; 2]], cell: f64) -> SpatialHash {
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for p in points {
            for a in 0..2 {
                min[a] = min[a].min(p[a]);
                max[a] = max[a].max(p[a]);
            }
        }
        if points.is_empty() {
            min = [0.0; 2];
            max = [0.0; 2];
        }
        let span = (max[0] - min[0]).max(max[1] - min[1]).max(1e-9);
        let limit = (4 * points.len().max(1)) as f64;
        let mut cell = cell.max(span / 4096.0).max(1e-9);
        while ((max[0] - min[0]) / cell + 1.0) * ((max[1] - min[1]) / cell + 1.0) > limit {
            cell *= 2.0;
        }
        let nx = ((max[0] - min[0]) / cell) as usize + 1;
        let ny = ((max[1] - min[1]) / cell) as usize + 1;
        let mut rows = vec![Vec::new(); nx * ny];
        for (i, p) in points.iter().enumerate() {
            let (bx, by) = (
                ((p[0] - min[0]) / cell) as usize,
                ((p[1] - min[1]) / cell) as usize,
            );
            rows[by.min(ny - 1) * nx + bx.min(nx - 1)].push(i as u32);
        }
        SpatialHash {
            min,
            cell,
            nx,
            ny,
            buckets: Csr::from_rows(rows),
        }
    }

    /// Calls `f` for every point within distance `r` of `xy`.
    pub fn for_each_within(
        &self,
        points: &[[f64; 2]],
        xy: [f64; 2],
        r: f64,
        mut f: impl FnMut(u32),
    ) {
        let lo = |v: f64, m: f64| (((v - r - m) / self.cell).floor().max(0.0)) as usize;
        let hi = |v: f64, m: f64, n: usize| {
            ((((v + r - m) / self.cell).floor()).max(-1.0) as i64).min(n as i64 - 1)
        };
        let (x0, y0) = (lo(xy[0], self.min[0]), lo(xy[1], self.min[1]));
        let (x1, y1) = (
            hi(xy[0], self.min[0], self.nx),
            hi(xy[1], self.min[1], self.ny),
        );
        let r2 = r * r;
        for by in y0 as i64..=y1 {
            for bx in x0 as i64..=x1 {
                for &i in self.buckets.row(by as usize * self.nx + bx as usize) {
                    let p = points[i as usize];
                    let d2 = (p[0] - xy[0]).powi(2) + (p[1] - xy[1]).powi(2);
                    if d2 <= r2 {
                        f(i);
                    }
                }
            }
        }
    }

    /// The nearest point to `xy` (smallest id on ties), searching rings of buckets outward.
    pub fn nearest(&self, points: &[[f64; 2]], xy: [f64; 2]) -> Option<u32> {
        if points.is_empty() {
            return None;
        }
        let mut best: Option<(f64, u32)> = None;
        let max_ring = self.nx.max(self.ny) as i64;
        let cx = ((xy[0] - self.min[0]) / self.cell).floor() as i64;
        let cy = ((xy[1] - self.min[1]) / self.cell).floor() as i64;
        for ring in 0..=max_ring + cx.abs().max(cy.abs()) {
            for by in cy - ring..=cy + ring {
                for bx in cx - ring..=cx + ring {
                    if (by - cy).abs() != ring && (bx - cx).abs() != ring {
                        continue;
                    }
                    if bx < 0 || by < 0 || bx >= self.nx as i64 || by >= self.ny as i64 {
                        continue;
                    }
                    for &i in self.buckets.row(by as usize * self.nx + bx as usize) {
                        let p = points[i as usize];
                        let d = (p[0] - xy[0]).powi(2) + (p[1] - xy[1]).powi(2);
                        if best.is_none_or(|(bd, bi)| d < bd || (d == bd && i < bi)) {
                            best = Some((d, i));
                        }
                    }
                }
            }
            // Any point in a ring further out is at least `ring · cell` away.
            if let Some((bd, _)) = best {
                let clear = ring as f64 * self.cell;
                if clear * clear >= bd {
                    break;
                }
            }
        }
        best.map(|b| b.1)
    }
}

/// For every vertex `c`, the smallest integer radius `j ≥ 0` with `dist(P, c) ≤ j + 1e-9`.
///
/// Complexity: `O(|V| · log |P|)` for most layouts (a k-d tree of the path's vertices; the
/// distances are those of a scan of every path vertex, bit for bit).
pub fn min_radii(graph: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Vec<u32> {
    let coords = graph.coords();
    let mut pts: Vec<VertexId> = path.to_vec();
    pts.sort_unstable();
    pts.dedup();
    let tree = super::nearest::KdTree::new(pts.iter().map(|&u| coords[u as usize]).collect());
    scratch.dist2.clear();
    let mut hint = None;
    scratch.dist2.extend(coords.iter().map(|&b| {
        let (d2, at) = tree.nearest2_near(b, hint);
        hint = Some(at);
        d2
    }));
    scratch
        .dist2
        .iter()
        .map(|&d2| (d2.sqrt() - DISC_TOLERANCE).ceil().max(0.0) as u32)
        .collect()
}

/// Samples a geometric radius with mean `mean_radius`, capped at `cap` (a radius that already
/// covers every vertex, so that the cap changes no realisation).
pub fn sample_radius<R: Rng + ?Sized>(m: &VariableDisc, rng: &mut R, cap: f64) -> f64 {
    let q = m.q();
    if q >= 1.0 {
        return 0.0;
    }
    let u: f64 = 1.0 - rng.random::<f64>();
    // ln(1 − q) by ln_1p: past a mean radius of about 2^53, 1 − q rounds to 1.
    (u.ln() / (-q).ln_1p()).floor().min(cap)
}

/// A radius past which a disc about any vertex covers every vertex: the diagonal of the
/// vertices' bounding box, plus one.
pub fn covering_radius(graph: &Graph) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for c in graph.coords() {
        for a in 0..2 {
            lo[a] = lo[a].min(c[a]);
            hi[a] = hi[a].max(c[a]);
        }
    }
    if graph.num_vertices() == 0 {
        return 1.0;
    }
    (hi[0] - lo[0]).hypot(hi[1] - lo[1]).ceil() + 1.0
}

/// Vertices within `radius` of `xy` by a linear scan (for occasional use).
pub fn disc_members_scan(graph: &Graph, xy: [f64; 2], radius: f64) -> Vec<VertexId> {
    let r = radius + DISC_TOLERANCE;
    (0..graph.num_vertices() as VertexId)
        .filter(|&v| {
            let c = graph.coord(v);
            ((c[0] - xy[0]).powi(2) + (c[1] - xy[1]).powi(2)).sqrt() <= r
        })
        .collect()
}
