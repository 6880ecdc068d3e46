//! ROS `map_server` occupancy maps: a small YAML file plus a PGM or PNG image.
//!
//! Robots in ROS navigate on such maps, so ksurv reads them as they are saved by `map_saver`
//! (ROS 1 `map_server`, ROS 2 `nav2_map_server`). Every free cell becomes a grid vertex, with the
//! same 4- or 8-neighbourhood as MovingAI grids ([`super::grid::build`]); coordinates are world
//! metres, y up: the centre of the cell in image column `x`, row `y` (from the top) is
//! `origin + resolution · (x + ½, H − y − ½)`.
//!
//! # The YAML file
//!
//! A flat mapping, read by a small parser of its own (no YAML dependency): one `key: value` per
//! line, `#` comments, plain, `'single'` or `"double"` quoted scalars, and `origin` as a flow
//! (`[x, y, yaw]`) or block (`- x` lines) sequence. Keys:
//!
//! | key | meaning | required |
//! |---|---|---|
//! | `image` | image path, relative to the YAML file's directory (or absolute) | yes |
//! | `resolution` | metres per cell, finite and positive | yes |
//! | `origin` | `[x, y, yaw]`: world pose of the lower-left pixel; all finite. `yaw` is checked but ignored, as in most of the ROS navigation stack | yes |
//! | `occupied_thresh`, `free_thresh` | probabilities in `[0, 1]`, `free_thresh ≤ occupied_thresh` | yes |
//! | `negate` | `0`/`1` or `true`/`false` | no (`0`) |
//! | `mode` | `trinary`, `scale` or `raw` | no (`trinary`) |
//!
//! Any other key, a repeated key or a malformed value is an error naming the file and the key.
//!
//! # Which cells are free
//!
//! Samples are scaled to `[0, 1]` by the image's maximum value (PGM `maxval`, 255 or 65535 for
//! PNG). Grey images count as three equal colour channels, and the pixel's *shade* is the mean of
//! its channels, as in `map_server`:
//!
//! * **trinary** (default): shade = mean of R, G, B and, when the image has alpha, the alpha
//!   channel too (map_server averages alpha in, in this mode only). Occupancy
//!   `p = 1 − shade` (`p = shade` when `negate`), so for an 8-bit grey value `v`,
//!   `p = (255 − v) / 255`. The cell is free iff `p < free_thresh` (and not `p > occupied_thresh`).
//! * **scale**: shade = mean of R, G, B; a pixel that is not fully opaque is unknown (as in
//!   `nav2_map_server`); otherwise free iff `p < free_thresh`, as above.
//! * **raw**: the value `v = round(255 · shade)` is written to the occupancy grid as it is
//!   (`negate` is ignored, as in `nav2_map_server`): `0..=100` is an occupancy percentage, larger
//!   values are unknown. ksurv takes a cell as free iff `v ≤ 100` and `v / 100 < free_thresh`.
//!
//! Unknown and occupied cells are blocked.
//!
//! # Images
//!
//! PGM (`P5` binary and `P2` plain, `maxval` 1..=65535, 16-bit samples big-endian) and PNG (grey,
//! grey + alpha, RGB, RGBA, palette, any bit depth; palette and low bit depths are expanded). The
//! format is decided by the file's magic bytes. A header is checked against the data before
//! anything is allocated from it: a PGM must hold `width · height · bytes per sample` bytes of
//! pixels, a PNG's decoded size must be reachable from its compressed size, and no map may have
//! more than [`MAX_CELLS`] cells.

use super::grid::{self, GridFrame};
use super::{Map, MAX_CELLS};
use crate::error::excerpt;
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// Largest accepted YAML file, in bytes.
pub const MAX_YAML_BYTES: u64 = 1 << 20;

/// How image values become occupancy (the YAML `mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Free, occupied or unknown by the two thresholds (the default).
    Trinary,
    /// Like trinary, with intermediate values scaled; non-opaque pixels are unknown.
    Scale,
    /// The value is the occupancy percentage itself.
    Raw,
}

/// The parsed YAML metadata of a ROS map.
#[derive(Debug, Clone, PartialEq)]
pub struct RosYaml {
    /// The image path exactly as written in the YAML file.
    pub image: String,
    /// Metres per cell.
    pub resolution: f64,
    /// World pose `[x, y, yaw]` of the image's lower-left corner (yaw is not used).
    pub origin: [f64; 3],
    /// Dark pixels are free instead of occupied.
    pub negate: bool,
    /// Occupancy above which a cell is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free.
    pub free_thresh: f64,
    /// Interpretation of the pixel values.
    pub mode: Mode,
}

