//! What the server carries in its binary: the page (HTML, its ES modules, style; nothing loaded
//! from elsewhere, so it works offline) and the problems of `docs/examples/` with the files they
//! name, held under `examples/`.

use crate::store::{base_name, rename_files, EXAMPLES};
use axum::extract::Path;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use serde_json::Value;

const INDEX: &str = include_str!("../assets/index.html");

/// The files served under `/assets/`: name and text. The page's script is `main.js`, an ES
/// module that imports the others (`core.js` says what each is for).
const ASSETS: &[(&str, &str)] = &[
    ("app.css", include_str!("../assets/app.css")),
    ("main.js", include_str!("../assets/main.js")),
    ("core.js", include_str!("../assets/core.js")),
    ("api.js", include_str!("../assets/api.js")),
    ("scene.js", include_str!("../assets/scene.js")),
    ("view.js", include_str!("../assets/view.js")),
    ("panel.js", include_str!("../assets/panel.js")),
    ("urlstate.js", include_str!("../assets/urlstate.js")),
    ("plan.js", include_str!("../assets/plan.js")),
    ("controls.js", include_str!("../assets/controls.js")),
    ("edit.js", include_str!("../assets/edit.js")),
];

/// The content type of an asset, by the end of its name.
fn content_type(name: &str) -> &'static str {
    match name.rsplit_once('.').map(|(_, ext)| ext) {
        Some("js") => "text/javascript; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("html") => "text/html; charset=utf-8",
        _ => "application/octet-stream",
    }
}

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

/// `GET /assets/{file}`: one of [`ASSETS`], else 404.
pub async fn asset(Path(file): Path<String>) -> Response {
    let Some((name, body)) = ASSETS.iter().find(|(name, _)| *name == file) else {
        return (StatusCode::NOT_FOUND, "no such asset").into_response();
    };
    (
        [
            (header::CONTENT_TYPE, content_type(name)),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        *body,
    )
        .into_response()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every file the page names (`./NAME.js` imports, `/assets/NAME` links) is served.
    #[test]
    fn every_imported_module_is_served() {
        let served = |n: &str| ASSETS.iter().any(|(name, _)| *name == n);
        let mut texts: Vec<&str> = ASSETS.iter().map(|(_, t)| *t).collect();
        texts.push(INDEX);
        for text in texts {
            for quote in ["'./", "\"/assets/"] {
                for part in text.split(quote).skip(1) {
                    let name = part.split(['\'', '"']).next().unwrap_or("");
                    if name.ends_with(".js") || name.ends_with(".css") {
                        assert!(served(name), "{name} is referenced but not served");
                    }
                }
            }
        }
        assert!(served("main.js") && INDEX.contains("src=\"/assets/main.js\""));
    }

    #[test]
    fn content_types() {
        assert_eq!(content_type("main.js"), "text/javascript; charset=utf-8");
        assert_eq!(content_type("app.css"), "text/css; charset=utf-8");
    }
}
