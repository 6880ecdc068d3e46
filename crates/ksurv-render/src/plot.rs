//! Figure 6 of the paper, for `ksurv bench paper`: mean `Survive_k` after each planner phase.
//!
//! One panel per `k`; in each, x is the phase (selection, replacement, improvement) and y the
//! mean k-survivability over the repetitions, one line per method. As in the paper, a method's
//! colour says how it selects (its second phase), and its line style how it generates
//! candidates: solid for random-tree, dashed for the iterative penalty method.
//!
//! Drawn with plotters' SVG backend (no font crates: text is emitted as SVG `<text>` and
//! rasterised later by [`crate::png`] with the embedded font).

use crate::RenderError;
use plotters::coord::ranged1d::{IntoSegmentedCoord, SegmentValue};
use plotters::prelude::*;

/// The phases on the x axis, in order.
pub const PHASES: [&str; 3] = ["selection", "replacement", "improvement"];

/// The data of Figure 6.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure6 {
    /// A title line above the panels (for example the number of repetitions).
    pub title: Option<String>,
    /// One panel per `k`, drawn in order, two per row.
    pub panels: Vec<Panel>,
}

/// One panel: the methods' curves for one `k`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// The survivability parameter of this panel.
    pub k: usize,
    /// One curve per method.
    pub series: Vec<Series>,
}

/// One method's curve.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The method's name in the legend, e.g. `penalty + remote-clique`.
    pub name: String,
    /// Curves with the same group share a colour; the paper colours by selection method
    /// (e.g. `remote-clique`).
    pub group: String,
    /// Dashed line (the paper: iterative penalty generation) instead of solid (random-tree).
    pub dashed: bool,
    /// Mean `Survive_k` after selection, replacement and improvement ([`PHASES`]); non-finite
    /// values are left out of the curve.
    pub values: [f64; 3],
}

/// Method colours, by group in order of first appearance.
pub(crate) const COLOURS: [RGBColor; 10] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x7f, 0x7f, 0x7f),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
];

const WIDTH: u32 = 1200;
const HEIGHT: u32 = 840;
const TITLE_H: u32 = 46;
const LEGEND_W: u32 = 280;

fn plot_err<E: std::fmt::Display>(e: E) -> RenderError {
    RenderError::Plot(e.to_string())
}

/// The y range of a panel: its finite values with a margin, inside `[0, 1]`.
fn y_range(panel: &Panel) -> (f64, f64) {
    let vals = panel
        .series
        .iter()
        .flat_map(|s| s.values)
        .filter(|v| v.is_finite());
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.1).max(0.005);
    let (mut lo, mut hi) = ((lo - pad).max(0.0), (hi + pad).min(1.0));
    if hi - lo < 0.01 {
        lo = (lo - 0.005).max(0.0);
        hi = (lo + 0.01).min(1.0);
    }
    (lo, hi)
}

