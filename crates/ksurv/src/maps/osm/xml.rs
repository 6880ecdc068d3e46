//! The OSM XML reader: streams `<node>` and `<way>` elements with `quick-xml`, in constant
//! memory besides the collected nodes and highway references (the gzip form goes through
//! `flate2` around the same reader, see [`super::read_osm`]).
//!
//! The document must be well-formed XML with an `<osm>` root: mismatched or unclosed tags (a
//! truncated file), bad attributes, non-UTF-8 text and read errors of the underlying stream (a
//! corrupt or truncated gzip member) are errors that give the byte position in the XML.
//! Memory stays bounded on hostile input too: more than 16 MiB without a `<` (one giant element
//! or text, say from a small gzip "bomb") and nesting deeper than 64 elements are refused.

use super::{keep_way, RawOsm};
use crate::{Error, Result};
use quick_xml::events::{BytesStart, Event};
use quick_xml::XmlVersion;
use std::borrow::Cow;
use std::io::BufRead;

/// Deepest element nesting accepted (OSM XML needs 3: `<osm><way><nd>`).
const MAX_DEPTH: usize = 64;
/// Longest run of bytes without a `<` (OSM elements and texts are a few kilobytes at most).
const MAX_RUN: u64 = 1 << 24;

/// Fails the stream when [`MAX_RUN`] bytes pass without a `<`, so that the XML reader, which
/// buffers one element or text at a time, never buffers more than that.
struct RunGuard<R> {
    inner: R,
    /// Bytes since the last `<`.
    run: u64,
    /// Bytes of the inner buffer already scanned.
    scanned: usize,
}

impl<R: BufRead> std::io::Read for RunGuard<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let buf = self.fill_buf()?;
        let n = buf.len().min(out.len());
        out[..n].copy_from_slice(&buf[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for RunGuard<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        let RunGuard {
            inner,
            run,
            scanned,
        } = self;
        let buf = inner.fill_buf()?;
        if buf.len() > *scanned {
            let fresh = &buf[*scanned..];
            let mut longest = 0;
            for (i, segment) in fresh.split(|&b| b == b'<').enumerate() {
                *run = if i == 0 {
                    *run + segment.len() as u64
                } else {
                    segment.len() as u64
                };
                longest = longest.max(*run);
            }
            *scanned = buf.len();
            if longest > MAX_RUN {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("more than {MAX_RUN} bytes without a `<`: an element or text far too large for OSM XML"),
                ));
            }
        }
        Ok(buf)
    }

    fn consume(&mut self, n: usize) {
        self.inner.consume(n);
        self.scanned = self.scanned.saturating_sub(n);
    }
}

/// The way being read: where its references start, and its relevant tags.
struct OpenWay {
    start: usize,
    highway: Option<String>,
    area_yes: bool,
    skip: bool,
}

/// Reads OSM XML from `reader`; `label` names the source in errors.
pub(crate) fn read<R: BufRead>(reader: R, label: &str) -> Result<RawOsm> {
    let mut xml = quick_xml::Reader::from_reader(RunGuard {
        inner: reader,
        run: 0,
        scanned: 0,
    });
    let mut buf = Vec::with_capacity(1 << 12);
    let mut raw = RawOsm::default();
    let mut stack: Vec<String> = Vec::new();
    let mut root_done = false;
    let mut way: Option<OpenWay> = None;
    loop {
        let pos = xml.buffer_position();
        let event = match xml.read_event_into(&mut buf) {
            Ok(e) => e,
            Err(e) => return Err(xml_error(&e, xml.error_position(), label)),
        };
        let at = |msg: String| Error::input(label, format!("byte {pos}"), msg);
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(event, Event::Empty(_));
                let name = e.name();
                let name: &str = name.as_ref();
                match stack.len() {
                    0 if root_done => {
                        return Err(at(format!("second root element <{name}> after </osm>")))
                    }
                    0 if name != "osm" => {
                        return Err(at(format!(
                            "the root element is <{name}>, not <osm>: not an OSM XML file"
                        )))
                    }
                    0 => {}
                    1 if name == "node" => {
                        if let Some((id, lon, lat)) = node(e, label, pos)? {
                            raw.push_node(id, lon, lat, label)?;
                        }
                    }
                    1 if name == "way" => {
                        let attrs = attributes(e, label, pos, &["id", "action", "visible"])?;
                        let skip = deleted(&attrs);
                        if attrs[0].is_none() {
                            return Err(at("<way> has no `id`".into()));
                        }
                        if !empty {
                            way = Some(OpenWay {
                                start: raw.refs.len(),
                                highway: None,
                                area_yes: false,
                                skip,
                            });
                        }
                    }
                    2 if stack[1] == "way" => {
                        if let Some(w) = way.as_mut() {
                            way_child(w, name, e, &mut raw, label, pos)?;
                        }
                    }
                    _ => {}
                }
                if !empty {
                    if stack.len() >= MAX_DEPTH {
                        return Err(at(format!(
                            "elements nested deeper than {MAX_DEPTH}: not OSM XML"
                        )));
                    }
                    stack.push(name.to_string());
                }
            }
            Event::End(_) => {
                let closed = stack.pop();
                if stack.len() == 1 && closed.as_deref() == Some("way") {
                    if let Some(w) = way.take() {
                        let keep = !w.skip
                            && keep_way(w.highway.as_deref().map(str::as_bytes), w.area_yes);
                        raw.end_way(w.start, keep);
                    }
                }
                if stack.is_empty() {
                    root_done = true;
                }
            }
            Event::Text(ref t) if stack.is_empty() && !t.trim().is_empty() => {
                return Err(at(
                    "text outside the <osm> element: not an OSM XML file".into()
                ));
            }
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    if !stack.is_empty() {
        return Err(Error::input(
            label,
            format!("byte {}", xml.buffer_position()),
            format!("the file ends inside <{}>: truncated", stack.join("><")),
        ));
    }
    if !root_done {
        return Err(Error::input(
            label,
            "",
            "no <osm> element: the file is empty or not OSM XML",
        ));
    }
    Ok(raw)
}

