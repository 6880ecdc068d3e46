//! Strict JSON: parsing that refuses repeated keys and oversized files, and typed accessors
//! whose errors name the file and the field.

use super::files::Opened;
use super::MAX_JSON_BYTES;
use crate::maps;
use crate::{Error, Result};
use serde_json::{Map as JsonMap, Value};
use std::path::Path;

/// Reads and parses a JSON file, refusing files over [`MAX_JSON_BYTES`].
pub fn read_json(path: &Path) -> Result<Value> {
    read_json_opened(maps::open_path(path)?)
}

/// [`read_json`] of an opened file.
pub(super) fn read_json_opened(opened: Opened) -> Result<Value> {
    let label = opened.label.clone();
    let bytes = maps::read_opened(opened, MAX_JSON_BYTES)?;
    parse_json(&bytes).map_err(|e| {
        Error::input(
            &label,
            format!("line {} column {}", e.line(), e.column()),
            json_reason(&e),
        )
    })
}

/// Parses JSON like `serde_json::from_slice`, but refuses an object that repeats a key
/// (serde_json keeps the last one silently).
///
/// ```
/// assert!(ksurv::problem::parse_json(br#"{"a": 1, "b": 2}"#).is_ok());
/// assert!(ksurv::problem::parse_json(br#"{"a": 1, "a": 2}"#).is_err());
/// ```
pub fn parse_json(bytes: &[u8]) -> serde_json::Result<Value> {
    use serde::Deserialize;
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let v = Unique::deserialize(&mut de)?;
    de.end()?;
    Ok(v.0)
}

/// A JSON value whose objects have distinct keys.
pub(super) struct Unique(pub(super) Value);

impl<'de> serde::Deserialize<'de> for Unique {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(UniqueVisitor).map(Unique)
    }
}

struct UniqueVisitor;

impl<'de> serde::de::Visitor<'de> for UniqueVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> std::result::Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> std::result::Result<Value, E> {
        Ok(serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> std::result::Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        mut seq: A,
    ) -> std::result::Result<Value, A::Error> {
        // Room for a pair `[x, y]` from the start: growing from empty would reserve 4 values
        // (128 bytes) for each, most of the memory of a large explicit graph.
        let mut list = Vec::with_capacity(seq.size_hint().unwrap_or(2).min(1 << 16));
        while let Some(Unique(v)) = seq.next_element()? {
            list.push(v);
        }
        Ok(Value::Array(list))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<Value, A::Error> {
        let mut out = JsonMap::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(serde::de::Error::custom(format_args!(
                    "duplicate key `{}`",
                    crate::error::excerpt(&key)
                )));
            }
            let Unique(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(Value::Object(out))
    }
}

pub(super) fn json_reason(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

pub(super) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

pub(crate) fn object<'a>(
    v: &'a Value,
    file: &str,
    field: &str,
) -> Result<&'a JsonMap<String, Value>> {
    v.as_object().ok_or_else(|| {
        Error::input(
            file,
            if field.is_empty() { "top level" } else { field },
            "must be a JSON object",
        )
    })
}

pub(crate) fn allow_keys(
    o: &JsonMap<String, Value>,
    allowed: &[&str],
    file: &str,
    field: &str,
) -> Result<()> {
    for k in o.keys() {
        if !allowed.contains(&k.as_str()) {
            return Err(Error::input(
                file,
                join(field, k),
                // The field path ends with the key: it is not quoted twice.
                format!("unknown field (expected one of: {})", allowed.join(", ")),
            ));
        }
    }
    Ok(())
}

pub(crate) fn required<'a>(
    o: &'a JsonMap<String, Value>,
    key: &str,
    file: &str,
    field: &str,
) -> Result<&'a Value> {
    o.get(key)
        .ok_or_else(|| Error::input(file, join(field, key), "missing required field"))
}

pub(super) fn as_number(v: &Value, file: &str, field: &str) -> Result<f64> {
    let x = v
        .as_f64()
        .ok_or_else(|| Error::input(file, field, format!("{v} is not a number")))?;
    if !x.is_finite() {
        return Err(Error::input(
            file,
            field,
            format!("{x} is not a finite number"),
        ));
    }
    Ok(x)
}

pub(super) fn as_index(v: &Value, file: &str, field: &str) -> Result<usize> {
    v.as_u64()
        .map(|x| x as usize)
        .ok_or_else(|| Error::input(file, field, format!("{v} is not a non-negative integer")))
}
