//! What the server carries in its binary: the page (HTML, script, style; nothing loaded from
//! elsewhere, so it works offline) and the problems of `docs/examples/` with the files they
//! name, held under `examples/`.

use crate::store::{base_name, rename_files, EXAMPLES};
use axum::extract::Path;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use serde_json::Value;

const INDEX: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const APP_CSS: &str = include_str!("../assets/app.css");

/// The example problems: a name and the JSON as `docs/examples/` has it.
const PROBLEMS: &[(&str, &str)] = &[
    (
        "den312d",
        include_str!("../../../docs/examples/den312d.json"),
    ),
    (
        "minefield",
        include_str!("../../../docs/examples/minefield.json"),
    ),
    (
        "turtlebot3",
        include_str!("../../../docs/examples/turtlebot3.json"),
    ),
    ("monaco", include_str!("../../../docs/examples/monaco.json")),
    (
        "andorra",
        include_str!("../../../docs/examples/andorra.json"),
    ),
    (
        "andorra-convoy",
        include_str!("../../../docs/examples/andorra-convoy.json"),
    ),
];

/// The files the examples name, by the names they write (relative to `docs/examples/`).
const FILES: &[(&str, &[u8])] = &[
    (
        "../../data/movingai/den312d.map",
        include_bytes!("../../../data/movingai/den312d.map"),
    ),
    (
        "../../data/movingai/empty-48-48.map",
        include_bytes!("../../../data/movingai/empty-48-48.map"),
    ),
    (
        "minefield-risk.pgm",
        include_bytes!("../../../docs/examples/minefield-risk.pgm"),
    ),
    (
        "../../data/ros/turtlebot3/map.yaml",
        include_bytes!("../../../data/ros/turtlebot3/map.yaml"),
    ),
    (
        "../../data/ros/turtlebot3/map.pgm",
        include_bytes!("../../../data/ros/turtlebot3/map.pgm"),
    ),
    (
        "../../data/osm/monaco.osm.gz",
        include_bytes!("../../../data/osm/monaco.osm.gz"),
    ),
    (
        "../../data/osm/andorra.osm.pbf",
        include_bytes!("../../../data/osm/andorra.osm.pbf"),
    ),
    (
        "andorra-threats.geojson",
        include_bytes!("../../../docs/examples/andorra-threats.geojson"),
    ),
];

/// The example problems, each file name `examples/` and its last component (the examples'
/// files have distinct names).
pub fn examples() -> Vec<(&'static str, Value)> {
    PROBLEMS
        .iter()
        .filter_map(|(name, text)| {
            let mut v: Value = serde_json::from_str(text).ok()?;
            rename_files(&mut v, |n| format!("{EXAMPLES}{}", base_name(n)));
            Some((*name, v))
        })
        .collect()
}

/// The examples' files, under the names [`examples`] gives them.
pub fn example_files() -> Vec<(String, Vec<u8>)> {
    FILES
        .iter()
        .map(|(name, bytes)| (format!("{EXAMPLES}{}", base_name(name)), bytes.to_vec()))
        .collect()
}

/// `GET /`.
pub async fn index() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        INDEX,
    )
        .into_response()
}

/// `GET /assets/{file}`.
pub async fn asset(Path(file): Path<String>) -> Response {
    let (kind, body) = match file.as_str() {
        "app.js" => ("text/javascript; charset=utf-8", APP_JS),
        "app.css" => ("text/css; charset=utf-8", APP_CSS),
        _ => return (StatusCode::NOT_FOUND, "no such asset").into_response(),
    };
    (
        [
            (header::CONTENT_TYPE, kind),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        body,
    )
        .into_response()
}
