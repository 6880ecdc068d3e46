//! Drawing a problem and its paths as SVG, in the spirit of the paper's Figures 2, 3 and 5.
//!
//! Layers, bottom to top: the map (grids: free cells light, obstacles dark, merged into
//! rectangles; graphs: edges in grey), vertex dots when the map is small enough for them to read,
//! the traps of one sampled realisation (translucent discs, or the covered vertices for non-disc
//! traps), the paths (each robot in its own colour; paths sharing an edge run side by side in
//! offset lanes, and identical paths get a `×c` count), start and goal markers, a title line with
//! `n`, `k` and `Survive_k`, and a legend.
//!
//! The picture is scaled so that its long side is about [`RenderOptions::size`] pixels whatever
//! the map's units (cells, metres, kilometres of roads); line widths and dot sizes follow the
//! map's own spacing (cell size, median edge length). Grid cells are row-down like an image;
//! world and geographic coordinates are y-up and are flipped so that north is up.
//!
//! Output is deterministic: numbers are printed with two decimals, and nothing depends on hash
//! order.
//!
//! [`render_svg`] lays the picture out and draws its layers in order, each from its own
//! module: `map` (the map, vertex dots, traps), `routes` (paths, markers, counts) and `text`
//! (title, scale bar, legend), on the pixel geometry of `draw`.

mod draw;
mod hazards;
mod map;
mod routes;
mod text;

pub use map::{sample_fates, sample_traps};

use draw::{bounds, clamp, n2, unit_px, View};
use ksurv::graph::VertexId;
use ksurv::maps::grid::GridFrame;
use ksurv::maps::MapKind;
use ksurv::problem::Problem;
use routes::Routes;
use std::fmt::Write;
use text::Legend;

/// Path colours: a qualitative palette (Tableau 10, with its red moved last and darkened so
/// that it is not confused with the red traps).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#17becf", "#8c564b", "#e377c2", "#bcbd22",
    "#7f7f7f", "#393b79",
];

/// Colour of trap discs and covered vertices.
pub const TRAP_COLOUR: &str = "#d62728";

/// Most lanes drawn side by side on one edge; further paths share lanes.
pub const MAX_LANES: usize = 8;

/// Vertex dots are drawn on maps with at most this many vertices (like the paper's 50 × 50
/// environment), unless [`RenderOptions::vertex_dots`] says otherwise.
pub const MAX_DOTTED_VERTICES: usize = 3000;

/// Most robots listed in the legend; larger plans get no legend.
pub const MAX_LEGEND_ROBOTS: usize = 24;

pub(super) const FREE_COLOUR: &str = "#f3f2ec";

pub(super) const OBSTACLE_COLOUR: &str = "#3b3b3b";

pub(super) const EDGE_COLOUR: &str = "#a8a8a8";

pub(super) const DOT_COLOUR: &str = "#b9b9b9";

pub(super) const INK: &str = "#1a1a1a";

pub(super) const MARGIN: f64 = 14.0;

pub(super) const TITLE_HEIGHT: f64 = 56.0;

pub(super) const LEGEND_ROW: f64 = 20.0;

pub(super) const MIN_WIDTH: f64 = 560.0;

/// How to draw a problem.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Seed of the trap realisation to draw (ChaCha8); `None` draws no traps.
    pub traps_seed: Option<u64>,
    /// Title text, shown before `n = …, k = …` on the title line.
    pub title: Option<String>,
    /// `Survive_k` of the paths, shown on the title line when given.
    pub survivability: Option<f64>,
    /// The `k` of the title line; `None` takes the problem's `k`.
    pub k: Option<usize>,
    /// Target length of the map's long side, in pixels (default 840; with the title and legend the
    /// picture is then about 850–1000 pixels on its long side).
    pub size: f64,
    /// Draw a dot at every vertex; `None` (default) draws them on maps with at most
    /// [`MAX_DOTTED_VERTICES`] vertices whose spacing is at least 5 pixels.
    pub vertex_dots: Option<bool>,
    /// Draw the legend (robot colours, `Pr(P)` and length of each path) under the map, when
    /// there are paths and at most [`MAX_LEGEND_ROBOTS`] of them (default `true`).
    pub legend: bool,
    /// Is the map's y axis up? `None` (default): cell grids are row-down (y grows downwards like
    /// an image), every other map (world-metre grids, explicit graphs, OSM) is y-up.
    pub y_up: Option<bool>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            traps_seed: None,
            title: None,
            survivability: None,
            k: None,
            size: 840.0,
            vertex_dots: None,
            legend: true,
            y_up: None,
        }
    }
}

