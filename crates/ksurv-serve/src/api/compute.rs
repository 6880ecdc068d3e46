//! The API's other computations, each `ksurv`'s own code path: `/api/scene` (what the page
//! draws), `/api/eval` (`ksurv eval`), `/api/sample` (one realisation and the robots it
//! destroys, as the SVG's `--traps-seed` draws it), `/api/render` (`ksurv render`'s SVG or PNG)
//! and `/api/geojson`.

use super::{json_body, json_text, AppState};
use crate::error::ApiError;
use crate::options::{self, EvalMethod};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Query, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use ksurv::eval::report::{evaluate_report, EvalRequest};
use ksurv::eval::Method;
use ksurv::graph::VertexId;
use ksurv::report::Report;
use ksurv::Problem;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

/// The body as JSON, refusing fields other than `allowed`.
fn read(body: Result<Bytes, BytesRejection>, allowed: &[&str]) -> Result<Value, ApiError> {
    let body = json_body(body)?;
    if let Some(k) = body
        .as_object()
        .and_then(|o| o.keys().find(|k| !allowed.contains(&k.as_str())))
    {
        return Err(ApiError::field(
            "request",
            k,
            format!("unknown field (expected {})", allowed.join(", ")),
        ));
    }
    Ok(body)
}

/// The body's `paths`: a list of paths (each a list of vertices in the map's notation or ids),
/// or a plan or paths object, read as `ksurv eval` reads its paths file.
fn paths(problem: &Problem, body: &Value) -> Result<Vec<Vec<VertexId>>, ApiError> {
    let v = body
        .get("paths")
        .ok_or_else(|| ApiError::field("request", "paths", "is required"))?;
    let wrapped;
    let v = if v.is_array() {
        wrapped = json!({ "paths": v });
        &wrapped
    } else {
        v
    };
    Ok(problem.parse_paths(v, "paths")?)
}

/// The exact report of the body's paths (as `ksurv render` makes for its title).
fn exact_report(problem: &Problem, paths: &[Vec<VertexId>]) -> Result<Report, ApiError> {
    let req = EvalRequest {
        method: Method::Exact,
        time_limit: None,
        give_up: None,
    };
    Ok(evaluate_report(problem, paths, problem.k, &req)?)
}

/// `POST /api/scene`.
pub async fn scene(
    State(s): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let body = read(body, &["problem"])?;
    let out = s
        .with_problem(body, None, |problem, body| {
            let inline = body["problem"]["map"].get("grid").is_some();
            Ok(crate::scene::scene(problem, inline).to_string())
        })
        .await?;
    Ok(json_text(out))
}

/// `POST /api/eval`.
pub async fn eval(
    State(s): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let body = read(body, &["problem", "paths", "options"])?;
    let o = options::eval(&options::object(body.get("options"))?)?;
    s.check_time_limit(o.time_limit)?;
    let give_up = Instant::now() + s.config.request_timeout;
    let out = s
        .with_problem(body, o.k, move |problem, body| {
            let paths = paths(problem, body)?;
            let method = match o.method {
                EvalMethod::Exact => Method::Exact,
                EvalMethod::InclusionExclusion => Method::InclusionExclusion,
                EvalMethod::MonteCarlo => Method::MonteCarlo {
                    samples: o.samples,
                    seed: o.seed,
                },
            };
            let req = EvalRequest {
                method,
                time_limit: o.time_limit,
                give_up: Some(give_up),
            };
            Ok(evaluate_report(problem, &paths, problem.k, &req)?.to_json())
        })
        .await?;
    Ok(json_text(out))
}

/// `POST /api/sample`: one realisation (seed `options.seed`) and each robot's fate in it.
pub async fn sample(
    State(s): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let body = read(body, &["problem", "paths", "options"])?;
    let (seed, _) = options::picture(&options::object(body.get("options"))?, "seed")?;
    let out = s
        .with_problem(body, None, move |problem, body| {
            let paths = paths(problem, body)?;
            Ok(realisation(problem, &paths, seed).to_string())
        })
        .await?;
    Ok(json_text(out))
}

/// The traps in effect in realisation `seed` (the one the SVG draws with that traps seed) and
/// which robots arrive ([`ksurv_render::svg::sample_fates`]).
fn realisation(problem: &Problem, paths: &[Vec<VertexId>], seed: u64) -> Value {
    let map = &problem.map;
    let (active, arrived) = ksurv_render::svg::sample_fates(problem, paths, seed);
    let notation = |xy: [f64; 2]| match &map.kind {
        ksurv::maps::MapKind::Geo(geo) => geo.unproject(xy),
        _ => xy,
    };
    let traps: Vec<Value> = active
        .iter()
        .map(|t| match t.disc {
            Some((c, r)) => json!({"at": notation(c), "radius": r}),
            None => json!({"vertices": t.vertices.iter().map(|&v| map.vertex_notation(v)).collect::<Vec<_>>()}),
        })
        .collect();
    let survivors = arrived.iter().filter(|&&a| a).count();
    json!({"seed": seed, "traps": traps, "arrived": arrived, "survivors": survivors})
}

/// `POST /api/render?format=svg|png`.
pub async fn render(
    State(s): State<Arc<AppState>>,
    Query(q): Query<HashMap<String, String>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let png = match q.get("format").map(String::as_str) {
        None | Some("svg") => false,
        Some("png") => true,
        Some(f) => {
            return Err(ApiError::field(
                "request",
                "format",
                format!(
                    "unknown format `{}` (expected svg or png)",
                    ksurv::error::excerpt(f)
                ),
            ))
        }
    };
    let body = read(body, &["problem", "paths", "options"])?;
    let (traps_seed, k) = options::picture(&options::object(body.get("options"))?, "traps_seed")?;
    let bytes = s
        .with_problem(body, k, move |problem, body| {
            let (paths, report) = match body.get("paths") {
                Some(_) => {
                    let paths = paths(problem, body)?;
                    let report = exact_report(problem, &paths)?;
                    (Some(paths), Some(report))
                }
                None => (None, None),
            };
            let opts = ksurv_render::RenderOptions {
                traps_seed: Some(traps_seed),
                survivability: report.as_ref().map(|r| r.survivability),
                k: report.as_ref().map(|r| r.k),
                ..Default::default()
            };
            let svg = ksurv_render::render_svg(problem, paths.as_deref(), &opts);
            if png {
                ksurv_render::svg_to_png(&svg).map_err(|e| {
                    ApiError::status(
                        axum::http::StatusCode::INTERNAL_SERVER_ERROR,
                        format!("rendering PNG: {e}"),
                    )
                })
            } else {
                Ok(svg.into_bytes())
            }
        })
        .await?;
    let kind = if png { "image/png" } else { "image/svg+xml" };
    Ok(([(header::CONTENT_TYPE, kind)], bytes).into_response())
}

/// `POST /api/geojson`: the plan's paths as GeoJSON (OSM maps).
pub async fn geojson(
    State(s): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let body = read(body, &["problem", "paths"])?;
    let text = s
        .with_problem(body, None, |problem, body| {
            let paths = paths(problem, body)?;
            let report = exact_report(problem, &paths)?;
            ksurv_render::plan_geojson(problem, &report)
                .map_err(|e| ApiError::field("request", "paths", e))
        })
        .await?;
    Ok(([(header::CONTENT_TYPE, "application/geo+json")], text).into_response())
}