/// A decoded image: `channels` samples per pixel, row-major from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA).
    pub channels: usize,
    /// The largest sample value (full intensity, fully opaque).
    pub max: u16,
    /// `width · height · channels` samples.
    pub samples: Vec<u16>,
}

/// Loads a ROS `map_server` map: the YAML file at `path` and the image it names.
///
/// `neighborhood` is 4 or 8 (diagonals never cut a blocked corner). Vertices are the free cells,
/// numbered row-major from the top-left of the image; see the module documentation for the
/// exact rules.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("ksurv-ros-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// // 3x2 image: white (free), black (occupied), grey 205 (unknown) on the top row.
/// std::fs::write(dir.join("m.pgm"), b"P2 3 2 255\n254 0 205\n254 254 254\n").unwrap();
/// std::fs::write(dir.join("m.yaml"), "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\n\
///     negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
/// let map = ksurv::maps::ros::load_ros(&dir.join("m.yaml"), 4).unwrap();
/// assert_eq!(map.graph.num_vertices(), 4);
/// assert_eq!(map.graph.num_edges(), 3);
/// assert_eq!(map.graph.coord(0), [-0.75, 2.75]); // top-left cell centre, y up
/// assert_eq!(map.graph.edge_length(0, 1), Some(0.5));
/// ```
pub fn load_ros(path: &Path, neighborhood: u8) -> Result<Map> {
    let label = path.display().to_string();
    if neighborhood != 4 && neighborhood != 8 {
        return Err(Error::input(
            &label,
            "neighborhood",
            format!("{neighborhood} must be 4 or 8"),
        ));
    }
    let bytes = super::read_limited(path, MAX_YAML_BYTES)?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| Error::input(&label, "", format!("not UTF-8 text: {e}")))?;
    let yaml = parse_yaml(text, &label)?;
    let image_path = image_path(path, &yaml.image);
    let image_label = image_path.display().to_string();
    let limit = (MAX_CELLS as u64) * 8 + (1 << 16);
    let data = match std::fs::metadata(&image_path) {
        Ok(m) if m.is_dir() => {
            return Err(Error::input(
                &label,
                "image",
                format!("`{}` ({image_label}) is not a file", yaml.image),
            ))
        }
        Ok(_) => super::read_limited(&image_path, limit)?,
        Err(e) => {
            return Err(Error::input(
                &label,
                "image",
                format!("cannot read `{}` ({image_label}): {e}", yaml.image),
            ))
        }
    };
    let raster = decode_image(&data, &image_label)?;
    let passable = free_mask(&raster, &yaml);
    let frame = GridFrame::World {
        resolution: yaml.resolution,
        origin: [yaml.origin[0], yaml.origin[1]],
    };
    grid::build(raster.width, raster.height, &passable, neighborhood, frame)
}

fn image_path(yaml_path: &Path, image: &str) -> PathBuf {
    let p = Path::new(image);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        yaml_path.parent().unwrap_or(Path::new("")).join(p)
    }
}

