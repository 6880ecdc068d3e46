//! Log–log line charts, for BENCHMARKS.md's scaling figures (time against the number of
//! robots, or against the map's side).
//!
//! Drawn with plotters' SVG backend like [`crate::plot`]; [`crate::png`] rasterises the result.

use crate::RenderError;
use plotters::prelude::*;

/// One curve: a name for the legend and its `(x, y)` points (non-positive values are left
/// out, as a log axis cannot show them).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Curve {
    /// Legend entry.
    pub name: String,
    /// Points, in x order.
    pub points: Vec<(f64, f64)>,
}

/// A log–log chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogLog {
    /// Title above the chart.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
}

use crate::plot::COLOURS;

/// A tick label: three significant digits, no trailing zeros.
fn short(v: f64) -> String {
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn err<E: std::fmt::Display>(e: E) -> RenderError {
    RenderError::Plot(e.to_string())
}

/// The chart as SVG text.
///
/// ```
/// use ksurv_render::loglog::{loglog_svg, Curve, LogLog};
/// let chart = LogLog {
///     title: "plan time".into(),
///     x_label: "robots".into(),
///     y_label: "seconds".into(),
///     curves: vec![Curve { name: "k = 1".into(), points: vec![(5.0, 0.05), (50.0, 0.5)] }],
/// };
/// assert!(loglog_svg(&chart).unwrap().contains("k = 1"));
/// ```
pub fn loglog_svg(chart: &LogLog) -> Result<String, RenderError> {
    let pts: Vec<(f64, f64)> = chart
        .curves
        .iter()
        .flat_map(|c| c.points.iter().copied())
        .filter(|&(x, y)| x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite())
        .collect();
    let range = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
        if lo.is_finite() {
            (lo / 1.5, hi * 1.5)
        } else {
            (1.0, 10.0)
        }
    };
    let (x0, x1) = range(&mut pts.iter().map(|p| p.0));
    let (y0, y1) = range(&mut pts.iter().map(|p| p.1));
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut ch = ChartBuilder::on(&root)
            .caption(&chart.title, ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(err)?;
        ch.configure_mesh()
            .x_desc(chart.x_label.as_str())
            .y_desc(chart.y_label.as_str())
            .x_label_formatter(&|v| short(*v))
            .y_label_formatter(&|v| short(*v))
            .light_line_style(WHITE)
            .draw()
            .map_err(err)?;
        for (i, c) in chart.curves.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .copied()
                .filter(|&(x, y)| x > 0.0 && y > 0.0)
                .collect();
            ch.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(err)?
                .label(c.name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            ch.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(err)?;
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(out)
}