impl RenderOptions {
    /// Default options that show a report's `k` and `Survive_k` on the title line.
    ///
    /// ```
    /// let p = ksurv::paper::environment(1, 1, 1);
    /// let paths = vec![vec![p.robots[0].start]];
    /// let eval = ksurv::eval::Evaluation { distribution: vec![0.25, 0.75], survival: vec![0.75], confidence_interval: None, evaluator: ksurv::eval::Evaluator::SubsetTransform };
    /// let report = ksurv::report::Report::new(&p, 1, &paths, &eval);
    /// let opts = ksurv_render::RenderOptions::for_report(&report);
    /// assert_eq!((opts.k, opts.survivability), (Some(1), Some(0.75)));
    /// ```
    pub fn for_report(report: &ksurv::report::Report) -> RenderOptions {
        RenderOptions {
            k: Some(report.k),
            survivability: Some(report.survivability),
            ..Default::default()
        }
    }
}

/// Where the picture's parts go and how large its strokes are, from the problem and options.
struct Layout {
    /// Map coordinates to pixels.
    view: View,
    /// Canvas width and height, in pixels.
    canvas: [f64; 2],
    /// Pixel length of the map's natural spacing ([`unit_px`]).
    unit: f64,
    /// Radius of vertex dots.
    dot_r: f64,
    /// Width of graph edges.
    edge_w: f64,
    /// Half the size of start and goal markers.
    marker_r: f64,
    /// Is the map in metres (it then gets a scale bar)?
    metric: bool,
    /// Height of the scale bar's strip under the map.
    bar_h: f64,
    /// The legend, when it is drawn.
    legend: Option<Legend>,
}

impl Layout {
    fn new(problem: &Problem, paths: &[Vec<VertexId>], opts: &RenderOptions) -> Layout {
        let (min, max) = bounds(problem);
        let span = (max[0] - min[0]).max(max[1] - min[1]);
        let size = clamp(opts.size, 50.0, 20_000.0);
        let mut scale = if span > 0.0 && span.is_finite() {
            size / span
        } else {
            1.0
        };
        // Grids with large cells get a whole number of pixels per cell: crisp cell edges,
        // shorter numbers.
        if let Some(g) = problem.map.grid() {
            let cell_px = scale * g.cell_size();
            if cell_px >= 8.0 {
                scale = cell_px.floor() / g.cell_size();
            }
        }
        let flip = opts.y_up.unwrap_or(!matches!(
            problem.map.grid().map(|g| g.frame),
            Some(GridFrame::Cells)
        ));
        let mut view = View {
            min,
            max,
            scale,
            origin: [0.0, TITLE_HEIGHT],
            flip,
        };
        let canvas_w = (view.width() + 2.0 * MARGIN).max(MIN_WIDTH).ceil();
        view.origin[0] = ((canvas_w - view.width()) / 2.0).floor();
        let show_legend = opts.legend && !paths.is_empty() && paths.len() <= MAX_LEGEND_ROBOTS;
        let legend = show_legend.then(|| Legend::new(problem, paths, canvas_w));
        let legend_h = legend.as_ref().map_or(0.0, Legend::height);
        // Maps in metres get a scale bar under the map.
        let metric = matches!(problem.map.kind, MapKind::Geo(_))
            || matches!(
                problem.map.grid().map(|g| g.frame),
                Some(GridFrame::World { .. })
            );
        let bar_h = if metric { 22.0 } else { 0.0 };
        let canvas_h = (TITLE_HEIGHT + view.height() + bar_h + MARGIN + legend_h).ceil();
        let unit = unit_px(problem, &view);
        Layout {
            view,
            canvas: [canvas_w, canvas_h],
            unit,
            dot_r: clamp(unit * 0.1, 0.6, 2.5),
            edge_w: clamp(unit * 0.06, 0.5, 1.5),
            marker_r: clamp(unit * 0.55, 8.0, 12.0),
            metric,
            bar_h,
            legend,
        }
    }

    /// The SVG element, the map's clip path, the white canvas and the map's frame.
    fn draw_frame(&self, out: &mut String, problem: &Problem) {
        let [canvas_w, canvas_h] = self.canvas;
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{font}">"#,
            w = canvas_w,
            h = canvas_h,
            font = crate::png::FONT_FAMILY
        );
        let v = &self.view;
        let map_rect = [v.origin[0], v.origin[1], v.width(), v.height()];
        let _ = writeln!(
            out,
            r#"<defs><clipPath id="mapclip"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
            n2(map_rect[0]),
            n2(map_rect[1]),
            n2(map_rect[2]),
            n2(map_rect[3])
        );
        let _ = writeln!(
            out,
            r#"<rect width="{canvas_w}" height="{canvas_h}" fill="white"/>"#
        );
        let _ = writeln!(
            out,
            r##"<rect id="map" x="{}" y="{}" width="{}" height="{}" fill="{}" stroke="#8a8a8a" stroke-width="1"/>"##,
            n2(map_rect[0]),
            n2(map_rect[1]),
            n2(map_rect[2]),
            n2(map_rect[3]),
            if problem.map.grid().is_some() {
                FREE_COLOUR
            } else {
                "#fbfbf8"
            }
        );
    }
}

