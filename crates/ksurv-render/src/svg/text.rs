//! The picture's words: the title and info lines, the scale bar of metric maps and the legend
//! of robot colours, `Pr(P)` and lengths.

use super::draw::{esc, n2};
use super::{Layout, RenderOptions, INK, LEGEND_ROW, MARGIN, PALETTE, TITLE_HEIGHT};
use ksurv::graph::VertexId;
use ksurv::maps::grid::GridFrame;
use ksurv::maps::MapKind;
use ksurv::problem::{Problem, TrapSpec};
use ksurv::traps::{ForbidScratch, TrapModel};
use std::fmt::Write;

/// `Pr(P)` of each path, when it is cheap to compute (fixed and variable traps, or a small
/// variable-disc instance).
pub(super) fn path_survival(problem: &Problem, paths: &[Vec<VertexId>]) -> Option<Vec<f64>> {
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
pub(super) fn legend_texts(problem: &Problem, paths: &[Vec<VertexId>]) -> Vec<String> {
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

pub(super) fn describe_map(problem: &Problem) -> String {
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

pub(super) fn describe_traps(spec: &TrapSpec) -> String {
    match spec {
        TrapSpec::Disc { radius, p } => format!("fixed {radius}-disc traps, p = {p}"),
        TrapSpec::VariableDisc { mean_radius, p } => {
            format!("variable disc traps, mean radius {mean_radius}, p = {p}")
        }
        TrapSpec::Fixed(t) => format!("{} fixed traps", t.len()),
        TrapSpec::Variable(t) => format!("{} variable traps", t.len()),
        TrapSpec::HazardDisc { p, lethality } => {
            format!("hazard field p = {p}, {lethality}")
        }
        TrapSpec::Hazards { profiles, hazards } => match profiles.as_slice() {
            [one] => format!("{} hazards, lethality {one}", hazards.len()),
            _ => format!("{} hazards, {} profiles", hazards.len(), profiles.len()),
        },
        TrapSpec::List(specs) => specs
            .iter()
            .map(describe_traps)
            .collect::<Vec<_>>()
            .join("; "),
    }
}

pub(super) fn fmt_prob(p: f64) -> String {
    if p > 0.0 && p < 0.001 {
        format!("{p:.2e}")
    } else if (0.9995..1.0).contains(&p) {
        format!("{p:.6}")
    } else {
        format!("{p:.4}")
    }
}

/// A "nice" scale-bar length (1, 2 or 5 × 10^j map units) about `target_px` pixels long.
pub(super) fn nice_length(scale: f64, target_px: f64) -> f64 {
    let raw = target_px / scale;
    let e = 10f64.powf(raw.log10().floor());
    [10.0, 5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * e)
        .find(|&l| l <= raw)
        .unwrap_or(e)
}

/// The title line (`<title> — n = …, k = …, Survive_k = …`) and the line describing the map,
/// the traps and the realisation drawn (`traps_drawn` traps of seed `opts.traps_seed`).
pub(super) fn draw_title(
    out: &mut String,
    problem: &Problem,
    opts: &RenderOptions,
    drawn: Option<&(usize, Option<Vec<bool>>)>,
) {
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
    if let (Some(seed), Some((count, alive))) = (opts.traps_seed, drawn) {
        let _ = write!(
            info,
            "; one realisation (seed {seed}): {count} trap{}",
            if *count == 1 { "" } else { "s" }
        );
        if let Some(alive) = alive {
            let lost: Vec<String> = (0..alive.len())
                .filter(|&i| !alive[i])
                .map(|i| i.to_string())
                .collect();
            let _ = match lost.len() {
                0 => write!(info, "; every robot arrives"),
                _ => write!(info, "; lost: {}", lost.join(", ")),
            };
        }
    }
    let _ = writeln!(
        out,
        r##"<text id="info" x="{MARGIN}" y="44" font-size="12" fill="#555555">{}</text>"##,
        esc(&info)
    );
}

/// The scale bar of a metric map, under the right end of the map.
pub(super) fn draw_scale_bar(out: &mut String, layout: &Layout) {
    let view = &layout.view;
    let l = nice_length(view.scale, 120.0);
    let lp = l * view.scale;
    let (x, y) = (
        view.origin[0] + view.width() - lp,
        view.origin[1] + view.height() + 8.0,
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

/// The legend's rows: per robot, a stroke of its colour and its text.
pub(super) fn draw_legend(out: &mut String, layout: &Layout, legend: &Legend) {
    out.push_str("<g id=\"legend\" font-size=\"12\">\n");
    let y0 = TITLE_HEIGHT + layout.view.height() + layout.bar_h + MARGIN;
    for (i, text) in legend.texts.iter().enumerate() {
        let (col, row) = (i % legend.per_row, i / legend.per_row);
        let x = MARGIN + col as f64 * legend.item_w;
        let y = y0 + row as f64 * LEGEND_ROW + 10.0;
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

/// The legend's texts and how they are laid out in rows.
pub(super) struct Legend {
    /// One text per robot.
    pub(super) texts: Vec<String>,
    /// Width of one item (stroke and text), in pixels.
    pub(super) item_w: f64,
    /// Items per row.
    pub(super) per_row: usize,
}

impl Legend {
    /// The legend of `paths` on a canvas `canvas_w` pixels wide.
    pub(super) fn new(problem: &Problem, paths: &[Vec<VertexId>], canvas_w: f64) -> Legend {
        let texts = legend_texts(problem, paths);
        // DejaVu Sans at 12 px averages about 6.3 px per character in these lines.
        let item_w =
            28.0 + 6.3 * texts.iter().map(|t| t.chars().count()).max().unwrap_or(0) as f64 + 18.0;
        let per_row = (((canvas_w - 2.0 * MARGIN) / item_w).floor() as usize).max(1);
        Legend {
            texts,
            item_w,
            per_row,
        }
    }

    /// Height of the legend's rows, in pixels.
    pub(super) fn height(&self) -> f64 {
        self.texts.len().div_ceil(self.per_row) as f64 * LEGEND_ROW + 8.0
    }
}