/// Parses the YAML text of a ROS map; `label` names the file in errors.
///
/// ```
/// use ksurv::maps::ros::{parse_yaml, Mode};
/// let y = parse_yaml("image: map.pgm  # saved\nresolution: 0.05\norigin: [-10, -10.5, 0]\n\
///                     occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n", "m.yaml").unwrap();
/// assert_eq!((y.image.as_str(), y.resolution, y.origin, y.negate, y.mode), ("map.pgm", 0.05, [-10.0, -10.5, 0.0], false, Mode::Scale));
/// let e = parse_yaml("image: a.pgm\nresolution: -1\n", "m.yaml").unwrap_err();
/// assert_eq!(e.to_string(), "m.yaml: resolution: -1 must be a finite positive number of metres per cell");
/// ```
pub fn parse_yaml(text: &str, label: &str) -> Result<RosYaml> {
    let entries = parse_flat_yaml(text, label)?;
    let mut image = None;
    let mut resolution = None;
    let mut origin = None;
    let mut negate = None;
    let mut occupied = None;
    let mut free = None;
    let mut mode = None;
    for (line, key, value) in &entries {
        let err = |msg: String| Error::input(label, key, msg);
        if key != "origin" && matches!(value, Value::List(_)) {
            return Err(err("must be a single value, not a list".into()));
        }
        let scalar = match value {
            Value::Scalar(s) => Some(s.as_str()),
            Value::List(_) => None,
        };
        match key.as_str() {
            "image" => {
                let s = scalar.unwrap_or_default();
                if s.is_empty() {
                    return Err(err("must name the image file".into()));
                }
                image = Some(s.to_string());
            }
            "resolution" => {
                let r = number(scalar.unwrap_or_default(), label, key)?;
                if r <= 0.0 {
                    return Err(err(format!("{r} must be a finite positive number of metres per cell")));
                }
                resolution = Some(r);
            }
            "origin" => {
                let Value::List(items) = value else {
                    return Err(err("must be a list [x, y, yaw]".into()));
                };
                if items.len() != 3 {
                    return Err(err(format!("has {} values, expected 3: [x, y, yaw]", items.len())));
                }
                let mut o = [0.0; 3];
                for (slot, item) in o.iter_mut().zip(items) {
                    *slot = number(item, label, key)?;
                }
                origin = Some(o);
            }
            "negate" => {
                negate = Some(match scalar.unwrap_or_default() {
                    "0" | "false" | "False" | "FALSE" => false,
                    "1" | "true" | "True" | "TRUE" => true,
                    other => return Err(err(format!("`{other}` must be 0, 1, true or false"))),
                })
            }
            "occupied_thresh" | "free_thresh" => {
                let t = number(scalar.unwrap_or_default(), label, key)?;
                if !(0.0..=1.0).contains(&t) {
                    return Err(err(format!("{t} is outside [0, 1]")));
                }
                if key == "free_thresh" { free = Some(t) } else { occupied = Some(t) }
            }
            "mode" => {
                mode = Some(match scalar.unwrap_or_default() {
                    "trinary" => Mode::Trinary,
                    "scale" => Mode::Scale,
                    "raw" => Mode::Raw,
                    other => return Err(err(format!("`{other}` must be trinary, scale or raw"))),
                })
            }
            other => {
                return Err(Error::input(
                    label,
                    format!("line {line}"),
                    format!(
                        "unknown key `{other}` (expected image, resolution, origin, negate, occupied_thresh, free_thresh, mode)"
                    ),
                ))
            }
        }
    }
    let missing = |k: &str| Error::input(label, k, "missing required key");
    let yaml = RosYaml {
        image: image.ok_or_else(|| missing("image"))?,
        resolution: resolution.ok_or_else(|| missing("resolution"))?,
        origin: origin.ok_or_else(|| missing("origin"))?,
        negate: negate.unwrap_or(false),
        occupied_thresh: occupied.ok_or_else(|| missing("occupied_thresh"))?,
        free_thresh: free.ok_or_else(|| missing("free_thresh"))?,
        mode: mode.unwrap_or(Mode::Trinary),
    };
    if yaml.free_thresh > yaml.occupied_thresh {
        return Err(Error::input(
            label,
            "free_thresh",
            format!(
                "{} is above occupied_thresh {}",
                yaml.free_thresh, yaml.occupied_thresh
            ),
        ));
    }
    Ok(yaml)
}

fn number(s: &str, label: &str, key: &str) -> Result<f64> {
    let x: f64 = s
        .parse()
        .map_err(|_| Error::input(label, key, format!("`{s}` is not a number")))?;
    if !x.is_finite() {
        return Err(Error::input(
            label,
            key,
            format!("{s} is not a finite number"),
        ));
    }
    Ok(x)
}

/// A YAML value of the flat subset.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    Scalar(String),
    List(Vec<String>),
}

