//! Rasterising SVG to PNG with resvg, using only an embedded font.
//!
//! The CI machine may have no system fonts, and different machines have different ones; so the
//! font database holds exactly one face, DejaVu Sans (Bitstream Vera licence, see
//! `assets/DejaVuSans-LICENSE.txt`), embedded in the binary, and every generic family
//! (`sans-serif`, `serif`, `monospace`, ...) resolves to it. The same SVG therefore gives
//! byte-identical PNGs everywhere.

use crate::RenderError;
use resvg::{tiny_skia, usvg};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// The font family name of the embedded font; SVGs from this crate use it.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// The embedded font file (DejaVu Sans 2.37).
pub static FONT_TTF: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Largest picture rasterised, in pixels (about 64 megapixels, 256 MiB of RGBA).
pub const MAX_PIXELS: u64 = 1 << 26;

fn fontdb() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(FONT_TTF.to_vec());
        db.set_sans_serif_family(FONT_FAMILY);
        db.set_serif_family(FONT_FAMILY);
        db.set_monospace_family(FONT_FAMILY);
        db.set_cursive_family(FONT_FAMILY);
        db.set_fantasy_family(FONT_FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// usvg options with the embedded font as the only font.
pub fn usvg_options() -> usvg::Options<'static> {
    usvg::Options {
        font_family: FONT_FAMILY.to_string(),
        fontdb: fontdb(),
        ..usvg::Options::default()
    }
}

/// Parses SVG text with the embedded font (for checks and tests).
///
/// ```
/// let tree = ksurv_render::png::parse_svg(r#"<svg xmlns="http://www.w3.org/2000/svg" width="4" height="3"/>"#).unwrap();
/// assert_eq!(tree.size().width(), 4.0);
/// assert!(ksurv_render::png::parse_svg("<svg").is_err());
/// ```
pub fn parse_svg(svg: &str) -> Result<usvg::Tree, RenderError> {
    usvg::Tree::from_str(svg, &usvg_options()).map_err(|e| RenderError::Svg(e.to_string()))
}

/// Rasterises SVG text to PNG bytes at its own size (1 SVG unit = 1 pixel), on white.
///
/// Fails on text that is not SVG, and on pictures of zero or more than [`MAX_PIXELS`] pixels.
///
/// ```
/// let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="20" height="10"><text x="1" y="9" font-size="8">ok</text></svg>"##;
/// let png = ksurv_render::svg_to_png(svg).unwrap();
/// assert_eq!(&png[1..4], b"PNG");
/// ```
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, RenderError> {
    let tree = parse_svg(svg)?;
    let size = tree.size().to_int_size();
    let (w, h) = (size.width() as u64, size.height() as u64);
    if w == 0 || h == 0 || w.saturating_mul(h) > MAX_PIXELS {
        return Err(RenderError::Size {
            width: w,
            height: h,
            limit: MAX_PIXELS,
        });
    }
    let mut pixmap =
        tiny_skia::Pixmap::new(size.width(), size.height()).ok_or(RenderError::Size {
            width: w,
            height: h,
            limit: MAX_PIXELS,
        })?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| RenderError::Png(e.to_string()))
}

/// Rasterises SVG text and writes the PNG to `path`.
pub fn write_png(svg: &str, path: &Path) -> Result<(), RenderError> {
    let bytes = svg_to_png(svg)?;
    std::fs::write(path, bytes).map_err(|source| RenderError::Io {
        file: path.display().to_string(),
        source,
    })
}
