//! The OSM PBF reader: frames the file's blobs itself, then decodes each with `osmpbf`.
//!
//! A PBF file is a sequence of blobs, each a 4-byte big-endian header length, a `BlobHeader`
//! message (type and data size) and the blob. Reading the framing here, before `osmpbf` sees a
//! blob, lets every structural fault be reported precisely and bounds every allocation by the
//! format's limits (64 KiB headers, 32 MiB blobs): a file that ends inside a blob or inside a
//! length prefix (which `osmpbf` alone would take for a clean end), a header larger than the
//! format allows, a first blob that is not `OSMHeader`, a required feature ksurv does not
//! implement (only `OsmSchema-V0.6` and `DenseNodes` are), string-table indices out of range,
//! delta-coded ids that overflow, and coordinates off the globe are all [`Error::Input`]s naming
//! the blob and its byte offset. Dense-node arrays (ids, latitudes, longitudes) are checked
//! before `osmpbf` decodes them: unequal lengths or overflowing deltas are "corrupt PBF".
//!
//! `osmpbf` decodes delta-coded dense nodes with plain `+=`, which panics on overflow in debug
//! builds when a corrupt blob's arithmetic overflows (release builds wrap, and the coordinate
//! check then rejects the garbage). As a last resort, element iteration of one block runs under
//! `catch_unwind`, turning such a panic into an error (the panic message still reaches stderr
//! through the default hook; a build with `panic = "abort"` would abort instead).

use super::{keep_way, RawOsm};
use crate::{Error, Result};
use osmpbf::{BlobDecode, BlobReader, PrimitiveBlock};
use std::io::Read;

/// Largest `BlobHeader`, as in the PBF format and `osmpbf`.
const MAX_HEADER: u64 = 64 * 1024;
/// Largest blob, as in the PBF format (32 MiB).
const MAX_BLOB: u64 = 32 * 1024 * 1024;
/// The required features ksurv can read.
const SUPPORTED_FEATURES: [&str; 2] = ["OsmSchema-V0.6", "DenseNodes"];

/// Reads a PBF stream; `label` names the source in errors.
pub(crate) fn read<R: Read>(mut reader: R, label: &str) -> Result<RawOsm> {
    let mut raw = RawOsm::default();
    let mut frame: Vec<u8> = Vec::new();
    let mut offset: u64 = 0;
    let mut index = 0usize;
    loop {
        let at = |msg: String| Error::input(label, format!("blob {index} at byte {offset}"), msg);
        frame.clear();
        let got = read_up_to(&mut reader, 4, &mut frame).map_err(|e| Error::io(label, e))?;
        if got == 0 {
            break;
        }
        if got < 4 {
            return Err(at(format!(
                "the file ends inside a blob's length prefix ({got} of 4 bytes): truncated"
            )));
        }
        let header_len = u64::from(u32::from_be_bytes([frame[0], frame[1], frame[2], frame[3]]));
        if header_len == 0 || header_len > MAX_HEADER {
            return Err(at(format!(
                "blob header length {header_len} is outside 1..={MAX_HEADER}: not a valid PBF file"
            )));
        }
        let got =
            read_up_to(&mut reader, header_len, &mut frame).map_err(|e| Error::io(label, e))?;
        if got < header_len {
            return Err(at(format!(
                "the file ends inside a blob header ({got} of {header_len} bytes): truncated"
            )));
        }
        let (kind, data_len) =
            blob_header(&frame[4..]).map_err(|m| at(format!("corrupt blob header: {m}")))?;
        if data_len > MAX_BLOB {
            return Err(at(format!(
                "blob of {data_len} bytes exceeds the format's limit of {MAX_BLOB}"
            )));
        }
        if index == 0 && kind != "OSMHeader" {
            return Err(at(format!(
                "the first blob is `{kind}`, not `OSMHeader`: not a valid PBF file"
            )));
        }
        let got = read_up_to(&mut reader, data_len, &mut frame).map_err(|e| Error::io(label, e))?;
        if got < data_len {
            return Err(at(format!(
                "the file ends inside a blob ({got} of {data_len} bytes): truncated"
            )));
        }
        let blob = match BlobReader::new(std::io::Cursor::new(&frame[..])).next() {
            Some(Ok(b)) => b,
            Some(Err(e)) => return Err(at(format!("corrupt blob: {e}"))),
            None => return Err(at("corrupt blob: no content".into())),
        };
        let decoded = blob
            .decode()
            .map_err(|e| at(format!("corrupt {kind} blob: {e}")))?;
        match decoded {
            BlobDecode::OsmHeader(h) => {
                if let Some(f) = h
                    .required_features()
                    .iter()
                    .find(|f| !SUPPORTED_FEATURES.contains(&f.as_str()))
                {
                    return Err(at(format!(
                        "the file requires the feature `{f}`, which ksurv does not support"
                    )));
                }
            }
            BlobDecode::OsmData(block) => {
                // `osmpbf` zips the dense-node arrays (silently dropping what does not add up)
                // and adds their deltas unchecked: check them first.
                check_dense(&frame[4 + header_len as usize..])
                    .map_err(|m| at(format!("corrupt PBF: {m}")))?;
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    collect(&block, &mut raw, label)
                }));
                match result {
                    Ok(r) => r.map_err(&at)?,
                    Err(_) => {
                        return Err(at(
                            "corrupt data block: its delta-coded values overflow".into()
                        ))
                    }
                }
            }
            BlobDecode::Unknown(_) => {}
        }
        offset += 4 + header_len + data_len;
        index += 1;
    }
    if index == 0 {
        return Err(Error::input(label, "", "the file is empty"));
    }
    Ok(raw)
}