/// Splits flat YAML into `(line, key, value)` entries; rejects repeated keys and nesting.
fn parse_flat_yaml(text: &str, label: &str) -> Result<Vec<(usize, String, Value)>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out: Vec<(usize, String, Value)> = Vec::new();
    // Set while the previous key had an empty value: block sequence items may follow.
    let mut open_block: Option<usize> = None;
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let at = |msg: String| Error::input(label, format!("line {n}"), msg);
        let content = strip_comment(raw).map_err(|m| at(m.into()))?;
        let trimmed = content.trim();
        if trimmed.is_empty() || (out.is_empty() && trimmed == "---") {
            continue;
        }
        if trimmed == "..." {
            break;
        }
        let indented = content.starts_with([' ', '\t']);
        if let Some(item) = trimmed
            .strip_prefix('-')
            .filter(|r| r.is_empty() || r.starts_with([' ', '\t']))
        {
            let Some(idx) = open_block else {
                return Err(at(
                    "a list item `- ...` must follow a key with an empty value".into(),
                ));
            };
            let item = unquote(item.trim()).map_err(|m| at(m.into()))?;
            match &mut out[idx].2 {
                Value::List(items) => items.push(item),
                v => *v = Value::List(vec![item]),
            }
            continue;
        }
        if indented {
            return Err(at(format!(
                "unexpected indented line `{}`: the map YAML is a flat list of keys",
                excerpt(trimmed)
            )));
        }
        open_block = None;
        let Some((key, value)) = trimmed.split_once(':') else {
            return Err(at(format!(
                "`{}` is not a `key: value` line",
                excerpt(trimmed)
            )));
        };
        let key = key.trim();
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(at(format!("`{}` is not a valid key", excerpt(key))));
        }
        if !value.is_empty() && !value.starts_with([' ', '\t']) {
            return Err(at(format!(
                "`{}`: a space must follow the `:`",
                excerpt(trimmed)
            )));
        }
        if let Some((first, ..)) = out.iter().find(|e| e.1 == key) {
            return Err(at(format!("key `{key}` repeats line {first}")));
        }
        let value = value.trim();
        let value = if value.is_empty() {
            open_block = Some(out.len());
            Value::Scalar(String::new())
        } else if let Some(inner) = value.strip_prefix('[') {
            let inner = inner
                .strip_suffix(']')
                .ok_or_else(|| at(format!("unterminated list `{}`", excerpt(value))))?;
            let items = if inner.trim().is_empty() {
                Vec::new()
            } else {
                inner
                    .split(',')
                    .map(|s| unquote(s.trim()))
                    .collect::<std::result::Result<_, _>>()
                    .map_err(|m| at(m.into()))?
            };
            Value::List(items)
        } else if value.starts_with(['{', '&', '*', '!', '|', '>']) {
            return Err(at(format!(
                "`{}`: only plain or quoted values and [lists] are supported",
                excerpt(value)
            )));
        } else {
            Value::Scalar(unquote(value).map_err(|m| at(m.into()))?)
        };
        out.push((n, key.to_string(), value));
    }
    Ok(out)
}

/// Removes a `#` comment (one at the line start or after whitespace, outside quotes).
fn strip_comment(line: &str) -> std::result::Result<&str, &'static str> {
    let mut quote: Option<char> = None;
    let mut prev_space = true;
    for (i, c) in line.char_indices() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '"' || c == '\'' => quote = Some(c),
            None if c == '#' && prev_space => return Ok(&line[..i]),
            None => {}
        }
        prev_space = c == ' ' || c == '\t';
    }
    if quote.is_some() {
        return Err("unterminated quoted value");
    }
    Ok(line)
}

/// Unquotes a scalar: `'it''s'`, `"a\"b"` or plain.
fn unquote(s: &str) -> std::result::Result<String, &'static str> {
    if let Some(inner) = s.strip_prefix('\'') {
        let inner = inner
            .strip_suffix('\'')
            .ok_or("unterminated 'quoted' value")?;
        if inner.replace("''", "").contains('\'') {
            return Err("stray ' inside a 'quoted' value");
        }
        return Ok(inner.replace("''", "'"));
    }
    if let Some(inner) = s.strip_prefix('"') {
        let inner = inner
            .strip_suffix('"')
            .ok_or("unterminated \"quoted\" value")?;
        let mut out = String::with_capacity(inner.len());
        let mut chars = inner.chars();
        while let Some(c) = chars.next() {
            match c {
                '\\' => match chars.next() {
                    Some('\\') => out.push('\\'),
                    Some('"') => out.push('"'),
                    Some('/') => out.push('/'),
                    Some('t') => out.push('\t'),
                    Some('n') => out.push('\n'),
                    _ => return Err("unsupported escape in a \"quoted\" value"),
                },
                '"' => return Err("stray \" inside a \"quoted\" value"),
                c => out.push(c),
            }
        }
        return Ok(out);
    }
    if s.starts_with(['"', '\'']) || s.ends_with(['"', '\'']) {
        return Err("badly quoted value");
    }
    Ok(s.to_string())
}

