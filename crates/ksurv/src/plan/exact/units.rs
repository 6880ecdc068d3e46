//! Every trap model as a list of *units* for the search's bounds: a unit is a fixed trap, or one
//! shape of a variable trap (its *group*).
//!
//! The bounds of [`super`] only need, per unit `u`: its vertices' incidence, its weight
//! `w_u = −ln(1 − p_u)`, its charge `w_u / |F_u ∩ V|`, and for variable traps the group it
//! belongs to (shapes of one group are mutually exclusive). The implicit `variable-disc` model is
//! expanded into explicit nested-disc shapes here, with the same probabilities as
//! [`crate::traps::TrapModel::survival`] uses (the tail of radii past the farthest vertex merged
//! into one shape), and refused past [`MAX_VARIABLE_DISC_MEMBERSHIPS`]. A composite model is its
//! parts' units side by side, and each soft hazard a group of nested rings ([`composite`]).

mod composite;

use crate::graph::{Graph, VertexId};
use crate::traps::{Csr, Membership, TrapModel, VariableTraps, DISC_TOLERANCE};
use crate::{Error, Result};
use std::borrow::Cow;
use std::collections::HashMap;

/// Most (vertex, shape) memberships the exact search expands a `variable-disc` model into.
pub const MAX_VARIABLE_DISC_MEMBERSHIPS: usize = 8_000_000;

/// Most memberships the exact search lists an implicit (big) `disc` model into.
pub const MAX_IMPLICIT_DISC_MEMBERSHIPS: usize = 1 << 26;

/// Fixed-point scale of [`Units::charge`].
pub(crate) const CHARGE_SCALE: f64 = (1u64 << 40) as f64;
/// Largest fixed-point charge of one unit (a charge of 256, i.e. survival `e^-256`, for `p = 1`).
pub(crate) const CHARGE_INF: u64 = 1 << 48;

/// Units of a trap model (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct Units<'a> {
    /// Probability of each unit.
    pub p: Vec<f64>,
    /// `−ln(1 − p_u)`; `+∞` for `p_u = 1`.
    pub w: Vec<f64>,
    /// Units containing each vertex, sorted (borrowed from the model when it has them).
    pub incidence: Cow<'a, Csr>,
    /// Vertices of each unit.
    pub members: Cow<'a, Csr>,
    /// The charges `α_{u,v}` of the members `v` of each unit `u`: `charge_off[u]..charge_off[u + 1]`
    /// holds one value per member (aligned with `members`), or a single value shared by all
    /// members. Fixed point: `⌊α · CHARGE_SCALE⌋`, at most [`CHARGE_INF`] (so that sums are
    /// exact, order-free and reversible, and never above the real charge). See
    /// [`shaped_charges`].
    charge_val: Vec<u64>,
    charge_off: Vec<u32>,
    /// Units `0..fixed` are independent fixed traps; the others belong to groups.
    pub fixed: usize,
    /// For variable models and composites: the units of group `g` are
    /// `group_range[g]..group_range[g + 1]` (all at or past `fixed`).
    pub group_range: Option<Vec<u32>>,
    /// The group of each unit past `fixed` (indexed by unit; entries below `fixed` unused).
    pub group_of: Vec<u32>,
    /// Per group of a composite: `Some(p)` when the group is a soft hazard of presence `p`
    /// whose units are its nested rings, innermost first (see [`composite`]); `None` (or no
    /// entry) for the exclusive shapes of a variable trap.
    pub hazard: Vec<Option<f64>>,
    /// Per unit of a hazard group: the lethality `ℓ` at the ring's outer edge (empty or unused
    /// for other units).
    pub lethal: Vec<f64>,
    /// Survival events are monotone (decreasing) in independent, totally ordered variables:
    /// fixed traps, and variable traps whose shapes are nested (a chain under inclusion), such
    /// as the variable-disc model. Enables the Harris inequality in the bounds.
    pub monotone: bool,
}

impl<'a> Units<'a> {
    /// Number of units.
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// Adds (or, with `subtract`, removes) unit `u`'s charges to `vc[v]` of its members `v`,
    /// with wrapping integer arithmetic (exactly reversible).
    pub fn apply_charges(&self, u: usize, vc: &mut [u64], subtract: bool) {
        let row = self.members.row(u);
        let c = &self.charge_val[self.charge_off[u] as usize..self.charge_off[u + 1] as usize];
        let step = |x: &mut u64, c: u64| {
            *x = if subtract {
                x.wrapping_sub(c)
            } else {
                x.wrapping_add(c)
            }
        };
        if c.len() == row.len() {
            for (&x, &c) in row.iter().zip(c) {
                step(&mut vc[x as usize], c);
            }
        } else if c[0] != 0 {
            for &x in row {
                step(&mut vc[x as usize], c[0]);
            }
        }
    }