/// Draws Figure 6 as an SVG document (1200 × 840 px): the panels in a grid of two columns, and
/// one legend for all panels on the right.
///
/// ```
/// use ksurv_render::plot::{figure6_svg, Figure6, Panel, Series};
/// let s = |name: &str, dashed, v| Series { name: name.into(), group: "random".into(), dashed, values: v };
/// let fig = Figure6 {
///     title: Some("Figure 6".into()),
///     panels: vec![Panel { k: 1, series: vec![s("random-tree + random", false, [0.8, 0.85, 0.9]), s("penalty + random", true, [0.82, 0.86, 0.93])] }],
/// };
/// let svg = figure6_svg(&fig).unwrap();
/// assert!(svg.contains("k = 1") && svg.contains("penalty + random"));
/// ```
pub fn figure6_svg(data: &Figure6) -> Result<String, RenderError> {
    let mut groups: Vec<&str> = Vec::new();
    let mut legend: Vec<(&str, &str, bool)> = Vec::new();
    for s in data.panels.iter().flat_map(|p| &p.series) {
        if !groups.contains(&s.group.as_str()) {
            groups.push(&s.group);
        }
        if !legend
            .iter()
            .any(|l| l.0 == s.name && l.1 == s.group && l.2 == s.dashed)
        {
            legend.push((&s.name, &s.group, s.dashed));
        }
    }
    let colour =
        |group: &str| COLOURS[groups.iter().position(|g| *g == group).unwrap_or(0) % COLOURS.len()];

    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let (top, rest) = root.split_vertically(TITLE_H);
        let title = data
            .title
            .as_deref()
            .unwrap_or("k-survivability after each phase");
        top.draw(&Text::new(
            title.to_string(),
            (16, 14),
            ("sans-serif", 20).into_font().color(&BLACK),
        ))
        .map_err(plot_err)?;
        let (plots, side) = rest.split_horizontally(WIDTH - LEGEND_W);
        let n = data.panels.len();
        if n == 0 {
            plots
                .draw(&Text::new(
                    "no data",
                    (40, 40),
                    ("sans-serif", 16).into_font().color(&BLACK),
                ))
                .map_err(plot_err)?;
        } else {
            let cols = n.min(2);
            let rows = n.div_ceil(cols);
            let areas = plots.split_evenly((rows, cols));
            for (area, panel) in areas.iter().zip(&data.panels) {
                draw_panel(area, panel, &colour)?;
            }
        }
        // One legend for all panels.
        let font = ("sans-serif", 14).into_font().color(&BLACK);
        side.draw(&Text::new(
            "method",
            (10, 30),
            ("sans-serif", 15).into_font().color(&BLACK),
        ))
        .map_err(plot_err)?;
        for (i, (name, group, dashed)) in legend.iter().enumerate() {
            let y = 58 + 24 * i as i32;
            let style = ShapeStyle::from(&colour(group)).stroke_width(2);
            if *dashed {
                for x in [10, 22, 34] {
                    side.draw(&PathElement::new(vec![(x, y), (x + 8, y)], style))
                        .map_err(plot_err)?;
                }
            } else {
                side.draw(&PathElement::new(vec![(10, y), (42, y)], style))
                    .map_err(plot_err)?;
            }
            side.draw(&Circle::new((26, y), 3, style.filled()))
                .map_err(plot_err)?;
            side.draw(&Text::new(name.to_string(), (50, y - 8), font.clone()))
                .map_err(plot_err)?;
        }
        let note_y = 58 + 24 * legend.len() as i32 + 16;
        let small = ("sans-serif", 12)
            .into_font()
            .color(&RGBColor(0x55, 0x55, 0x55));
        for (j, line) in [
            "solid: random-tree generation",
            "dashed: iterative penalty generation",
        ]
        .iter()
        .enumerate()
        {
            side.draw(&Text::new(
                line.to_string(),
                (10, note_y + 18 * j as i32),
                small.clone(),
            ))
            .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
    colour: &dyn Fn(&str) -> RGBColor,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = y_range(panel);
    let decimals = ((-((hi - lo) / 5.0).log10()).ceil().max(0.0) as usize).clamp(2, 5);
    let mut chart = ChartBuilder::on(area)
        .caption(format!("k = {}", panel.k), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(62)
        .build_cartesian_2d((0i32..2).into_segmented(), lo..hi)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(3)
        .x_label_formatter(&|x| match x {
            SegmentValue::CenterOf(i) => PHASES.get(*i as usize).copied().unwrap_or("").to_string(),
            _ => String::new(),
        })
        .y_labels(6)
        .y_label_formatter(&|y| format!("{y:.decimals$}"))
        .y_desc(format!("mean Survive_{}", panel.k))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 13))
        .light_line_style(RGBColor(0xee, 0xee, 0xee))
        .draw()
        .map_err(plot_err)?;
    for s in &panel.series {
        let pts: Vec<(SegmentValue<i32>, f64)> = s
            .values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(i, &v)| (SegmentValue::CenterOf(i as i32), v))
            .collect();
        let style = ShapeStyle::from(&colour(&s.group)).stroke_width(2);
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
                .map_err(plot_err)?;
        } else {
            chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(plot_err)?;
        }
        let marker = if s.dashed { style } else { style.filled() };
        chart
            .draw_series(pts.iter().map(|p| Circle::new(p.clone(), 3, marker)))
            .map_err(plot_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn y_range_pads_and_clamps() {
        let p = Panel {
            k: 1,
            series: vec![Series {
                values: [0.9, 0.95, 1.0],
                ..Default::default()
            }],
        };
        let (lo, hi) = y_range(&p);
        assert!((lo - 0.89).abs() < 1e-12 && hi == 1.0);
        let empty = Panel {
            k: 2,
            series: vec![Series {
                values: [f64::NAN; 3],
                ..Default::default()
            }],
        };
        assert_eq!(y_range(&empty), (0.0, 1.0));
    }
}