/// Reads up to `n` bytes, appending them to `buf`; returns how many were available. Nothing is
/// allocated beyond what the stream delivers.
fn read_up_to<R: Read>(r: &mut R, n: u64, buf: &mut Vec<u8>) -> std::io::Result<u64> {
    let before = buf.len();
    r.take(n).read_to_end(buf)?;
    Ok((buf.len() - before) as u64)
}

/// Collects the nodes and highway ways of one data block. Errors are messages for the caller.
fn collect(
    block: &PrimitiveBlock,
    raw: &mut RawOsm,
    label: &str,
) -> std::result::Result<(), String> {
    let strings = block.raw_stringtable();
    let string = |i: u32| {
        strings
            .get(i as usize)
            .map(Vec::as_slice)
            .ok_or_else(|| format!("string table index {i} is out of range"))
    };
    let degrees = |nano: i64| nano as f64 / 1e9;
    let node_err = |e: Error| match e {
        Error::Input {
            location, message, ..
        } => format!("{location}{message}"),
        other => other.to_string(),
    };
    for group in block.groups() {
        for n in group.nodes() {
            raw.push_node(n.id(), degrees(n.nano_lon()), degrees(n.nano_lat()), label)
                .map_err(node_err)?;
        }
        for n in group.dense_nodes() {
            raw.push_node(n.id(), degrees(n.nano_lon()), degrees(n.nano_lat()), label)
                .map_err(node_err)?;
        }
        for w in group.ways() {
            let (mut highway, mut area_yes) = (None, false);
            for (k, v) in w.raw_tags() {
                match string(k)? {
                    b"highway" => highway = Some(string(v)?),
                    b"area" => area_yes = string(v)? == b"yes",
                    _ => {}
                }
            }
            if !keep_way(highway, area_yes) {
                continue;
            }
            let start = raw.refs.len();
            let mut id: i64 = 0;
            for &delta in w.raw_refs() {
                id = id
                    .checked_add(delta)
                    .ok_or_else(|| format!("way {}: node references overflow", w.id()))?;
                raw.push_ref(id, label).map_err(node_err)?;
            }
            raw.end_way(start, true);
        }
    }
    Ok(())
}

/// Parses a `BlobHeader` message: `(type, datasize)`.
fn blob_header(b: &[u8]) -> std::result::Result<(String, u64), String> {
    let (mut kind, mut size) = (None, None);
    let mut pos = 0;
    while pos < b.len() {
        let key = varint(b, &mut pos).ok_or("truncated field key")?;
        match (key >> 3, key & 7) {
            (field, 0) => {
                let v = varint(b, &mut pos).ok_or("truncated varint")?;
                if field == 3 {
                    size = Some(
                        u64::try_from(
                            i32::try_from(v)
                                .map_err(|_| format!("datasize {v} is not an int32"))?,
                        )
                        .map_err(|_| "negative datasize")?,
                    );
                }
            }
            (field, 2) => {
                let len = varint(b, &mut pos).ok_or("truncated length")?;
                let end = usize::try_from(len)
                    .ok()
                    .and_then(|l| pos.checked_add(l))
                    .filter(|&e| e <= b.len())
                    .ok_or("field runs past the header")?;
                if field == 1 {
                    kind = Some(
                        String::from_utf8(b[pos..end].to_vec())
                            .map_err(|_| "blob type is not UTF-8")?,
                    );
                }
                pos = end;
            }
            (_, 1) => {
                pos = pos
                    .checked_add(8)
                    .filter(|&e| e <= b.len())
                    .ok_or("truncated fixed64")?
            }
            (_, 5) => {
                pos = pos
                    .checked_add(4)
                    .filter(|&e| e <= b.len())
                    .ok_or("truncated fixed32")?
            }
            (_, wire) => return Err(format!("unknown wire type {wire}")),
        }
    }
    Ok((kind.ok_or("no blob type")?, size.ok_or("no datasize")?))
}

/// A protobuf field's value, as [`fields`] hands it over.
enum Value<'a> {
    Varint(u64),
    Bytes(&'a [u8]),
    Fixed,
}