/// Decodes a PGM or PNG image, deciding the format from its magic bytes; `label` names it.
///
/// ```
/// let r = ksurv::maps::ros::decode_image(b"P5 2 1 255\n\x00\xfe", "a.pgm").unwrap();
/// assert_eq!((r.width, r.height, r.channels, r.max, r.samples), (2, 1, 1, 255, vec![0, 254]));
/// assert!(ksurv::maps::ros::decode_image(b"P5 2000000000 2000000000 255\n", "a.pgm").is_err());
/// ```
pub fn decode_image(data: &[u8], label: &str) -> Result<Raster> {
    if data.starts_with(b"\x89PNG\r\n\x1a\n") {
        decode_png(data, label)
    } else if data.starts_with(b"P5") || data.starts_with(b"P2") {
        decode_pgm(data, label)
    } else {
        let what = match data.get(..2) {
            Some(b"P1" | b"P4") => "a PBM bitmap",
            Some(b"P3" | b"P6") => "a PPM colour image",
            Some(b"BM") => "a BMP image",
            Some([0xff, 0xd8]) => "a JPEG image",
            _ if data.is_empty() => "an empty file",
            _ => "not a PGM or PNG image",
        };
        Err(Error::input(
            label,
            "",
            format!("{what}: ROS maps must be PGM (P5, P2) or PNG"),
        ))
    }
}

/// Decodes a PGM image (`P5` binary or `P2` plain); see [`decode_image`].
pub fn decode_pgm(data: &[u8], label: &str) -> Result<Raster> {
    let plain = data.starts_with(b"P2");
    if !plain && !data.starts_with(b"P5") {
        return Err(Error::input(
            label,
            "header",
            "not a PGM file (no P5 or P2 magic)",
        ));
    }
    let mut pos = 2;
    let mut header = [0u64; 3];
    for (slot, name) in header.iter_mut().zip(["width", "height", "maxval"]) {
        let (value, next) = pgm_number(data, pos, label, name)?;
        *slot = value;
        pos = next;
    }
    let [w, h, maxval] = header;
    if w == 0 || h == 0 {
        return Err(Error::input(
            label,
            "header",
            format!("{w}x{h} image is empty"),
        ));
    }
    if maxval == 0 || maxval > 65535 {
        return Err(Error::input(
            label,
            "header",
            format!("maxval {maxval} is outside 1..=65535"),
        ));
    }
    let cells = w
        .checked_mul(h)
        .filter(|&c| c <= MAX_CELLS as u64)
        .ok_or_else(|| {
            Error::input(
                label,
                "header",
                format!("{w}x{h} cells exceed the limit of {MAX_CELLS}: too large to be a map"),
            )
        })? as usize;
    let (width, height, max) = (w as usize, h as usize, maxval as u16);
    // Exactly one whitespace byte separates the header from the raster.
    if !data.get(pos).is_some_and(u8::is_ascii_whitespace) {
        return Err(Error::input(
            label,
            "header",
            "missing whitespace after maxval",
        ));
    }
    pos += 1;
    let body = &data[pos..];
    let bps = if maxval < 256 { 1 } else { 2 };
    let mut samples = Vec::new();
    if plain {
        // Every sample takes at least two bytes (a digit and a separator), bar the last.
        if body.len() + 1 < cells * 2 {
            return Err(Error::input(
                label,
                "pixel data",
                format!(
                    "header says {width}x{height} samples but only {} bytes follow",
                    body.len()
                ),
            ));
        }
        samples.reserve_exact(cells);
        let mut p = pos;
        for i in 0..cells {
            let (v, next) = pgm_number(data, p, label, "pixel data").map_err(|_| {
                Error::input(
                    label,
                    "pixel data",
                    format!("sample {i} of {cells} is missing or not a number"),
                )
            })?;
            if v > maxval {
                return Err(Error::input(
                    label,
                    "pixel data",
                    format!("sample {i} is {v}, above maxval {maxval}"),
                ));
            }
            samples.push(v as u16);
            p = next;
        }
    } else {
        let need = cells * bps;
        if body.len() < need {
            return Err(Error::input(
                label,
                "pixel data",
                format!(
                    "header says {width}x{height} pixels ({need} bytes) but only {} bytes follow",
                    body.len()
                ),
            ));
        }
        samples.reserve_exact(cells);
        if bps == 1 {
            samples.extend(body[..need].iter().map(|&b| u16::from(b)));
        } else {
            samples.extend(
                body[..need]
                    .chunks_exact(2)
                    .map(|c| u16::from_be_bytes([c[0], c[1]])),
            );
        }
        if let Some(i) = samples.iter().position(|&v| v > max) {
            return Err(Error::input(
                label,
                "pixel data",
                format!("sample {i} is {}, above maxval {maxval}", samples[i]),
            ));
        }
    }
    Ok(Raster {
        width,
        height,
        channels: 1,
        max,
        samples,
    })
}