    /// Builds the units of `model` on `graph`.
    pub fn new(model: &'a TrapModel, graph: &Graph) -> Result<Units<'a>> {
        let weight = |p: f64| -(-p.clamp(0.0, 1.0)).ln_1p();
        match model {
            TrapModel::Fixed(f) => {
                let w: Vec<f64> = f.p.iter().map(|&p| weight(p)).collect();
                if let Membership::Disc(_) = f.membership {
                    let total = f.p.len() as f64 * f.members_of(0, &mut Vec::new()).len() as f64;
                    if total > MAX_IMPLICIT_DISC_MEMBERSHIPS as f64 {
                        return Err(Error::Limit(format!(
                            "the exact search lists the discs, about {total:.3e} vertex memberships, over the limit of {MAX_IMPLICIT_DISC_MEMBERSHIPS}"
                        )));
                    }
                }
                let (members, incidence) = f.explicit();
                let (charge_off, charge_val) =
                    shaped_charges(graph, &members, &w, SHAPE_ENUM_BUDGET);
                Ok(Units {
                    p: f.p.clone(),
                    w,
                    charge_val,
                    charge_off,
                    incidence,
                    members,
                    fixed: f.p.len(),
                    group_range: None,
                    group_of: Vec::new(),
                    hazard: Vec::new(),
                    lethal: Vec::new(),
                    monotone: true,
                })
            }
            TrapModel::Variable(v) => {
                let w: Vec<f64> = v.shape_p.iter().map(|&p| weight(p)).collect();
                let (charge_off, charge_val) =
                    shaped_charges(graph, &v.members, &w, SHAPE_ENUM_BUDGET);
                Ok(Units {
                    p: v.shape_p.clone(),
                    w,
                    charge_val,
                    charge_off,
                    incidence: Cow::Borrowed(&v.incidence),
                    members: Cow::Borrowed(&v.members),
                    fixed: 0,
                    group_range: Some(v.shape_range.clone()),
                    group_of: v.shape_trap.clone(),
                    hazard: Vec::new(),
                    lethal: Vec::new(),
                    monotone: (0..v.num_traps()).all(|t| nested(v, t)),
                })
            }
            TrapModel::VariableDisc(m) => variable_disc(graph, m.p, |j| m.tail(j)),
            TrapModel::Composite(c) => composite::units(c, graph),
        }
    }
}

/// Are the shapes of variable trap `t` a chain under inclusion?
fn nested(v: &VariableTraps, t: usize) -> bool {
    let mut shapes: Vec<&[u32]> = (v.shape_range[t]..v.shape_range[t + 1])
        .map(|s| v.members.row(s as usize))
        .collect();
    shapes.sort_by_key(|s| s.len());
    shapes.windows(2).all(|w| {
        let big: std::collections::HashSet<&u32> = w[1].iter().collect();
        w[0].iter().all(|x| big.contains(x))
    })
}

fn fixed_point(x: f64) -> u64 {
    let c = (x * CHARGE_SCALE).floor();
    if c.is_nan() || c <= 0.0 {
        0
    } else if c >= CHARGE_INF as f64 {
        CHARGE_INF
    } else {
        c as u64
    }
}

/// Largest unit for which [`forest_charges`] enumerates the subsets of its vertices.
pub(crate) const SHAPE_ENUM_MAX: usize = 16;
/// Total subsets [`forest_charges`] may enumerate over all distinct unit shapes of a model (a
/// fraction of a second); past it, units get the uniform charge.
pub(crate) const SHAPE_ENUM_BUDGET: u64 = 1 << 25;

/// The charges `α_{u,v}` of every unit (module doc of [`super`], "per-path bound").
///
/// A chordless path `P` meets `F_u` in a set `S` that induces a *linear forest* of `G`
/// (disjoint paths, no edge between them), so any `α ≥ 0` with `Σ_{v ∈ S} α_v ≤ w_u` for every
/// such `S` charges no path more than `w_u` for unit `u`. Units of at most [`SHAPE_ENUM_MAX`]
/// vertices get [`forest_charges`] (cached per induced subgraph, within [`SHAPE_ENUM_BUDGET`]);
/// the others get the uniform
/// `w_u / (|F_u| − c)`, where `c` vertex-disjoint cycles of `G[F_u]` (found greedily) each keep
/// one vertex out of any linear forest. Returns `(offsets, values)` aligned with `members`.
fn shaped_charges(
    graph: &Graph,
    members: &Csr,
    w: &[f64],
    mut budget: u64,
) -> (Vec<u32>, Vec<u64>) {
    let nv = graph.num_vertices();
    let mut pos = vec![u32::MAX; nv];
    let mut cache: HashMap<Vec<u32>, Vec<f64>> = HashMap::new();
    let (mut off, mut val) = (vec![0u32], Vec::with_capacity(members.len()));
    for (u, &wu) in w.iter().enumerate() {
        let row = members.row(u);
        let m = row.len();
        if wu == 0.0 || m == 0 {
            val.push(0);
        } else {
            for (j, &x) in row.iter().enumerate() {
                pos[x as usize] = j as u32;
            }
            let adj: Option<Vec<u32>> = (m <= SHAPE_ENUM_MAX).then(|| {
                row.iter()
                    .map(|&x| {
                        graph
                            .neighbors(x)
                            .iter()
                            .filter(|&&y| pos[y as usize] != u32::MAX)
                            .fold(0u32, |a, &y| a | 1 << pos[y as usize])
                    })
                    .collect()
            });
            let alpha = match adj {
                Some(adj) if cache.contains_key(&adj) => cache.get(&adj),
                Some(adj) if budget >= 1 << m => {
                    budget -= 1 << m;
                    Some(
                        &*cache
                            .entry(adj)
                            .or_insert_with_key(|adj| forest_charges(adj)),
                    )
                }
                _ => None,
            };
            match alpha {
                Some(alpha) => val.extend(alpha.iter().map(|&a| fixed_point(wu * a))),
                None => {
                    let cycles = disjoint_cycles(graph, row, &pos);
                    val.push(fixed_point(wu / (m - cycles).max(1) as f64));
                }
            }
            for &x in row {
                pos[x as usize] = u32::MAX;
            }
        }
        off.push(val.len() as u32);
    }
    (off, val)
}

/// Does vertex set `s` (a bitmask) induce a linear forest in the graph `adj`?
fn linear_forest(s: u32, adj: &[u32]) -> bool {
    let mut edges = 0;
    let mut rest = s;
    while rest != 0 {
        let v = rest.trailing_zeros() as usize;
        rest &= rest - 1;
        let d = (adj[v] & s).count_ones();
        if d > 2 {
            return false;
        }
        edges += d;
    }
    let mut comps = 0;
    let mut left = s;
    while left != 0 {
        comps += 1;
        let mut seen = left & left.wrapping_neg();
        let mut frontier = seen;
        while frontier != 0 {
            let mut next = 0;
            let mut f = frontier;
            while f != 0 {
                let v = f.trailing_zeros() as usize;
                f &= f - 1;
                next |= adj[v] & s;
            }
            frontier = next & !seen;
            seen |= next;
        }
        left &= !seen;
    }
    edges / 2 == s.count_ones() - comps
}

/// Charges (for `w = 1`) of the vertices of a small unit whose induced subgraph is `adj`, such
/// that every linear forest is charged at most 1: start from `α_v = 1 / M_v` with `M_v` the size
/// of the largest linear forest containing `v` (feasible: every `v ∈ S` has `M_v ≥ |S|`), raise
/// each vertex in turn (most constrained first) by the least slack of the maximal forests
/// through it, then check every maximal forest and scale down if rounding requires.
fn forest_charges(adj: &[u32]) -> Vec<f64> {
    let m = adj.len();
    let full = 1u32 << m;
    let lf: Vec<bool> = (0..full).map(|s| linear_forest(s, adj)).collect();
    let mut big = vec![1u32; m];
    for s in (0..full).filter(|&s| lf[s as usize]) {
        let c = s.count_ones();
        for (v, b) in big.iter_mut().enumerate() {
            if s >> v & 1 == 1 {
                *b = (*b).max(c);
            }
        }
    }
    let maximal: Vec<u32> = (0..full)
        .filter(|&s| {
            lf[s as usize] && (0..m).all(|v| s >> v & 1 == 1 || !lf[(s | 1 << v) as usize])
        })
        .collect();
    let mut alpha: Vec<f64> = big.iter().map(|&b| 1.0 / b as f64).collect();
    let load = |alpha: &[f64], s: u32| -> f64 {
        (0..m).filter(|&v| s >> v & 1 == 1).map(|v| alpha[v]).sum()
    };
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by_key(|&v| (big[v], v));
    for v in order {
        let slack = maximal
            .iter()
            .filter(|&&s| s >> v & 1 == 1)
            .map(|&s| 1.0 - load(&alpha, s))
            .fold(f64::INFINITY, f64::min);
        if slack.is_finite() && slack > 0.0 {
            alpha[v] += slack;
        }
    }
    let worst = maximal.iter().map(|&s| load(&alpha, s)).fold(0.0, f64::max);
    let scale = (1.0 - 1e-12) / worst.max(1.0);
    alpha.iter().map(|a| a * scale).collect()
}

/// Greedily packs vertex-disjoint triangles and 4-cycles of the subgraph induced on `row`
/// (`pos[x]` = index of `x` in `row`, or `u32::MAX`); returns how many.
fn disjoint_cycles(graph: &Graph, row: &[VertexId], pos: &[u32]) -> usize {
    let mut used = vec![false; row.len()];
    let inside =
        |x: VertexId, used: &[bool]| pos[x as usize] != u32::MAX && !used[pos[x as usize] as usize];
    let mut count = 0;
    for (j, &x) in row.iter().enumerate() {
        if used[j] {
            continue;
        }
        let nbrs: Vec<VertexId> = graph
            .neighbors(x)
            .iter()
            .copied()
            .filter(|&y| inside(y, &used))
            .collect();
        let mut found: Option<Vec<VertexId>> = None;
        'search: for (a, &y) in nbrs.iter().enumerate() {
            for &z in &nbrs[a + 1..] {
                if graph.edge_length(y, z).is_some() {
                    found = Some(vec![x, y, z]);
                    break 'search;
                }
                for &t in graph.neighbors(y) {
                    if t != x && inside(t, &used) && graph.edge_length(t, z).is_some() {
                        found = Some(vec![x, y, t, z]);
                        break 'search;
                    }
                }
            }
        }
        if let Some(c) = found {
            for v in c {
                used[pos[v as usize] as usize] = true;
            }
            count += 1;
        }
    }
    count
}

