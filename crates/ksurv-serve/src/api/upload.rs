//! `POST /api/upload`: map files sent by the page, held in memory under a fresh folder name,
//! and a problem on the uploaded map to start from.

use super::{json_body, json_text, AppState};
use crate::error::ApiError;
use crate::store::UPLOADS;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::response::Response;
use base64::Engine;
use ksurv::maps::MapSource;
use serde_json::{json, Value};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Most files in one upload.
const MAX_FILES: usize = 16;

/// A file name as held: one component, of letters, digits, `.`, `-` and `_` only (a browser
/// sends a file's name without its folder).
fn clean_name(name: &str, i: usize) -> Result<String, ApiError> {
    let base = name;
    let ok = !base.is_empty()
        && base != "."
        && base != ".."
        && base.len() <= 128
        && base
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_'));
    if ok {
        Ok(base.to_string())
    } else {
        Err(ApiError::field(
            "request",
            format!("files[{i}].name"),
            format!(
                "`{}` is not a plain file name (letters, digits, '.', '-', '_')",
                ksurv::error::excerpt(name)
            ),
        ))
    }
}

/// The map kind of a file name, as the problem's `map` names it.
fn map_kind(name: &str) -> Option<&'static str> {
    let n = name.to_ascii_lowercase();
    if n.ends_with(".map") {
        Some("movingai")
    } else if n.ends_with(".yaml") || n.ends_with(".yml") {
        Some("ros")
    } else if n.ends_with(".osm")
        || n.ends_with(".osm.gz")
        || n.ends_with(".osm.pbf")
        || n.ends_with(".pbf")
    {
        Some("osm")
    } else {
        None
    }
}

static NEXT: AtomicU64 = AtomicU64::new(1);

/// `POST /api/upload`.
pub async fn upload(
    State(s): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let body = json_body(body)?;
    if let Some(k) = body.as_object().and_then(|o| {
        o.keys()
            .find(|k| !matches!(k.as_str(), "files" | "template"))
    }) {
        return Err(ApiError::field(
            "request",
            k,
            "unknown field (expected files, template)",
        ));
    }
    let list = body
        .get("files")
        .and_then(Value::as_array)
        .ok_or_else(|| ApiError::field("request", "files", "must be a list of files"))?;
    if list.is_empty() || list.len() > MAX_FILES {
        return Err(ApiError::field(
            "request",
            "files",
            format!("must hold 1 to {MAX_FILES} files, not {}", list.len()),
        ));
    }
    // A folder name no one can guess from another's: a counter and the clock.
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let dir = format!(
        "{UPLOADS}{:08x}{:04x}",
        stamp.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32,
        NEXT.fetch_add(1, Ordering::Relaxed) & 0xffff
    );
    let mut files = Vec::new();
    for (i, f) in list.iter().enumerate() {
        let name = f
            .get("name")
            .and_then(Value::as_str)
            .ok_or_else(|| ApiError::field("request", format!("files[{i}].name"), "is required"))?;
        let name = clean_name(name, i)?;
        let data = f.get("base64").and_then(Value::as_str).ok_or_else(|| {
            ApiError::field("request", format!("files[{i}].base64"), "is required")
        })?;
        // A data URL's prefix is dropped.
        let data = data.split_once(";base64,").map_or(data, |d| d.1);
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(data.trim())
            .map_err(|e| ApiError::field("request", format!("files[{i}].base64"), e))?;
        files.push((format!("{dir}/{name}"), bytes));
    }
    let names: Vec<String> = files.iter().map(|f| f.0.clone()).collect();
    let template = body.get("template").filter(|t| !t.is_null()).cloned();
    let map = names
        .iter()
        .find_map(|n| map_kind(n).map(|k| (k, n.clone())));
    s.store.upload(files)?;
    let Some((kind, name)) = map else {
        return Err(ApiError::field(
            "request",
            "files",
            "holds no map (.map, .yaml/.yml with its image, .osm, .osm.gz or .osm.pbf)",
        ));
    };
    let state = s.clone();
    let problem = s
        .blocking(s.cancel(), move |_| {
            starting_problem(&state, kind, &name, template.as_ref())
        })
        .await?;
    Ok(json_text(
        json!({"names": names, "problem": problem}).to_string(),
    ))
}

/// A problem on the uploaded map: the template's traps, robot count and k (or the demo's),
/// with start and goal at the free vertices nearest two opposite corners.
fn starting_problem(
    s: &AppState,
    kind: &str,
    name: &str,
    template: Option<&Value>,
) -> Result<Value, ApiError> {
    let map = json!({ kind: name });
    let neighborhood = template
        .and_then(|t| t["map"].get("neighborhood"))
        .and_then(Value::as_u64)
        .filter(|&n| n == 8)
        .map_or(4, |_| 8u8);
    let path = std::path::PathBuf::from(name);
    let source = match kind {
        "movingai" => MapSource::MovingAi { path, neighborhood },
        "ros" => MapSource::Ros { path, neighborhood },
        _ => MapSource::Osm {
            path,
            spacing: None,
            min_component: ksurv::maps::osm::DEFAULT_MIN_COMPONENT,
        },
    };
    let mut map = map;
    if kind != "osm" && neighborhood == 8 {
        map["neighborhood"] = json!(8);
    }
    let loaded = ksurv::maps::load_with(&source, &s.store, "upload")?;
    let g = &loaded.graph;
    if g.num_vertices() == 0 {
        return Err(ApiError::field(
            "request",
            "files",
            "the map has no free vertex",
        ));
    }
    let coords = g.coords();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for c in coords {
        for d in 0..2 {
            lo[d] = lo[d].min(c[d]);
            hi[d] = hi[d].max(c[d]);
        }
    }
    let near = |xy: [f64; 2]| ksurv::maps::nearest_vertex(g, xy).unwrap_or(0);
    let (a, b) = (near(lo), near(hi));
    let traps = template
        .and_then(|t| t.get("traps"))
        .filter(|t| t.get("model").and_then(Value::as_str) == Some("disc"))
        .cloned()
        .unwrap_or(json!({"model": "disc", "radius": 5, "p": 0.004}));
    let count = template
        .and_then(|t| t["robots"].get("count"))
        .and_then(Value::as_u64)
        .unwrap_or(5);
    let k = template
        .and_then(|t| t.get("k"))
        .and_then(Value::as_u64)
        .filter(|&k| k >= 1 && k <= count)
        .unwrap_or(1);
    Ok(json!({
        "map": map,
        "traps": traps,
        "robots": {"count": count, "start": loaded.vertex_notation(a), "goal": loaded.vertex_notation(b)},
        "k": k,
    }))
}