/// Draws `problem` with optional `paths` (one per robot, vertex ids) as a standalone SVG
/// document.
///
/// Vertex ids outside the graph are skipped; nothing here fails or panics on odd input. The
/// SVG has `width`/`height` in pixels, uses the font family [`crate::png::FONT_FAMILY`], and
/// gives each path an element `<path id="path-i" class="route">`, each drawn trap an element
/// of class `trap`.
///
/// Complexity: `O(|V| + |E| + Σ|P_i|)` plus the trap sampling (`O(#traps)`).
///
/// ```
/// use ksurv_render::{render_svg, RenderOptions};
/// let problem = ksurv::paper::environment(1, 2, 1);
/// let opts = RenderOptions { traps_seed: Some(3), title: Some("demo".into()), ..Default::default() };
/// let svg = render_svg(&problem, None, &opts);
/// assert!(svg.starts_with("<svg") && svg.contains("demo"));
/// ```
pub fn render_svg(
    problem: &Problem,
    paths: Option<&[Vec<VertexId>]>,
    opts: &RenderOptions,
) -> String {
    let graph = &problem.map.graph;
    let nv = graph.num_vertices();
    // Paths, with invalid vertex ids dropped.
    let paths: Vec<Vec<VertexId>> = paths
        .unwrap_or(&[])
        .iter()
        .map(|p| p.iter().copied().filter(|&v| (v as usize) < nv).collect())
        .collect();
    let layout = Layout::new(problem, &paths, opts);
    let view = &layout.view;
    let mut out = String::new();
    layout.draw_frame(&mut out, problem);
    match problem.map.grid() {
        Some(g) => map::draw_grid(&mut out, g, view),
        None => map::draw_edges(&mut out, graph, view, layout.edge_w),
    }
    if opts
        .vertex_dots
        .unwrap_or(nv <= MAX_DOTTED_VERTICES && layout.unit >= 5.0)
    {
        map::draw_dots(&mut out, graph, view, layout.dot_r);
    }
    hazards::draw_hazards(&mut out, problem, view);
    let drawn = opts
        .traps_seed
        .map(|s| map::draw_traps(&mut out, problem, &paths, view, s, layout.dot_r));
    let routes = Routes::new(&paths, layout.unit);
    routes.draw(&mut out, graph, view);
    routes::draw_markers(&mut out, problem, view, layout.marker_r);
    routes.draw_counts(&mut out, graph, view);
    if let Some((_, Some(alive))) = &drawn {
        routes::draw_lost(&mut out, graph, view, &paths, alive, layout.marker_r);
    }
    text::draw_title(&mut out, problem, opts, drawn.as_ref());
    if layout.metric {
        text::draw_scale_bar(&mut out, &layout);
    }
    if let Some(legend) = &layout.legend {
        text::draw_legend(&mut out, &layout, legend);
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::draw::n2;
    use super::map::merged_rects;
    use super::routes::lane_polyline;
    use super::text::nice_length;

    #[test]
    fn numbers_are_trimmed() {
        assert_eq!(n2(1.0), "1");
        assert_eq!(n2(1.5), "1.5");
        assert_eq!(n2(-0.001), "0");
        assert_eq!(n2(2.345678), "2.35");
        assert_eq!(n2(f64::NAN), "0");
    }

    #[test]
    fn rects_merge_runs_and_rows() {
        // Two identical runs in rows 0 and 1 merge; row 2 has a different run.
        let b = [
            [true, true, false],
            [true, true, false],
            [false, true, true],
        ];
        let r = merged_rects(3, 3, |x, y| b[y][x]);
        assert_eq!(r, vec![(0, 0, 1, 1), (1, 2, 2, 2)]);
    }

    #[test]
    fn lanes_meet_at_miters() {
        // An L-shaped path offset by 1 to the left of both segments meets at (1, -1)... here the
        // offsets are given directly: first segment up by 1, second segment right by 1.
        let segs = [
            ([0.0, 0.0], [10.0, 0.0], [0.0, -1.0]),
            ([10.0, 0.0], [10.0, 10.0], [1.0, 0.0]),
        ];
        let pts = lane_polyline(&segs, 5.0);
        assert_eq!(pts, vec![[0.0, -1.0], [11.0, -1.0], [11.0, 10.0]]);
    }

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(1.0, 120.0), 100.0);
        assert_eq!(nice_length(0.1, 120.0), 1000.0);
        assert_eq!(nice_length(0.05, 120.0), 2000.0);
    }
}
