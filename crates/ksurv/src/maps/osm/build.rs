//! The road graph from the collected nodes and ways: the ways kept, their vertices, the
//! densification to the spacing along great circles, and the small components dropped.

use super::*;

/// Builds the graph from collected data; see the module documentation.
///
/// Memory: each collected array is dropped as soon as the next step no longer needs it, and
/// every limit is checked before the allocation it guards (the vertices of the ways before their
/// coordinates are copied, the densified vertices before any is placed).
pub(super) fn build(
    raw: RawOsm,
    spacing: Option<f64>,
    min_component: usize,
    label: &str,
) -> Result<Map> {
    let RawOsm {
        mut nodes,
        mut refs,
        way_ends,
    } = raw;
    // In place (equal ids are merged below, so stability does not matter).
    nodes.sort_unstable_by_key(|n| n.0);
    let mut duplicate = None;
    nodes.dedup_by(|later, earlier| {
        if later.0 == earlier.0 && later.1 != earlier.1 && duplicate.is_none() {
            duplicate = Some(later.0);
        }
        later.0 == earlier.0
    });
    if let Some(id) = duplicate {
        return Err(Error::input(
            label,
            format!("node {id}"),
            "appears twice with different coordinates",
        ));
    }
    // Each reference becomes, in place, the index of its node (-1: not in the file).
    for r in refs.iter_mut() {
        let id = *r;
        *r = nodes
            .binary_search_by_key(&id, |n| n.0)
            .map_or(-1, |i| i as i64);
    }
    let mut vertex_of = vec![u32::MAX; nodes.len()];
    for &i in &refs {
        if i >= 0 {
            vertex_of[i as usize] = 0;
        }
    }
    let count = vertex_of.iter().filter(|&&v| v == 0).count();
    if count == 0 {
        let why = if way_ends.is_empty() {
            "no way is tagged highway=* (skipping area=yes, construction and proposed)"
        } else {
            "the highway ways reference no node that the file contains"
        };
        return Err(Error::input(
            label,
            "",
            format!("{why}: the map would have no vertices"),
        ));
    }
    if count > MAX_VERTICES {
        return Err(Error::input(
            label,
            "ways",
            format!("the highway ways have {count} nodes, over the limit of {MAX_VERTICES} vertices (maps::MAX_VERTICES)"),
        ));
    }
    let mut lonlat: Vec<[f64; 2]> = Vec::with_capacity(count);
    for (i, v) in vertex_of.iter_mut().enumerate() {
        if *v == 0 {
            *v = lonlat.len() as u32;
            lonlat.push(nodes[i].1);
        }
    }
    drop(nodes);
    let mut pairs: Vec<(VertexId, VertexId)> = Vec::new();
    let mut start = 0;
    for &end in &way_ends {
        for w in refs[start..end as usize].windows(2) {
            if w[0] >= 0 && w[1] >= 0 {
                let (a, b) = (vertex_of[w[0] as usize], vertex_of[w[1] as usize]);
                if a != b {
                    pairs.push((a.min(b), a.max(b)));
                }
            }
        }
        start = end as usize;
    }
    drop((refs, way_ends, vertex_of));
    pairs.sort_unstable();
    pairs.dedup();
    if min_component > 1 {
        (lonlat, pairs) = drop_fragments(lonlat, pairs, min_component);
    }

    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &lonlat {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let geo = GeoInfo {
        lon0: (lo[0] + hi[0]) / 2.0,
        lat0: (lo[1] + hi[1]) / 2.0,
    };

    let length = |ll: &[[f64; 2]], (a, b): (VertexId, VertexId)| {
        crate::maps::haversine_m(ll[a as usize], ll[b as usize])
    };
    // Pieces of an edge of length `l` (1 without spacing); saturates on absurd spacings.
    let pieces = |l: f64| spacing.map_or(1, |s| ((l / s).ceil() as u64).max(1));
    // The vertices the spacing adds, counted from the lengths before any is placed.
    let mut extra = 0u64;
    if let Some(s) = spacing {
        extra = pairs.iter().fold(0u64, |acc, &p| {
            acc.saturating_add(pieces(length(&lonlat, p)) - 1)
        });
        if extra.saturating_add(lonlat.len() as u64) > MAX_VERTICES as u64 {
            return Err(Error::input(
                label,
                "spacing",
                format!(
                    "{s} m would add {extra} vertices to the {} of the ways, over the limit of {MAX_VERTICES} (maps::MAX_VERTICES): choose a larger spacing",
                    lonlat.len()
                ),
            ));
        }
    }
    let mut edges: Vec<(VertexId, VertexId, f64)> =
        Vec::with_capacity(pairs.len() + extra as usize);
    lonlat.reserve_exact(extra as usize);
    for &(a, b) in &pairs {
        let l = length(&lonlat, (a, b));
        let m = pieces(l);
        if m == 1 {
            edges.push((a, b, l));
            continue;
        }
        let (pa, pb) = (lonlat[a as usize], lonlat[b as usize]);
        let piece = l / m as f64;
        let mut prev = a;
        for i in 1..m {
            let v = lonlat.len() as VertexId;
            lonlat.push(great_circle_point(pa, pb, i as f64 / m as f64));
            edges.push((prev, v, piece));
            prev = v;
        }
        edges.push((prev, b, piece));
    }
    drop(pairs);
    // Projected in place: `lonlat` becomes the coordinates.
    for p in lonlat.iter_mut() {
        *p = geo.project(*p);
    }
    Ok(Map {
        graph: Graph::from_edges(lonlat, &edges),
        kind: MapKind::Geo(geo),
    })
}

/// Keeps the largest component (the first one on ties) and those of at least `min_component`
/// vertices, renumbering the kept vertices in order; `pairs` are sorted `(min, max)` edges, and
/// stay so. Components by union-find: 8 bytes per vertex besides the input.
pub(super) fn drop_fragments(
    lonlat: Vec<[f64; 2]>,
    mut pairs: Vec<(VertexId, VertexId)>,
    min_component: usize,
) -> (Vec<[f64; 2]>, Vec<(VertexId, VertexId)>) {
    let n = lonlat.len();
    // Every parent is smaller than its child, so a root is its component's smallest vertex.
    let mut parent: Vec<VertexId> = (0..n as VertexId).collect();
    let find = |parent: &mut [VertexId], mut x: VertexId| {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    };
    for &(a, b) in &pairs {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
    }
    // Labels dense in order of each component's first vertex, as `Graph::components`.
    let mut comp = vec![0u32; n];
    let mut size: Vec<usize> = Vec::new();
    for v in 0..n {
        let r = find(&mut parent, v as VertexId) as usize;
        comp[v] = if r == v {
            size.push(0);
            (size.len() - 1) as u32
        } else {
            comp[r]
        };
        size[comp[v] as usize] += 1;
    }
    drop(parent);
    let largest = (0..size.len()).rev().max_by_key(|&c| size[c]).unwrap_or(0);
    let keep = |c: u32| c as usize == largest || size[c as usize] >= min_component;
    let mut new_id = vec![VertexId::MAX; n];
    let mut kept = Vec::new();
    for (v, &c) in comp.iter().enumerate() {
        if keep(c) {
            new_id[v] = kept.len() as VertexId;
            kept.push(lonlat[v]);
        }
    }
    drop(lonlat);
    pairs.retain(|&(a, _)| keep(comp[a as usize]));
    for p in pairs.iter_mut() {
        *p = (new_id[p.0 as usize], new_id[p.1 as usize]);
    }
    (kept, pairs)
}

/// The point a fraction `t` of the way from `a` to `b` along their great circle (`[lon, lat]`).
pub(super) fn great_circle_point(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    let unit = |p: [f64; 2]| {
        let (lon, lat) = (p[0].to_radians(), p[1].to_radians());
        [lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()]
    };
    let (u, v) = (unit(a), unit(b));
    let cross = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let sin_theta = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
    let theta = sin_theta.atan2(u[0] * v[0] + u[1] * v[1] + u[2] * v[2]);
    if sin_theta < 1e-12 {
        return [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    }
    let (wa, wb) = (
        ((1.0 - t) * theta).sin() / sin_theta,
        (t * theta).sin() / sin_theta,
    );
    let p = [
        wa * u[0] + wb * v[0],
        wa * u[1] + wb * v[1],
        wa * u[2] + wb * v[2],
    ];
    [
        p[1].atan2(p[0]).to_degrees(),
        p[2].atan2((p[0] * p[0] + p[1] * p[1]).sqrt()).to_degrees(),
    ]
}
