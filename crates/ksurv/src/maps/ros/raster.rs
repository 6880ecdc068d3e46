//! The map's image: PGM and PNG files decoded into a [`Raster`] of samples.
//!
//! PGM (`P5` binary and `P2` plain, `maxval` 1..=65535, 16-bit samples big-endian) and PNG (grey,
//! grey + alpha, RGB, RGBA, palette, any bit depth; palette and low bit depths are expanded). The
//! format is decided by the file's magic bytes. A header is checked against the data before
//! anything is allocated from it: a PGM must hold `width · height · bytes per sample` bytes of
//! pixels, a PNG's decoded size must be reachable from its compressed size, and no map may have
//! more than [`MAX_CELLS`] cells.
//!
//! # Why not the `image` crate
//!
//! `image` 0.25.10 (MSRV 1.88, so usable) decodes both formats. The decoders stay here
//! because, measured with its `pnm` and `png` features:
//!
//! * **it accepts what ksurv refuses**: a P5 sample above `maxval` (255 with `maxval` 100) is
//!   decoded, not reported;
//! * **it rescales**: samples of `maxval` 1000 become 16-bit values (1 → 66), so a threshold
//!   would be compared with a rounded shade, not `v / maxval`;
//! * **error messages**: truncated pixels give `failed to fill whole buffer` and a huge header
//!   `Memory limit exceeded`, where ksurv says how many bytes the header needs and which limit
//!   was passed.
//!
//! PNG decoding itself is the `png` crate's; only the header checks and the conversion to
//! samples are written here.

use crate::maps::MAX_CELLS;
use crate::{Error, Result};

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