/// Walks the fields of one protobuf message, calling `f(field number, value)`.
fn fields<'a>(
    b: &'a [u8],
    mut f: impl FnMut(u64, Value<'a>) -> std::result::Result<(), String>,
) -> std::result::Result<(), String> {
    let mut pos = 0;
    while pos < b.len() {
        let key = varint(b, &mut pos).ok_or("truncated field key")?;
        let value = match key & 7 {
            0 => Value::Varint(varint(b, &mut pos).ok_or("truncated varint")?),
            2 => {
                let len = varint(b, &mut pos).ok_or("truncated length")?;
                let end = usize::try_from(len)
                    .ok()
                    .and_then(|l| pos.checked_add(l))
                    .filter(|&e| e <= b.len())
                    .ok_or("a field runs past its message")?;
                let v = &b[pos..end];
                pos = end;
                Value::Bytes(v)
            }
            w @ (1 | 5) => {
                pos = pos
                    .checked_add(if w == 1 { 8 } else { 4 })
                    .filter(|&e| e <= b.len())
                    .ok_or("truncated fixed-size field")?;
                Value::Fixed
            }
            wire => return Err(format!("unknown wire type {wire}")),
        };
        f(key >> 3, value)?;
    }
    Ok(())
}

/// Decodes a packed (or single) delta-coded `sint64` field, appending running sums to `out`.
fn deltas(v: Value, what: &str, out: &mut Vec<i64>) -> std::result::Result<(), String> {
    let mut push = |z: u64| {
        let d = (z >> 1) as i64 ^ -((z & 1) as i64);
        let cur = out.last().copied().unwrap_or(0);
        let next = cur
            .checked_add(d)
            .ok_or_else(|| format!("dense node {}: delta-coded {what} overflow", out.len()))?;
        out.push(next);
        Ok::<(), String>(())
    };
    match v {
        Value::Varint(z) => push(z),
        Value::Bytes(b) => {
            let mut pos = 0;
            while pos < b.len() {
                push(varint(b, &mut pos).ok_or_else(|| format!("truncated packed {what}"))?)?;
            }
            Ok(())
        }
        Value::Fixed => Err(format!("dense node {what} have a fixed-size wire type")),
    }
}

/// Checks the dense nodes of one `OSMData` blob (the bytes after its header): in each group the
/// id, latitude and longitude arrays have one length, and their delta-coded sums fit `i64`.
fn check_dense(blob: &[u8]) -> std::result::Result<(), String> {
    let (mut raw, mut zlib) = (None, None);
    fields(blob, |f, v| {
        match (f, v) {
            (1, Value::Bytes(b)) => raw = Some(b),
            (3, Value::Bytes(b)) => zlib = Some(b),
            _ => {}
        }
        Ok(())
    })
    .map_err(|m| format!("blob: {m}"))?;
    let inflated;
    let block: &[u8] = match (raw, zlib) {
        (Some(b), _) => b,
        (None, Some(z)) => {
            let mut buf = Vec::new();
            flate2::read::ZlibDecoder::new(z)
                .take(MAX_BLOB + 1)
                .read_to_end(&mut buf)
                .map_err(|e| format!("zlib data: {e}"))?;
            if buf.len() as u64 > MAX_BLOB {
                return Err(format!("a blob inflates past {MAX_BLOB} bytes"));
            }
            inflated = buf;
            &inflated
        }
        // Other compressions: left to osmpbf, which reports them.
        (None, None) => return Ok(()),
    };
    let mut group = 0usize;
    fields(block, |f, v| {
        let (2, Value::Bytes(g)) = (f, v) else {
            return Ok(());
        };
        fields(g, |f, v| {
            let (2, Value::Bytes(dense)) = (f, v) else {
                return Ok(());
            };
            let (mut ids, mut lats, mut lons) = (Vec::new(), Vec::new(), Vec::new());
            fields(dense, |f, v| match f {
                1 => deltas(v, "ids", &mut ids),
                8 => deltas(v, "latitudes", &mut lats),
                9 => deltas(v, "longitudes", &mut lons),
                _ => Ok(()),
            })?;
            if ids.len() != lats.len() || ids.len() != lons.len() {
                return Err(format!(
                    "the dense nodes have {} ids, {} latitudes and {} longitudes",
                    ids.len(),
                    lats.len(),
                    lons.len()
                ));
            }
            Ok(())
        })
        .map_err(|m| format!("primitive group {group}: {m}"))?;
        group += 1;
        Ok(())
    })
}

fn varint(b: &[u8], pos: &mut usize) -> Option<u64> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let byte = *b.get(*pos)?;
        *pos += 1;
        v |= u64::from(byte & 0x7f) << shift;
        if byte & 0x80 == 0 {
            return Some(v);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blob_headers() {
        // type "OSMData", datasize 300
        let h = [
            0x0a, 7, b'O', b'S', b'M', b'D', b'a', b't', b'a', 0x18, 0xac, 0x02,
        ];
        assert_eq!(blob_header(&h), Ok(("OSMData".to_string(), 300)));
        assert!(blob_header(&h[..10]).is_err());
        assert!(blob_header(&[0x0a, 50, b'O']).is_err());
        assert!(blob_header(&[0x18, 0xff, 0xff, 0xff, 0xff, 0x0f]).is_err()); // 2^32 - 1: not an int32
        assert!(blob_header(&[0x0a, 1, b'x'])
            .unwrap_err()
            .contains("datasize"));
    }
}
