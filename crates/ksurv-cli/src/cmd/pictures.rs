//! Writing a plan's pictures and GeoJSON (`--svg`, `--png`, `--geojson`), shared by `plan`,
//! `render`, `demo` and `defend`.

use super::output::write;
use clap::Args;
use ksurv::graph::VertexId;
use ksurv::problem::Problem;
use ksurv::report::Report;
use ksurv::Error;
use ksurv_render::{render_svg, RenderOptions};
use std::path::PathBuf;

/// Picture flags.
#[derive(Args, Debug, Default, Clone)]
pub struct PictureArgs {
    /// Write an SVG picture of the map, traps and paths.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Write a PNG picture (rendered from the SVG).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// OSM maps: write the paths as GeoJSON LineStrings in [lon, lat].
    #[arg(long)]
    pub geojson: Option<PathBuf>,
    /// Seed of the trap realisation drawn in the picture.
    #[arg(long, default_value_t = 1)]
    pub traps_seed: u64,
}

impl PictureArgs {
    /// The output files asked for, as [`super::output::check`] takes them.
    pub fn outputs(&self) -> Vec<(&'static str, &std::path::Path)> {
        [
            ("--svg", &self.svg),
            ("--png", &self.png),
            ("--geojson", &self.geojson),
        ]
        .into_iter()
        .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
        .collect()
    }
}

/// Draws `paths` (with the report's k and Survive_k in the title, when given) as SVG.
pub fn svg(
    problem: &Problem,
    paths: Option<&[Vec<VertexId>]>,
    report: Option<&Report>,
    traps_seed: u64,
) -> String {
    let opts = RenderOptions {
        traps_seed: Some(traps_seed),
        survivability: report.map(|r| r.survivability),
        k: report.map(|r| r.k),
        ..Default::default()
    };
    render_svg(problem, paths, &opts)
}

/// Writes whichever outputs the flags ask for.
pub fn write_all(
    a: &PictureArgs,
    problem: &Problem,
    paths: Option<&[Vec<VertexId>]>,
    report: Option<&Report>,
) -> anyhow::Result<()> {
    if a.svg.is_some() || a.png.is_some() {
        let svg = svg(problem, paths, report, a.traps_seed);
        if let Some(p) = &a.svg {
            write(p, svg.as_bytes())?;
        }
        if let Some(p) = &a.png {
            let png = ksurv_render::svg_to_png(&svg)
                .map_err(|e| anyhow::anyhow!("rendering PNG: {e}"))?;
            write(p, &png)?;
        }
    }
    if let Some(p) = &a.geojson {
        let report = report.ok_or_else(|| Error::input("<flags>", "--geojson", "needs a plan"))?;
        let text = ksurv_render::plan_geojson(problem, report)
            .map_err(|e| Error::input("<flags>", "--geojson", e))?;
        write(p, text.as_bytes())?;
    }
    Ok(())
}
