//! The map's YAML file: a flat subset of YAML parsed into [`RosYaml`].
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
//! # Why not a YAML crate
//!
//! yaml-rust2 0.13 and saphyr 0.3 (both MSRV 1.85, so usable) parse all of YAML 1.2. The
//! subset is written here because, measured with yaml-rust2 0.13.2:
//!
//! * **limits**: its loader expands aliases by copying, so a 360-byte file of seven nested
//!   `&a [*b, *b, ...]` levels became 5.4 million nodes and 1.1 GB of memory in 1.4 s, and a
//!   468-byte file of nine levels (81 times as many nodes) did not complete: far past what
//!   [`MAX_YAML_BYTES`] is meant to bound;
//! * **error messages**: a YAML error names a byte and column (`while parsing a flow
//!   sequence, expected ',' or ']' at byte 47 line 4 column 1`) rather than the key, and
//!   `image:m.pgm` parses as one string, not as a missing space after a key.
//!
//! The subset is all that `map_saver` writes, and every error here names the line or the key.

use crate::error::excerpt;
use crate::{Error, Result};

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
