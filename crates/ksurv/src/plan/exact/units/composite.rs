//! The units of a composite model (a list of models, or soft hazards), so that the complete
//! search plans under every model.
//!
//! The parts are independent, so their units sit side by side: the fixed parts' traps first
//! (ungrouped), then the variable parts' groups of exclusive shapes. A soft hazard `h` of
//! presence `p` becomes one more group, of *rings*: sort the vertices within its reach by
//! distance, and let the distinct lethalities met in that order be `ℓ_1 > ℓ_2 > … > ℓ_m`
//! (it must not rise with distance, or shortening a path could make it less safe and the
//! search's reductions would not hold; such profiles are refused). Ring `j` holds every vertex
//! whose lethality is at least `ℓ_j`, so a path's innermost ring is the level of its closest
//! approach. Its weight is `c_j − c_{j+1}` with `c_j = −ln(1 − p ℓ_j)` and `c_{m+1} = 0`, so the
//! weights of the rings a path meets add up to `c` at its closest approach: exactly the path's
//! `−ln Pr` for the hazard, as the per-path bounds need (shrunk by a relative 1e-12, so that
//! rounding never lifts a bound above the truth). The joint part of the bound reads each robot's
//! lethality from its innermost ring and applies the hazard's exact factor
//! `1 − p + p Π_{i∈T} (1 − ℓ_i)` ([`super::super::bound::Joint`]).

use super::{shaped_charges, Units, MAX_VARIABLE_DISC_MEMBERSHIPS, SHAPE_ENUM_BUDGET};
use crate::graph::{Graph, VertexId};
use crate::traps::{Composite, Csr};
use crate::{Error, Result};
use std::borrow::Cow;

/// The units of `c` on `graph` (see the module doc).
///
/// Errors: a part the search cannot expand, a hazard whose lethality rises with distance, or
/// more than [`MAX_VARIABLE_DISC_MEMBERSHIPS`] (vertex, unit) memberships in all.
pub(super) fn units<'a>(c: &Composite, graph: &Graph) -> Result<Units<'a>> {
    let parts: Vec<Units<'_>> = c
        .parts
        .iter()
        .map(|m| Units::new(m, graph))
        .collect::<Result<_>>()?;
    let mut out = Units {
        p: Vec::new(),
        w: Vec::new(),
        incidence: Cow::Owned(Csr::from_rows(Vec::<Vec<u32>>::new())),
        members: Cow::Owned(Csr::from_rows(Vec::<Vec<u32>>::new())),
        charge_val: Vec::new(),
        charge_off: vec![0],
        fixed: 0,
        group_range: Some(vec![0]),
        group_of: Vec::new(),
        hazard: Vec::new(),
        lethal: Vec::new(),
        monotone: parts.iter().all(|u| u.monotone),
    };
    let mut rows: Vec<Vec<u32>> = Vec::new();
    for part in parts.iter().filter(|u| u.group_range.is_none()) {
        append(&mut out, &mut rows, part, 0..part.len());
    }
    out.fixed = out.p.len();
    let ranges = out.group_range.as_mut().expect("set above");
    ranges[0] = out.fixed as u32;
    for part in parts.iter().filter(|u| u.group_range.is_some()) {
        let range = part.group_range.as_ref().expect("grouped");
        for g in 0..range.len() - 1 {
            let units = range[g] as usize..range[g + 1] as usize;
            let group = out.hazard.len() as u32;
            out.group_of.resize(out.p.len(), u32::MAX);
            append(&mut out, &mut rows, part, units);
            out.group_of.resize(out.p.len(), group);
            out.hazard.push(None);
            out.group_range
                .as_mut()
                .expect("set")
                .push(out.p.len() as u32);
        }
    }
    check_size(rows.iter().map(Vec::len).sum())?;
    rings(c, graph, &mut out, &mut rows)?;
    let members = Csr::from_rows(rows);
    out.incidence = Cow::Owned(members.transpose(graph.num_vertices()));
    out.members = Cow::Owned(members);
    out.lethal.resize(out.p.len(), 0.0);
    out.group_of.resize(out.p.len(), u32::MAX);
    Ok(out)
}

