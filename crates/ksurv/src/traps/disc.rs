//! Disc geometry: building the uniform fixed r-disc model without quadratic work, and the
//! distances that the implicit variable-disc model needs.
//!
//! On grids the disc is a fixed set of cell offsets, applied to every free cell. On other maps a
//! uniform spatial hash with buckets of about `r` limits each query to nearby vertices.
//! Membership is `‖xy(u) − xy(c)‖ ≤ r + 1e-9` in map coordinates.

use super::{Csr, FixedTraps, ForbidScratch, VariableDisc, DISC_TOLERANCE};
use crate::graph::{Graph, VertexId};
use crate::maps::{Map, MapKind};
use rand::Rng;

/// Most vertex memberships (sum of disc sizes) the `disc` model may hold: 2^28, about 2 GiB
/// for the member and incidence lists together.
pub const MAX_DISC_MEMBERSHIPS: usize = 1 << 28;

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

/// Builds the uniform fixed r-disc model: one trap `F_c` per vertex `c`, with probability `p`.
///
/// Complexity: `O(|V| · |disc|)` on grids; `O(|V| · k)` with `k` vertices per 3×3 block of
/// buckets on other maps.
///
/// ```
/// let map = ksurv::maps::grid::from_rows(&["...".into(), "...".into()], 4, "x", "grid").unwrap();
/// let m = ksurv::traps::disc::build_disc(&map, 1.0, 0.1);
/// assert_eq!(m.members.row(0), &[0, 1, 3]);
/// ```
pub fn build_disc(map: &Map, radius: f64, p: f64) -> FixedTraps {
    let graph = &map.graph;
    let n = graph.num_vertices();
    let members = match &map.kind {
        MapKind::Grid(info) => {
            let cs = info.cell_size();
            // Offsets past the grid's extent never land on a cell: clamping keeps a huge radius
            // (1e308) from overflowing `reach` and from looping over empty offsets.
            let extent = info.width.max(info.height) as f64;
            let reach = (radius / cs).floor().min(extent) as i64 + 1;
            let mut offsets = Vec::new();
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    if ((dx * dx + dy * dy) as f64).sqrt() * cs <= radius + DISC_TOLERANCE {
                        offsets.push((dx, dy));
                    }
                }
            }
            let (w, h) = (info.width as i64, info.height as i64);
            let mut csr = Csr::default();
            let mut row = Vec::with_capacity(offsets.len());
            for c in 0..n as VertexId {
                let (x, y) = info.cell(c);
                row.clear();
                for &(dx, dy) in &offsets {
                    let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                    if xx >= 0 && yy >= 0 && xx < w && yy < h {
                        let v = info.vertex_of_cell[(yy * w + xx) as usize];
                        if v != u32::MAX {
                            row.push(v);
                        }
                    }
                }
                csr.push_row(&row);
            }
            csr
        }
        _ => {
            let hash = SpatialHash::new(graph.coords(), radius);
            let mut csr = Csr::default();
            let mut row = Vec::new();
            for c in 0..n {
                row.clear();
                let xy = graph.coord(c as VertexId);
                hash.for_each_within(graph.coords(), xy, radius + DISC_TOLERANCE, |v| row.push(v));
                row.sort_unstable();
                csr.push_row(&row);
            }
            csr
        }
    };
    if n == 0 {
        return FixedTraps::new(Vec::new(), 0);
    }
    // Disc membership is symmetric, so the incidence index is the member index itself.
    FixedTraps {
        p: vec![p; n],
        log_q: vec![(-p).ln_1p(); n],
        incidence: members.clone(),
        members,
        disc: Some(((0..n as VertexId).collect(), radius)),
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
/// Complexity: `O(|V| · |P|)`.
pub fn min_radii(graph: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Vec<u32> {
    let n = graph.num_vertices();
    let coords = graph.coords();
    let mut pts: Vec<VertexId> = path.to_vec();
    pts.sort_unstable();
    pts.dedup();
    scratch.dist2.clear();
    scratch.dist2.resize(n, f64::INFINITY);
    for &u in &pts {
        let a = coords[u as usize];
        for (d, b) in scratch.dist2.iter_mut().zip(coords) {
            let e = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
            if e < *d {
                *d = e;
            }
        }
    }
    scratch
        .dist2
        .iter()
        .map(|&d2| (d2.sqrt() - DISC_TOLERANCE).ceil().max(0.0) as u32)
        .collect()
}

/// Samples a geometric radius with mean `mean_radius`.
pub fn sample_radius<R: Rng>(m: &VariableDisc, rng: &mut R) -> f64 {
    let q = m.q();
    if q >= 1.0 {
        return 0.0;
    }
    let u: f64 = 1.0 - rng.random::<f64>();
    (u.ln() / (1.0 - q).ln()).floor().min(1e9)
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