/// Handles `<nd>` and `<tag>` inside a `<way>`.
fn way_child(
    w: &mut OpenWay,
    name: &str,
    e: &BytesStart<'_>,
    raw: &mut RawOsm,
    label: &str,
    pos: u64,
) -> Result<()> {
    let at = |msg: String| Error::input(label, format!("byte {pos}"), msg);
    if name == "nd" && !w.skip {
        let [r] = attributes(e, label, pos, &["ref"])?;
        let r = r.ok_or_else(|| at("<nd> has no `ref`".into()))?;
        let id = r
            .parse::<i64>()
            .map_err(|_| at(format!("<nd ref=\"{r}\"> is not an integer node id")))?;
        raw.push_ref(id, label)?;
    } else if name == "tag" {
        let [k, v] = attributes(e, label, pos, &["k", "v"])?;
        let (Some(k), Some(v)) = (k, v) else {
            return Err(at("<tag> needs both `k` and `v`".into()));
        };
        match k.as_ref() {
            "highway" => w.highway = Some(v.into_owned()),
            "area" => w.area_yes = v == "yes",
            _ => {}
        }
    }
    Ok(())
}

/// Parses a `<node>`; `None` when it is deleted (`action="delete"`, `visible="false"`).
fn node(e: &BytesStart<'_>, label: &str, pos: u64) -> Result<Option<(i64, f64, f64)>> {
    let attrs = attributes(e, label, pos, &["id", "lon", "lat", "action", "visible"])?;
    if deleted(&attrs[2..]) {
        return Ok(None);
    }
    let at = |msg: String| Error::input(label, format!("byte {pos}"), msg);
    let [Some(id), Some(lon), Some(lat), ..] = &attrs else {
        return Err(at("<node> needs `id`, `lat` and `lon`".into()));
    };
    let id = id
        .parse::<i64>()
        .map_err(|_| at(format!("<node id=\"{id}\"> is not an integer id")))?;
    let coord = |s: &str, what: &str| {
        s.parse::<f64>()
            .map_err(|_| at(format!("node {id}: {what} `{s}` is not a number")))
    };
    Ok(Some((id, coord(lon, "lon")?, coord(lat, "lat")?)))
}

/// `true` when `action="delete"` or `visible="false"` (the last two of `attrs`).
fn deleted(attrs: &[Option<Cow<'_, str>>]) -> bool {
    let n = attrs.len();
    attrs[n - 2].as_deref() == Some("delete") || attrs[n - 1].as_deref() == Some("false")
}

/// The values of the attributes `names` (unescaped), checking every attribute of the element.
fn attributes<'a, const N: usize>(
    e: &'a BytesStart<'_>,
    label: &str,
    pos: u64,
    names: &[&str; N],
) -> Result<[Option<Cow<'a, str>>; N]> {
    let mut out: [Option<Cow<'a, str>>; N] = std::array::from_fn(|_| None);
    for a in e.attributes() {
        let a = a.map_err(|err| {
            Error::input(
                label,
                format!("byte {pos}"),
                format!("malformed XML attribute: {err}"),
            )
        })?;
        if let Some(i) = names.iter().position(|&n| n == a.key.as_ref() as &str) {
            let v = a.normalized_value(XmlVersion::Implicit1_0).map_err(|err| {
                Error::input(
                    label,
                    format!("byte {pos}"),
                    format!("bad attribute value: {err}"),
                )
            })?;
            out[i] = Some(v);
        }
    }
    Ok(out)
}

fn xml_error(e: &quick_xml::Error, pos: u64, label: &str) -> Error {
    match e {
        quick_xml::Error::Io(io) => {
            let hint = if io.kind() == std::io::ErrorKind::UnexpectedEof {
                " (truncated)"
            } else {
                ""
            };
            Error::input(
                label,
                format!("byte {pos} of the XML"),
                format!("cannot read the data{hint}: {io}"),
            )
        }
        other => Error::input(
            label,
            format!("byte {pos}"),
            format!("malformed XML: {other}"),
        ),
    }
}
