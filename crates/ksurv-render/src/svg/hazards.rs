//! Soft hazards on the map (docs/FORMATS.md): on grids a heat layer (each cell shaded by the
//! chance that a robot standing there is lost, `1 − ∏_h (1 − p_h ℓ_h(d))`), elsewhere a radial
//! fade per hazard (its profile's fall with distance, opacity by `p`), each with a legend in
//! the map's top-right corner. Hazards that are fixed traps (steps of peak 1, GeoJSON zones)
//! are drawn as traps, in a sampled realisation.

use super::draw::{n2, View, D};
use super::map::cell_box;
use super::{INK, TRAP_COLOUR};
use ksurv::problem::Problem;
use std::fmt::Write;

/// Most hazards drawn as fades; past it only the heat layer (grids) or nothing is drawn.
const MAX_FADES: usize = 5000;
/// Opacity steps of the heat layer.
const LEVELS: usize = 12;

/// Draws the hazard layer; returns `false` when the model has no soft hazards.
pub(super) fn draw_hazards(out: &mut String, problem: &Problem, view: &View) -> bool {
    let Some(comp) = problem.traps.composite() else {
        return false;
    };
    let field = &comp.field;
    if field.is_empty() {
        return false;
    }
    let graph = &problem.map.graph;
    match problem.map.grid() {
        Some(g) => {
            let risk: Vec<f64> = (0..graph.num_vertices() as u32)
                .map(|v| {
                    let mut log_live = 0.0;
                    field.for_each_near(graph.coord(v), |h, d2| {
                        let p = field.hazards[h as usize].p;
                        log_live += (-(p * field.lethality(h, d2.sqrt()))).ln_1p();
                    });
                    -log_live.exp_m1()
                })
                .collect();
            let max = risk.iter().copied().fold(0.0, f64::max);
            if max <= 0.0 {
                return true;
            }
            let mut levels: Vec<D> = (0..LEVELS).map(|_| D::default()).collect();
            for (v, &r) in risk.iter().enumerate() {
                let level = ((r / max) * LEVELS as f64).ceil() as usize;
                if level == 0 {
                    continue;
                }
                let (x, y) = g.cell(v as u32);
                let (lo, hi) = cell_box(g, x, y, x, y);
                levels[level.min(LEVELS) - 1].rect(view.rect(lo, hi));
            }
            let _ = writeln!(
                out,
                r#"<g id="hazards" class="heat" fill="{TRAP_COLOUR}" clip-path="url(#mapclip)">"#
            );
            for (i, d) in levels.iter().enumerate() {
                if !d.0.is_empty() {
                    let opacity = 0.35 * (i + 1) as f64 / LEVELS as f64;
                    let _ = writeln!(out, r#"<path fill-opacity="{}" d="{}"/>"#, n2(opacity), d.0);
                }
            }
            out.push_str("</g>\n");
            legend(
                out,
                view,
                &format!("hazard risk per cell, up to {:.3}", max),
            );
        }
        None => {
            if field.len() > MAX_FADES {
                return true;
            }
            let _ = writeln!(out, "<defs>");
            for (i, pr) in field.profiles.iter().enumerate() {
                let reach = pr.reach();
                let _ = write!(out, r#"<radialGradient id="fade-{i}">"#);
                for s in 0..=4 {
                    let t = s as f64 / 4.0;
                    let _ = write!(
                        out,
                        r#"<stop offset="{}" stop-color="{TRAP_COLOUR}" stop-opacity="{}"/>"#,
                        n2(t),
                        n2(pr.lethality(t * reach * (1.0 - 1e-9)))
                    );
                }
                let _ = writeln!(out, "</radialGradient>");
            }
            let _ = writeln!(out, "</defs>");
            let _ = writeln!(
                out,
                r#"<g id="hazards" class="fades" clip-path="url(#mapclip)">"#
            );
            for (i, h) in field.hazards.iter().enumerate() {
                let c = view.px(h.at);
                let r = (field.profiles[h.profile as usize].reach() * view.scale).max(3.0);
                let _ = writeln!(
                    out,
                    r#"<circle id="hazard-{i}" cx="{}" cy="{}" r="{}" fill="url(#fade-{})" fill-opacity="{}"/>"#,
                    n2(c[0]),
                    n2(c[1]),
                    n2(r),
                    h.profile,
                    n2((0.25 + 0.75 * h.p).min(1.0))
                );
            }
            out.push_str("</g>\n");
            legend(
                out,
                view,
                &format!(
                    "{} hazards: fade = lethality, opacity = presence",
                    field.len()
                ),
            );
        }
    }
    true
}

/// A one-line legend over the map's top-right corner.
fn legend(out: &mut String, view: &View, text: &str) {
    let (x, y) = (view.origin[0] + view.width() - 8.0, view.origin[1] + 16.0);
    let w = 7.0 * text.chars().count() as f64 + 34.0;
    let _ = writeln!(
        out,
        r##"<g id="hazard-legend" font-size="12"><rect x="{}" y="{}" width="{}" height="22" rx="3" fill="#ffffff" fill-opacity="0.85"/><rect x="{}" y="{}" width="16" height="12" fill="{TRAP_COLOUR}" fill-opacity="0.45"/><text x="{}" y="{}" text-anchor="end" dominant-baseline="central" fill="{INK}">{}</text></g>"##,
        n2(x - w),
        n2(y - 11.0),
        n2(w),
        n2(x - w + 6.0),
        n2(y - 6.0),
        n2(x - 6.0),
        n2(y),
        super::draw::esc(text)
    );
}