/// Reads one header number after whitespace and `#` comments; returns it and the position after it.
fn pgm_number(data: &[u8], mut pos: usize, label: &str, name: &str) -> Result<(u64, usize)> {
    loop {
        match data.get(pos) {
            Some(c) if c.is_ascii_whitespace() => pos += 1,
            Some(b'#') => {
                while data.get(pos).is_some_and(|&c| c != b'\n' && c != b'\r') {
                    pos += 1;
                }
            }
            _ => break,
        }
    }
    let start = pos;
    let mut value: u64 = 0;
    while let Some(&c) = data.get(pos).filter(|c| c.is_ascii_digit()) {
        value = value
            .checked_mul(10)
            .and_then(|v| v.checked_add(u64::from(c - b'0')))
            .ok_or_else(|| Error::input(label, "header", format!("{name} is too large")))?;
        pos += 1;
    }
    if pos == start {
        let found = match data.get(pos) {
            None => "the end of the file".to_string(),
            Some(c) => format!("byte {c:#04x}"),
        };
        return Err(Error::input(
            label,
            "header",
            format!("expected {name}, found {found}"),
        ));
    }
    Ok((value, pos))
}

/// Decodes a PNG image (any colour type and bit depth); see [`decode_image`].
pub fn decode_png(data: &[u8], label: &str) -> Result<Raster> {
    let bad = |e: png::DecodingError| Error::input(label, "", format!("invalid PNG: {e}"));
    // Deflate expands at most about 1032:1, so the decoded image can be no larger than this.
    let reachable = (data.len() as u64)
        .saturating_mul(1032)
        .saturating_add(1 << 16);
    let budget = reachable.min((MAX_CELLS as u64) * 8 + (1 << 20)) as usize;
    let mut decoder =
        png::Decoder::new_with_limits(std::io::Cursor::new(data), png::Limits { bytes: budget });
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(bad)?;
    let (w, h) = reader.info().size();
    let (width, height) = (w as usize, h as usize);
    if width == 0 || height == 0 {
        return Err(Error::input(
            label,
            "header",
            format!("{width}x{height} image is empty"),
        ));
    }
    if width.saturating_mul(height) > MAX_CELLS {
        return Err(Error::input(
            label,
            "header",
            format!(
                "{width}x{height} cells exceed the limit of {MAX_CELLS}: too large to be a map"
            ),
        ));
    }
    let (color, depth) = reader.output_color_type();
    let channels = match color {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => {
            return Err(Error::input(
                label,
                "header",
                "palette image was not expanded",
            ))
        }
    };
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| Error::input(label, "header", "image too large"))?;
    if size as u64 > reachable {
        return Err(Error::input(
            label,
            "header",
            format!(
                "header says {width}x{height} pixels, more than {} compressed bytes can hold",
                data.len()
            ),
        ));
    }
    let mut buf = vec![0u8; size];
    let frame = reader.next_frame(&mut buf).map_err(bad)?;
    buf.truncate(frame.buffer_size());
    reader.finish().map_err(bad)?;
    let (max, samples): (u16, Vec<u16>) = match depth {
        png::BitDepth::Sixteen => (
            65535,
            buf.chunks_exact(2)
                .map(|c| u16::from_be_bytes([c[0], c[1]]))
                .collect(),
        ),
        png::BitDepth::Eight => (255, buf.iter().map(|&b| u16::from(b)).collect()),
        d => {
            return Err(Error::input(
                label,
                "header",
                format!("unexpected bit depth {d:?} after expansion"),
            ))
        }
    };
    if samples.len() != width * height * channels {
        return Err(Error::input(
            label,
            "pixel data",
            "decoded size does not match the header",
        ));
    }
    Ok(Raster {
        width,
        height,
        channels,
        max,
        samples,
    })
}