/// Expands the variable-disc model: centre `c`, shape `j` = `{u : jmin(u, c) ≤ j}` with
/// `jmin(u, c) = max(0, ⌈‖u − c‖ − 1e-9⌉)` (as [`crate::traps::disc::min_radii`]), for
/// `j = 0..=J_c`, `J_c = max_u jmin(u, c)`; `Pr(shape j) = p·(tail(j) − tail(j + 1))` for
/// `j < J_c` and `p·tail(J_c)` for the last, so that a path meeting centre `c` first at radius
/// `j` survives it with `1 − p·tail(j)`, exactly as the model says.
fn variable_disc(graph: &Graph, p: f64, tail: impl Fn(u32) -> f64) -> Result<Units<'static>> {
    let nv = graph.num_vertices();
    let coords = graph.coords();
    let limit_err = |what: String| {
        Error::Limit(format!(
            "exact search expands the variable-disc model into explicit shapes and {what}, over the limit of \
             {MAX_VARIABLE_DISC_MEMBERSHIPS} memberships; the exact search supports the fixed, disc and variable \
             models on any map, and variable-disc on small maps"
        ))
    };
    if (nv as u128) * (nv as u128) > 4 * MAX_VARIABLE_DISC_MEMBERSHIPS as u128 {
        return Err(limit_err(format!("this map has {nv} vertices")));
    }
    let jmin = |u: usize, c: usize| -> u32 {
        let (a, b) = (coords[u], coords[c]);
        (((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() - DISC_TOLERANCE)
            .ceil()
            .max(0.0) as u32
    };
    // First pass: count memberships without allocating them.
    let mut total = 0usize;
    let mut jmax = vec![0u32; nv];
    for (c, jmc) in jmax.iter_mut().enumerate() {
        let jm = (0..nv).map(|u| jmin(u, c)).max().unwrap_or(0);
        *jmc = jm;
        total += (0..nv)
            .map(|u| (jm - jmin(u, c)) as usize + 1)
            .sum::<usize>();
        if total > MAX_VARIABLE_DISC_MEMBERSHIPS {
            return Err(limit_err(format!("this map needs more than {total}")));
        }
    }
    let mut group_range = vec![0u32];
    let (mut prob, mut group_of) = (Vec::new(), Vec::new());
    let mut rows: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for (c, &jm) in jmax.iter().enumerate() {
        let first = prob.len() as u32;
        for (u, row) in rows.iter_mut().enumerate() {
            let j0 = jmin(u, c);
            row.extend((j0..=jm).map(|j| first + j));
        }
        for j in 0..=jm {
            let upper = if j < jm { tail(j + 1) } else { 0.0 };
            prob.push((p * (tail(j) - upper)).clamp(0.0, 1.0));
            group_of.push(c as u32);
        }
        group_range.push(prob.len() as u32);
    }
    let w: Vec<f64> = prob.iter().map(|&q: &f64| -(-q).ln_1p()).collect();
    let incidence = Csr::from_rows(rows);
    let members = incidence.transpose(prob.len());
    let (charge_off, charge_val) = shaped_charges(graph, &members, &w, SHAPE_ENUM_BUDGET);
    Ok(Units {
        p: prob,
        w,
        charge_val,
        charge_off,
        incidence: Cow::Owned(incidence),
        members: Cow::Owned(members),
        fixed: 0,
        group_range: Some(group_range),
        group_of,
        hazard: Vec::new(),
        lethal: Vec::new(),
        monotone: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn adj(n: usize, edges: &[(usize, usize)]) -> Vec<u32> {
        let mut a = vec![0u32; n];
        for &(x, y) in edges {
            a[x] |= 1 << y;
            a[y] |= 1 << x;
        }
        a
    }

    /// With no enumeration budget every unit gets one uniform charge; with it, interior
    /// radius-1 discs of a grid get `w/2` at the centre and `w/4` on the arms.
    #[test]
    fn budget_falls_back_to_uniform_charges() {
        let rows: Vec<String> = vec!["....".into(); 4];
        let map = crate::maps::grid::from_rows(&rows, 4, "t", "grid").unwrap();
        let f = crate::traps::disc::build_disc(&map, 1.0, 0.5);
        let w: Vec<f64> = f.p.iter().map(|p| -(-p).ln_1p()).collect();
        let (members, _) = f.explicit();
        let (off, val) = shaped_charges(&map.graph, &members, &w, 0);
        assert!((0..w.len()).all(|u| off[u + 1] - off[u] == 1));
        let (off, val2) = shaped_charges(&map.graph, &members, &w, SHAPE_ENUM_BUDGET);
        let interior = 5; // cell (1, 1): members 1, 4, 5, 6, 9
        let c = &val2[off[interior] as usize..off[interior + 1] as usize];
        let unit = w[interior] * CHARGE_SCALE;
        assert_eq!(c.len(), 5);
        assert!((c[2] as f64 / unit - 0.5).abs() < 1e-9, "{c:?}");
        assert!(
            [0, 1, 3, 4]
                .iter()
                .all(|&j| (c[j] as f64 / unit - 0.25).abs() < 1e-9),
            "{c:?}"
        );
        assert!(val.iter().all(|&x| x > 0));
    }

    #[test]
    fn plus_shape_gets_half_and_quarters() {
        // Centre 0 and four arms, as the radius-1 disc of a 4-connected grid.
        let a = forest_charges(&adj(5, &[(0, 1), (0, 2), (0, 3), (0, 4)]));
        assert!(
            (a[0] - 0.5).abs() < 1e-9 && a[1..].iter().all(|x| (x - 0.25).abs() < 1e-9),
            "{a:?}"
        );
    }

    #[test]
    fn every_linear_forest_is_charged_at_most_one() {
        // A 3x3 block of a grid, a triangle, and a path.
        let grid = adj(
            9,
            &[
                (0, 1),
                (1, 2),
                (3, 4),
                (4, 5),
                (6, 7),
                (7, 8),
                (0, 3),
                (3, 6),
                (1, 4),
                (4, 7),
                (2, 5),
                (5, 8),
            ],
        );
        for g in [
            grid,
            adj(3, &[(0, 1), (1, 2), (0, 2)]),
            adj(3, &[(0, 1), (1, 2)]),
        ] {
            let a = forest_charges(&g);
            for s in 0..1u32 << g.len() {
                if linear_forest(s, &g) {
                    let load: f64 = (0..g.len())
                        .filter(|&v| s >> v & 1 == 1)
                        .map(|v| a[v])
                        .sum();
                    assert!(load <= 1.0, "{s:b}: {load}");
                }
            }
            assert!(a.iter().sum::<f64>() >= 1.0 - 1e-9, "{a:?}");
        }
        assert!(!linear_forest(0b111, &adj(3, &[(0, 1), (1, 2), (0, 2)])));
        assert!(!linear_forest(
            0b11111,
            &adj(5, &[(0, 1), (0, 2), (0, 3), (0, 4)])
        ));
        assert!(linear_forest(
            0b11110,
            &adj(5, &[(0, 1), (0, 2), (0, 3), (0, 4)])
        ));
    }
}
