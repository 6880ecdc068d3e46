//! # ksurv-render
//!
//! Pictures of ksurv problems and plans, in the spirit of the paper's figures:
//!
//! * [`svg`]: the map (free cells and obstacles, or the road/graph edges), one sampled realisation
//!   of the traps, each robot's path in its own colour (coinciding paths side by side, with a
//!   `×c` count), starts, goals and a title line with `n`, `k` and `Survive_k`;
//! * [`png`]: rasterises any of these SVGs with resvg and an embedded font (DejaVu Sans), so the
//!   same SVG gives byte-identical PNGs on every machine, with or without system fonts;
//! * [`geojson`]: a plan on an OpenStreetMap map as a GeoJSON `FeatureCollection` of `[lon, lat]`
//!   LineStrings, for GIS tools;
//! * [`plot`]: Figure 6 of the paper (`Survive_k` after each planner phase, per method, per `k`);
//! * [`loglog`]: log–log charts for the scaling figures of BENCHMARKS.md.
//!
//! Everything here is deterministic: the same inputs give the same bytes.
#![forbid(missing_docs)]
#![forbid(unsafe_code)]

pub mod geojson;
pub mod loglog;
pub mod plot;
pub mod png;
pub mod svg;

pub use geojson::plan_geojson;
pub use plot::{figure6_svg, Figure6, Panel, Series};
pub use png::{svg_to_png, write_png};
pub use svg::{render_svg, RenderOptions};

/// Errors of the render crate.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The SVG text could not be parsed (usvg's reason).
    #[error("invalid SVG: {0}")]
    Svg(String),
    /// The picture is empty or too large to rasterise.
    #[error("cannot rasterise a {width}x{height} px picture (limit {limit} pixels)")]
    Size {
        /// Width in pixels.
        width: u64,
        /// Height in pixels.
        height: u64,
        /// Largest accepted pixel count.
        limit: u64,
    },
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// The map is not geographic, so it has no `[lon, lat]` coordinates.
    #[error("GeoJSON needs an OpenStreetMap (geographic) map; this map is {0}")]
    NotGeographic(&'static str),
    /// The report does not fit the problem (for example a vertex id out of range).
    #[error("the report does not match the problem: {0}")]
    Mismatch(String),
    /// Plotting failed.
    #[error("plotting failed: {0}")]
    Plot(String),
    /// A file could not be written.
    #[error("{file}: {source}")]
    Io {
        /// The path.
        file: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
}