/// The free cells of an image under the YAML's rules (row-major); see the module documentation.
///
/// ```
/// use ksurv::maps::ros::{free_mask, parse_yaml, Raster};
/// let yaml = parse_yaml("image: x\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n", "y").unwrap();
/// let img = Raster { width: 3, height: 1, channels: 1, max: 255, samples: vec![254, 205, 0] };
/// assert_eq!(free_mask(&img, &yaml), vec![true, false, false]);
/// let negated = ksurv::maps::ros::RosYaml { negate: true, ..yaml };
/// assert_eq!(free_mask(&img, &negated), vec![false, false, true]);
/// ```
pub fn free_mask(raster: &Raster, yaml: &RosYaml) -> Vec<bool> {
    let ch = raster.channels.max(1);
    let max = f64::from(raster.max.max(1));
    let has_alpha = ch == 2 || ch == 4;
    let colours = if has_alpha { ch - 1 } else { ch };
    raster
        .samples
        .chunks_exact(ch)
        .map(|px| {
            // Grey counts as three equal colour channels, as map_server's image loaders expand it.
            let colour_sum: f64 = if colours == 1 {
                3.0 * f64::from(px[0])
            } else {
                px[..3].iter().map(|&v| f64::from(v)).sum()
            };
            let alpha = has_alpha.then(|| f64::from(px[ch - 1]));
            match yaml.mode {
                Mode::Raw => {
                    let v = (255.0 * colour_sum / (3.0 * max)).round();
                    v <= 100.0 && v / 100.0 < yaml.free_thresh
                }
                Mode::Trinary | Mode::Scale => {
                    let shade = match (yaml.mode, alpha) {
                        (Mode::Trinary, Some(a)) => (colour_sum + a) / (4.0 * max),
                        (Mode::Scale, Some(a)) if a < max => return false,
                        _ => colour_sum / (3.0 * max),
                    };
                    let occ = if yaml.negate { shade } else { 1.0 - shade };
                    occ < yaml.free_thresh && occ <= yaml.occupied_thresh
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn yaml(mode: &str) -> RosYaml {
        parse_yaml(
            &format!("image: x\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.25\nmode: {mode}\n"),
            "t",
        )
        .unwrap()
    }

    #[test]
    fn yaml_forms() {
        let y = parse_yaml(
            "---\n# map\nimage: \"my map.pgm\"\nresolution: 5e-2\norigin:\n  - 1\n  - -2.5\n  - 0.1\nnegate: true\n\
             occupied_thresh: '0.7'\nfree_thresh: 0.2 # comment\n",
            "t",
        )
        .unwrap();
        assert_eq!(y.image, "my map.pgm");
        assert_eq!(y.resolution, 0.05);
        assert_eq!(y.origin, [1.0, -2.5, 0.1]);
        assert!(y.negate);
        assert_eq!(
            (y.occupied_thresh, y.free_thresh, y.mode),
            (0.7, 0.2, Mode::Trinary)
        );
        let y = parse_yaml(
            "image: a#b.pgm\nresolution: 1\norigin: [0,0,0]\noccupied_thresh: 1\nfree_thresh: 0\n",
            "t",
        )
        .unwrap();
        assert_eq!(y.image, "a#b.pgm");
    }

    #[test]
    fn yaml_errors_name_the_key() {
        let base = "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let cases = [
            (
                "resolution: 0.05",
                "resolution: nan",
                "resolution: nan is not a finite number",
            ),
            (
                "resolution: 0.05",
                "resolution: 0",
                "resolution: 0 must be a finite positive",
            ),
            (
                "resolution: 0.05",
                "resolution: .05m",
                "resolution: `.05m` is not a number",
            ),
            (
                "origin: [0, 0, 0]",
                "origin: [0, 0]",
                "origin: has 2 values",
            ),
            (
                "origin: [0, 0, 0]",
                "origin: [0, inf, 0]",
                "origin: inf is not a finite number",
            ),
            (
                "origin: [0, 0, 0]",
                "origin: [0, 0, 0",
                "line 3: unterminated list",
            ),
            ("origin: [0, 0, 0]", "origin: 0", "origin: must be a list"),
            (
                "free_thresh: 0.196",
                "free_thresh: 1.5",
                "free_thresh: 1.5 is outside [0, 1]",
            ),
            (
                "free_thresh: 0.196",
                "free_thresh: 0.9",
                "free_thresh: 0.9 is above occupied_thresh 0.65",
            ),
            (
                "free_thresh: 0.196",
                "free_tresh: 0.196",
                "line 5: unknown key `free_tresh`",
            ),
            (
                "free_thresh: 0.196",
                "",
                "free_thresh: missing required key",
            ),
            (
                "image: m.pgm",
                "image: ''",
                "image: must name the image file",
            ),
            (
                "image: m.pgm",
                "image: [a, b]",
                "image: must be a single value",
            ),
            ("image: m.pgm", "image: \"m.pgm", "line 1: unterminated"),
            (
                "image: m.pgm",
                "image:m.pgm",
                "line 1: `image:m.pgm`: a space must follow",
            ),
            (
                "image: m.pgm",
                "image: m.pgm\nimage: n.pgm",
                "line 2: key `image` repeats line 1",
            ),
            (
                "image: m.pgm",
                "image: m.pgm\nmode: fancy",
                "mode: `fancy` must be trinary, scale or raw",
            ),
            (
                "image: m.pgm",
                "image: m.pgm\nnegate: 2",
                "negate: `2` must be 0, 1, true or false",
            ),
            (
                "image: m.pgm",
                "image: m.pgm\n  nested: 1",
                "line 2: unexpected indented line",
            ),
            ("image: m.pgm", "image: m.pgm\n- 1", "line 2: a list item"),
            (
                "image: m.pgm",
                "image: {a: 1}",
                "only plain or quoted values",
            ),
        ];
        for (from, to, want) in cases {
            let text = base.replace(from, to);
            let e = parse_yaml(&text, "m.yaml").expect_err(to).to_string();
            assert!(
                e.starts_with("m.yaml: ") && e.contains(want),
                "{to:?}: got `{e}`, want `{want}`"
            );
        }
    }

    #[test]
    fn pgm_variants() {
        let r = decode_pgm(b"P2\n# c\n2 2\n# c2\n65535\n0 65535\n32768 1\n", "t").unwrap();
        assert_eq!(
            (r.max, r.samples.clone()),
            (65535, vec![0, 65535, 32768, 1])
        );
        let r = decode_pgm(b"P5 2 1 1000\n\x03\xe8\x00\x01", "t").unwrap();
        assert_eq!(r.samples, vec![1000, 1]);
        for (bad, want) in [
            (&b"P5 2 1 255\n\x00"[..], "only 1 bytes follow"),
            (b"P5 2 1 100\n\x00\xff", "above maxval"),
            (b"P5 0 1 255\n", "is empty"),
            (b"P5 1 1 70000\n\x00", "maxval 70000"),
            (b"P5 1 1 255", "missing whitespace"),
            (b"P5 1 x 255\n\x00", "expected height"),
            (
                b"P2 2 1 255\n1",
                "header says 2x1 samples but only 1 bytes follow",
            ),
            (b"P2 2 1 255\n1 x", "sample 1 of 2 is missing"),
            (b"P5 99999999999999999999999 1 255\n", "width is too large"),
            (b"P5 70000 70000 255\n\x00", "exceed the limit"),
        ] {
            let e = decode_pgm(bad, "t").unwrap_err().to_string();
            assert!(e.contains(want), "{:?}: {e}", String::from_utf8_lossy(bad));
        }
    }

    #[test]
    fn modes_and_alpha() {
        // RGBA pixels: opaque white, half-transparent white, opaque black.
        let img = Raster {
            width: 3,
            height: 1,
            channels: 4,
            max: 255,
            samples: vec![255, 255, 255, 255, 255, 255, 255, 128, 0, 0, 0, 255],
        };
        // Trinary averages alpha in: (3*255 + 128)/4 = 223.25 -> occ 0.1245 < 0.25: free.
        assert_eq!(free_mask(&img, &yaml("trinary")), vec![true, true, false]);
        // Scale: non-opaque pixels are unknown.
        assert_eq!(free_mask(&img, &yaml("scale")), vec![true, false, false]);
        // Raw: the value itself is the occupancy percentage: 255 is unknown, 0 is free.
        assert_eq!(free_mask(&img, &yaml("raw")), vec![false, false, true]);
        let grey = Raster {
            width: 4,
            height: 1,
            channels: 1,
            max: 255,
            samples: vec![0, 24, 25, 101],
        };
        // Raw with free_thresh 0.25: 24 % free, 25 % not, 101 unknown.
        assert_eq!(
            free_mask(&grey, &yaml("raw")),
            vec![true, true, false, false]
        );
        let ga = Raster {
            width: 1,
            height: 1,
            channels: 2,
            max: 65535,
            samples: vec![65535, 0],
        };
        // Grey + alpha in trinary: (3*1 + 0)/4 = 0.75 shade -> occ 0.25, not < 0.25.
        assert_eq!(free_mask(&ga, &yaml("trinary")), vec![false]);
    }
}
