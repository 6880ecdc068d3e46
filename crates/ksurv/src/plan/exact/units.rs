//! Every trap model as a list of *units* for the search's bounds: a unit is a fixed trap, or one
//! shape of a variable trap (its *group*).
//!
//! The bounds of [`super`] only need, per unit `u`: its vertices' incidence, its weight
//! `w_u = −ln(1 − p_u)`, its charge `w_u / |F_u ∩ V|`, and for variable traps the group it
//! belongs to (shapes of one group are mutually exclusive). The implicit `variable-disc` model is
//! expanded into explicit nested-disc shapes here, with the same probabilities as
//! [`crate::traps::TrapModel::survival`] uses (the tail of radii past the farthest vertex merged
//! into one shape), and refused past [`MAX_VARIABLE_DISC_MEMBERSHIPS`].

use crate::graph::Graph;
use crate::traps::{Csr, TrapModel, VariableTraps, DISC_TOLERANCE};
use crate::{Error, Result};

/// Most (vertex, shape) memberships the exact search expands a `variable-disc` model into.
pub const MAX_VARIABLE_DISC_MEMBERSHIPS: usize = 8_000_000;

/// Units of a trap model (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct Units {
    /// Probability of each unit.
    pub p: Vec<f64>,
    /// `−ln(1 − p_u)`; `+∞` for `p_u = 1`.
    pub w: Vec<f64>,
    /// `w_u / |F_u ∩ V|` (the paper's charge, generalised to non-uniform `p`).
    pub charge: Vec<f64>,
    /// Units containing each vertex, sorted.
    pub incidence: Csr,
    /// For variable models: the units of group `g` are `group_range[g]..group_range[g + 1]`.
    pub group_range: Option<Vec<u32>>,
    /// For variable models: the group of each unit.
    pub group_of: Vec<u32>,
    /// Survival events are monotone (decreasing) in independent, totally ordered variables:
    /// fixed traps, and variable traps whose shapes are nested (a chain under inclusion), such
    /// as the variable-disc model. Enables the Harris inequality in the bounds.
    pub monotone: bool,
}

impl Units {
    /// Number of units.
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// Builds the units of `model` on `graph`.
    pub fn new(model: &TrapModel, graph: &Graph) -> Result<Units> {
        let weight = |p: f64| -(-p.clamp(0.0, 1.0)).ln_1p();
        match model {
            TrapModel::Fixed(f) => {
                let w: Vec<f64> = f.p.iter().map(|&p| weight(p)).collect();
                let charge = (0..w.len())
                    .map(|u| charge_of(w[u], f.members.row(u).len()))
                    .collect();
                Ok(Units {
                    p: f.p.clone(),
                    w,
                    charge,
                    incidence: f.incidence.clone(),
                    group_range: None,
                    group_of: Vec::new(),
                    monotone: true,
                })
            }
            TrapModel::Variable(v) => {
                let w: Vec<f64> = v.shape_p.iter().map(|&p| weight(p)).collect();
                let charge = (0..w.len())
                    .map(|u| charge_of(w[u], v.members.row(u).len()))
                    .collect();
                Ok(Units {
                    p: v.shape_p.clone(),
                    w,
                    charge,
                    incidence: v.incidence.clone(),
                    group_range: Some(v.shape_range.clone()),
                    group_of: v.shape_trap.clone(),
                    monotone: (0..v.num_traps()).all(|t| nested(v, t)),
                })
            }
            TrapModel::VariableDisc(m) => variable_disc(graph, m.p, |j| m.tail(j)),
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

fn charge_of(w: f64, size: usize) -> f64 {
    if w == 0.0 {
        0.0
    } else {
        w / size.max(1) as f64
    }
}

/// Expands the variable-disc model: centre `c`, shape `j` = `{u : jmin(u, c) ≤ j}` with
/// `jmin(u, c) = max(0, ⌈‖u − c‖ − 1e-9⌉)` (as [`crate::traps::disc::min_radii`]), for
/// `j = 0..=J_c`, `J_c = max_u jmin(u, c)`; `Pr(shape j) = p·(tail(j) − tail(j + 1))` for
/// `j < J_c` and `p·tail(J_c)` for the last, so that a path meeting centre `c` first at radius
/// `j` survives it with `1 − p·tail(j)`, exactly as the model says.
fn variable_disc(graph: &Graph, p: f64, tail: impl Fn(u32) -> f64) -> Result<Units> {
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
    for c in 0..nv {
        let jm = (0..nv).map(|u| jmin(u, c)).max().unwrap_or(0);
        jmax[c] = jm;
        total += (0..nv)
            .map(|u| (jm - jmin(u, c)) as usize + 1)
            .sum::<usize>();
        if total > MAX_VARIABLE_DISC_MEMBERSHIPS {
            return Err(limit_err(format!("this map needs more than {total}")));
        }
    }
    let mut group_range = vec![0u32];
    let (mut prob, mut group_of, mut sizes) = (Vec::new(), Vec::new(), Vec::new());
    let mut rows: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for c in 0..nv {
        let first = prob.len() as u32;
        let jm = jmax[c];
        let mut count = vec![0usize; jm as usize + 1];
        for (u, row) in rows.iter_mut().enumerate() {
            let j0 = jmin(u, c);
            count[j0 as usize] += 1;
            row.extend((j0..=jm).map(|j| first + j));
        }
        let mut acc = 0;
        for j in 0..=jm {
            acc += count[j as usize];
            sizes.push(acc);
            let upper = if j < jm { tail(j + 1) } else { 0.0 };
            prob.push((p * (tail(j) - upper)).clamp(0.0, 1.0));
            group_of.push(c as u32);
        }
        group_range.push(prob.len() as u32);
    }
    let w: Vec<f64> = prob.iter().map(|&q: &f64| -(-q).ln_1p()).collect();
    let charge = w
        .iter()
        .zip(&sizes)
        .map(|(&w, &s)| charge_of(w, s))
        .collect();
    Ok(Units {
        p: prob,
        w,
        charge,
        incidence: Csr::from_rows(rows),
        group_range: Some(group_range),
        group_of,
        monotone: true,
    })
}