/// Appends units `range` of `part` (members, probabilities, weights and charges) to `out`.
fn append(
    out: &mut Units<'_>,
    rows: &mut Vec<Vec<u32>>,
    part: &Units<'_>,
    range: std::ops::Range<usize>,
) {
    for u in range {
        rows.push(part.members.row(u).to_vec());
        out.p.push(part.p[u]);
        out.w.push(part.w[u]);
        let (a, b) = (part.charge_off[u] as usize, part.charge_off[u + 1] as usize);
        out.charge_val.extend_from_slice(&part.charge_val[a..b]);
        out.charge_off.push(out.charge_val.len() as u32);
    }
}

/// Errors when `total` memberships are more than [`MAX_VARIABLE_DISC_MEMBERSHIPS`].
fn check_size(total: usize) -> Result<()> {
    if total > MAX_VARIABLE_DISC_MEMBERSHIPS {
        return Err(Error::Limit(format!(
            "the exact search expands this model into {total} (vertex, trap) memberships, over the limit of \
             {MAX_VARIABLE_DISC_MEMBERSHIPS}; plan it with the heuristic"
        )));
    }
    Ok(())
}

/// Appends one group of nested rings per soft hazard of `c` (see the module doc).
fn rings(
    c: &Composite,
    graph: &Graph,
    out: &mut Units<'_>,
    rows: &mut Vec<Vec<u32>>,
) -> Result<()> {
    let field = &c.field;
    let mut reached: Vec<Vec<(f64, VertexId)>> = vec![Vec::new(); field.len()];
    let mut total = rows.iter().map(Vec::len).sum::<usize>();
    let mut count = total;
    field.for_each_reached(graph, |h, v, d2| {
        count += 1;
        if count <= MAX_VARIABLE_DISC_MEMBERSHIPS {
            reached[h as usize].push((d2, v));
        }
    });
    check_size(count)?;
    let first = out.w.len();
    for (h, mut near) in reached.into_iter().enumerate() {
        let p = field.hazards[h].p;
        if p == 0.0 {
            continue;
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let lethal: Vec<f64> = near
            .iter()
            .map(|&(d2, _)| field.lethality(h as u32, d2.sqrt()))
            .collect();
        if let Some(i) = (1..near.len()).find(|&i| lethal[i] > lethal[i - 1]) {
            return Err(Error::Limit(format!(
                "the complete search needs lethality that does not rise with distance, and hazard {h}'s \
                 rises from {} at distance {} to {} at {}; plan it with the heuristic",
                lethal[i - 1],
                near[i - 1].0.sqrt(),
                lethal[i],
                near[i].0.sqrt()
            )));
        }
        // Level ends: the last index of each run of equal lethality (ℓ > 0 only).
        let live = lethal.iter().take_while(|&&l| l > 0.0).count();
        let ends: Vec<usize> = (0..live)
            .filter(|&i| i + 1 == live || lethal[i + 1] != lethal[i])
            .collect();
        if ends.is_empty() {
            continue;
        }
        let cost = |j: usize| -> f64 {
            ends.get(j)
                .map_or(0.0, |&e| -(-(p * lethal[e]).min(1.0)).ln_1p())
        };
        let group = out.hazard.len() as u32;
        for (j, &end) in ends.iter().enumerate() {
            let (cj, next) = (cost(j), cost(j + 1));
            let w = if cj.is_infinite() {
                if next.is_infinite() {
                    0.0
                } else {
                    f64::INFINITY
                }
            } else {
                ((cj - next) * (1.0 - 1e-12)).max(0.0)
            };
            total += end + 1;
            check_size(total)?;
            let mut row: Vec<u32> = near[..=end].iter().map(|&(_, v)| v).collect();
            row.sort_unstable();
            rows.push(row);
            out.p.push(-(-w).exp_m1());
            out.w.push(w);
            out.lethal.resize(out.p.len() - 1, 0.0);
            out.lethal.push(lethal[end]);
            out.group_of.resize(out.p.len(), group);
        }
        out.hazard.push(Some(p));
        out.group_range
            .as_mut()
            .expect("set")
            .push(out.p.len() as u32);
    }
    let hazard_members = Csr::from_rows(rows[first..].iter().cloned());
    let (off, val) = shaped_charges(graph, &hazard_members, &out.w[first..], SHAPE_ENUM_BUDGET);
    let base = out.charge_val.len() as u32;
    out.charge_val.extend(val);
    out.charge_off.extend(off[1..].iter().map(|&o| base + o));
    Ok(())
}
