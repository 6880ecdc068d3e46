//! The problem and paths files (docs/FORMATS.md), parsed strictly.
//!
//! The JSON is walked by hand rather than derived, so that every error names its field
//! (`traps.traps[3].p`) and unknown fields are rejected everywhere. Vertices are written in the
//! map's own notation and resolved through [`Map::resolve_vertex`].

use super::files::{Disk, Files};
use super::strict::{allow_keys, as_index, as_number, join, object, read_json, required};
use super::{hazards, validate_traps, Problem, Robot, Snap, TrapSpec, MAX_ROBOTS};
use crate::graph::VertexId;
use crate::maps::{self, explicit::GraphSpec, grid::GridFrame, Map, MapKind, MapSource, Snapper};
use crate::{Error, Result};
use serde_json::{Map as JsonMap, Value};
use std::path::{Path, PathBuf};

impl Problem {
    /// Reads a problem file.
    pub fn from_file(path: &Path) -> Result<Problem> {
        let label = path.display().to_string();
        let value = read_json(path)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Problem::from_json(&value, &base, &label)
    }

    /// Parses a problem from JSON, reading the files it names from disk: relative names are
    /// resolved against `base`. This is [`Problem::from_json_with`] and [`Disk`].
    ///
    /// ```
    /// let json = serde_json::json!({
    ///     "map": {"grid": ["...", "..."]},
    ///     "traps": {"model": "disc", "radius": 1, "p": 0.1},
    ///     "robots": {"count": 2, "start": [0, 0], "goal": [2, 1]},
    ///     "k": 1
    /// });
    /// let p = ksurv::problem::Problem::from_json(&json, std::path::Path::new("."), "p.json").unwrap();
    /// assert_eq!(p.robots[1].goal, 5);
    /// ```
    pub fn from_json(value: &Value, base: &Path, file: &str) -> Result<Problem> {
        let disk = Disk {
            base: base.to_path_buf(),
        };
        Problem::from_json_with(value, &disk, file)
    }

    /// Parses a problem from JSON, opening every file it names (its map, a ROS map's image, a
    /// `raster` model's image, a `geojson` model's file) through `files`, which decides what
    /// may be read: [`Disk`], [`Within`](super::Within), [`NoFiles`](super::NoFiles) or a
    /// store of one's own. `file` names the problem in errors.
    ///
    /// ```
    /// use ksurv::problem::{NoFiles, Problem};
    /// let mut json = serde_json::json!({
    ///     "map": {"grid": ["...", "..."]},
    ///     "traps": {"model": "disc", "radius": 1, "p": 0.1},
    ///     "robots": {"count": 2, "start": [0, 0], "goal": [2, 1]},
    ///     "k": 1
    /// });
    /// assert!(Problem::from_json_with(&json, &NoFiles, "request").is_ok());
    /// json["map"] = serde_json::json!({"movingai": "/etc/passwd"});
    /// let e = Problem::from_json_with(&json, &NoFiles, "request").unwrap_err();
    /// assert!(e.to_string().starts_with("request: map.movingai: names the file `/etc/passwd`"));
    /// ```
    pub fn from_json_with(value: &Value, files: &dyn Files, file: &str) -> Result<Problem> {
        let top = object(value, file, "")?;
        allow_keys(top, &["map", "traps", "robots", "k"], file, "")?;
        let map_v = required(top, "map", file, "")?;
        let source = parse_map_source(map_v, file)?;
        let map = maps::load_with(&source, files, file)?;
        let trap_spec = parse_traps(required(top, "traps", file, "")?, &map, files, file)?;
        let tolerance = maps::snap_tolerance(&source, &map);
        let snapper = map.snapper(tolerance.unwrap_or(0.0));
        let (robots, snaps) = parse_robots(required(top, "robots", file, "")?, &snapper, file)?;
        drop(snapper);
        let k = as_index(required(top, "k", file, "")?, file, "k")?;
        let mut p = Problem::new(map, trap_spec, robots, k, file)?;
        if snaps
            .iter()
            .any(|s| s.start_m.is_some() || s.goal_m.is_some())
        {
            p.snaps = snaps;
        }
        p.snap_tolerance = tolerance;
        Ok(p)
    }
}

/// The `map` value; file names stay as written (relative to the problem's folder).
fn parse_map_source(v: &Value, file: &str) -> Result<MapSource> {
    let o = object(v, file, "map")?;
    allow_keys(
        o,
        &[
            "movingai",
            "grid",
            "ros",
            "osm",
            "graph",
            "neighborhood",
            "spacing",
            "min_component",
        ],
        file,
        "map",
    )?;
    let kinds: Vec<&str> = ["movingai", "grid", "ros", "osm", "graph"]
        .into_iter()
        .filter(|k| o.contains_key(*k))
        .collect();
    if kinds.len() != 1 {
        return Err(Error::input(
            file,
            "map",
            "needs exactly one of `movingai`, `grid`, `ros`, `osm`, `graph`",
        ));
    }
    let kind = kinds[0];
    let neighborhood = match o.get("neighborhood") {
        None => 4,
        Some(_) if matches!(kind, "osm" | "graph") => {
            return Err(Error::input(
                file,
                "map.neighborhood",
                format!("only grid maps take a neighborhood, not `{kind}`"),
            ))
        }
        Some(n) => match n.as_u64() {
            Some(4) => 4,
            Some(8) => 8,
            _ => {
                return Err(Error::input(
                    file,
                    "map.neighborhood",
                    format!("{n} must be 4 or 8"),
                ))
            }
        },
    };
    for key in ["spacing", "min_component"] {
        if o.contains_key(key) && kind != "osm" {
            return Err(Error::input(
                file,
                format!("map.{key}"),
                format!("only OSM maps take a {key}"),
            ));
        }
    }
    let path_of = |key: &str| -> Result<PathBuf> {
        let s = o[key]
            .as_str()
            .ok_or_else(|| Error::input(file, format!("map.{key}"), "must be a file path"))?;
        Ok(PathBuf::from(s))
    };
    Ok(match kind {
        "movingai" => MapSource::MovingAi {
            path: path_of("movingai")?,
            neighborhood,
        },
        #[cfg(feature = "ros")]
        "ros" => MapSource::Ros {
            path: path_of("ros")?,
            neighborhood,
        },
        #[cfg(not(feature = "ros"))]
        "ros" => return Err(missing_feature(file, "ros", "ROS")),
        #[cfg(not(feature = "osm"))]
        "osm" => return Err(missing_feature(file, "osm", "OpenStreetMap")),
        #[cfg(feature = "osm")]
        "osm" => {
            let spacing = match o.get("spacing") {
                None | Some(Value::Null) => None,
                Some(s) => {
                    let x = as_number(s, file, "map.spacing")?;
                    if x <= 0.0 {
                        return Err(Error::input(
                            file,
                            "map.spacing",
                            format!("{x} must be positive"),
                        ));
                    }
                    Some(x)
                }
            };
            let min_component = match o.get("min_component") {
                None => maps::osm::DEFAULT_MIN_COMPONENT,
                Some(m) => as_index(m, file, "map.min_component")?,
            };
            MapSource::Osm {
                path: path_of("osm")?,
                spacing,
                min_component,
            }
        }
        "grid" => {
            let rows = o["grid"]
                .as_array()
                .ok_or_else(|| Error::input(file, "map.grid", "must be a list of strings"))?;
            let rows = rows
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    r.as_str().map(str::to_string).ok_or_else(|| {
                        Error::input(file, format!("map.grid[{i}]"), "must be a string")
                    })
                })
                .collect::<Result<_>>()?;
            MapSource::Grid { rows, neighborhood }
        }
        _ => MapSource::Graph(parse_graph(&o["graph"], file)?),
    })
}

/// The error of a map format this build leaves out.
#[cfg(not(all(feature = "osm", feature = "ros")))]
fn missing_feature(file: &str, key: &str, name: &str) -> Error {
    Error::input(
        file,
        format!("map.{key}"),
        format!("{name} maps need ksurv's `{key}` feature, which this build leaves out"),
    )
}

fn parse_graph(v: &Value, file: &str) -> Result<GraphSpec> {
    let o = object(v, file, "map.graph")?;
    allow_keys(o, &["vertices", "edges"], file, "map.graph")?;
    let vs = required(o, "vertices", file, "map.graph")?
        .as_array()
        .ok_or_else(|| Error::input(file, "map.graph.vertices", "must be a list"))?;
    if vs.len() > maps::MAX_VERTICES {
        return Err(Error::input(
            file,
            "map.graph.vertices",
            format!(
                "{} vertices exceed the limit of {} (maps::MAX_VERTICES)",
                vs.len(),
                maps::MAX_VERTICES
            ),
        ));
    }
    let mut vertices = Vec::with_capacity(vs.len());
    for (i, c) in vs.iter().enumerate() {
        let field = format!("map.graph.vertices[{i}]");
        let a = c
            .as_array()
            .filter(|a| a.len() == 2)
            .ok_or_else(|| Error::input(file, &field, "must be [x, y]"))?;
        vertices.push([
            as_number(&a[0], file, &field)?,
            as_number(&a[1], file, &field)?,
        ]);
    }
    let es: &[Value] = match o.get("edges") {
        None => &[],
        Some(e) => e
            .as_array()
            .ok_or_else(|| Error::input(file, "map.graph.edges", "must be a list"))?,
    };
    let mut edges = Vec::with_capacity(es.len());
    for (i, e) in es.iter().enumerate() {
        let field = format!("map.graph.edges[{i}]");
        let a = e
            .as_array()
            .filter(|a| a.len() == 2 || a.len() == 3)
            .ok_or_else(|| Error::input(file, &field, "must be [u, v] or [u, v, w]"))?;
        let u = a[0]
            .as_u64()
            .ok_or_else(|| Error::input(file, &field, "endpoints must be vertex ids"))?;
        let w = a[1]
            .as_u64()
            .ok_or_else(|| Error::input(file, &field, "endpoints must be vertex ids"))?;
        let len = a.get(2).map(|x| as_number(x, file, &field)).transpose()?;
        edges.push((u, w, len));
    }
    Ok(GraphSpec { vertices, edges })
}

/// Resolves a trap vertex. On cell grids, blocked cells inside the grid are allowed and dropped
/// (a trap may cover obstacles: only `F ∩ V` matters).
fn trap_vertex(map: &Map, v: &Value, file: &str, field: &str) -> Result<Option<VertexId>> {
    if let (MapKind::Grid(info), Some(a)) = (&map.kind, v.as_array()) {
        if info.frame == GridFrame::Cells && a.len() == 2 {
            if let (Some(x), Some(y)) = (a[0].as_u64(), a[1].as_u64()) {
                if (x as usize) < info.width
                    && (y as usize) < info.height
                    && !info.passable(x as usize, y as usize)
                {
                    return Ok(None);
                }
            }
        }
    }
    map.resolve_vertex(v)
        .map(Some)
        .map_err(|m| Error::input(file, field, m))
}

fn parse_shape(v: &Value, map: &Map, file: &str, field: &str) -> Result<(Vec<VertexId>, f64)> {
    let o = object(v, file, field)?;
    allow_keys(o, &["vertices", "p"], file, field)?;
    let vf = join(field, "vertices");
    let list = required(o, "vertices", file, field)?
        .as_array()
        .ok_or_else(|| Error::input(file, &vf, "must be a list of vertices"))?;
    let mut vs = Vec::with_capacity(list.len());
    for (i, x) in list.iter().enumerate() {
        if let Some(id) = trap_vertex(map, x, file, &format!("{vf}[{i}]"))? {
            vs.push(id);
        }
    }
    let p = as_number(required(o, "p", file, field)?, file, &join(field, "p"))?;
    Ok((vs, p))
}

/// One trap model; `at` is its field (`traps`, or `traps[i]` in a list).
fn parse_model(v: &Value, map: &Map, files: &dyn Files, file: &str, at: &str) -> Result<TrapSpec> {
    let o = object(v, file, at)?;
    let model = required(o, "model", file, at)?
        .as_str()
        .ok_or_else(|| Error::input(file, join(at, "model"), "must be a string"))?;
    let num =
        |key: &str| -> Result<f64> { as_number(required(o, key, file, at)?, file, &join(at, key)) };
    let spec = match model {
        "disc" if o.contains_key("lethality") => {
            if o.contains_key("radius") {
                return Err(Error::input(
                    file,
                    join(at, "radius"),
                    "give `radius` (a step of peak 1) or `lethality`, not both",
                ));
            }
            hazards::parse_disc_field(o, file, at)?
        }
        "hazards" => hazards::parse_hazards(o, map, file, at)?,
        "raster" => hazards::parse_raster(o, map, files, file, at)?,
        "geojson" => hazards::parse_geojson(o, map, files, file, at)?,
        "disc" => {
            allow_keys(o, &["model", "radius", "p"], file, at)?;
            TrapSpec::Disc {
                radius: num("radius")?,
                p: num("p")?,
            }
        }
        "variable-disc" => {
            allow_keys(o, &["model", "mean_radius", "p"], file, at)?;
            let mean_radius = num("mean_radius")?;
            if mean_radius < 0.0 {
                return Err(Error::input(
                    file,
                    join(at, "mean_radius"),
                    format!("{mean_radius} must be non-negative"),
                ));
            }
            TrapSpec::VariableDisc {
                mean_radius,
                p: num("p")?,
            }
        }
        "fixed" | "variable" => {
            allow_keys(o, &["model", "traps"], file, at)?;
            let list = required(o, "traps", file, at)?
                .as_array()
                .ok_or_else(|| Error::input(file, join(at, "traps"), "must be a list"))?;
            if model == "fixed" {
                let ts = list
                    .iter()
                    .enumerate()
                    .map(|(i, t)| parse_shape(t, map, file, &format!("{at}.traps[{i}]")))
                    .collect::<Result<_>>()?;
                TrapSpec::Fixed(ts)
            } else {
                let mut ts = Vec::with_capacity(list.len());
                for (i, t) in list.iter().enumerate() {
                    let field = format!("{at}.traps[{i}]");
                    let to = object(t, file, &field)?;
                    allow_keys(to, &["shapes"], file, &field)?;
                    let sf = format!("{field}.shapes");
                    let shapes = required(to, "shapes", file, &field)?
                        .as_array()
                        .ok_or_else(|| Error::input(file, &sf, "must be a list"))?;
                    ts.push(
                        shapes
                            .iter()
                            .enumerate()
                            .map(|(j, s)| parse_shape(s, map, file, &format!("{sf}[{j}]")))
                            .collect::<Result<_>>()?,
                    );
                }
                TrapSpec::Variable(ts)
            }
        }
        other => {
            return Err(Error::input(
                file,
                join(at, "model"),
                format!("unknown model `{other}` (expected disc, variable-disc, fixed, variable, hazards, raster, geojson)"),
            ))
        }
    };
    validate_traps(&spec, map.graph.num_vertices(), file, at)?;
    Ok(spec)
}

/// The `traps` value: one model, or a list of independent models (a GeoJSON layer's points
/// and zones are two of them).
fn parse_traps(v: &Value, map: &Map, files: &dyn Files, file: &str) -> Result<TrapSpec> {
    let Some(list) = v.as_array() else {
        return parse_model(v, map, files, file, "traps");
    };
    let mut specs = Vec::with_capacity(list.len());
    for (i, m) in list.iter().enumerate() {
        match parse_model(m, map, files, file, &format!("traps[{i}]"))? {
            TrapSpec::List(inner) => specs.extend(inner),
            one => specs.push(one),
        }
    }
    let spec = TrapSpec::List(specs);
    validate_traps(&spec, map.graph.num_vertices(), file, "traps")?;
    Ok(spec)
}

fn parse_robots(v: &Value, snapper: &Snapper, file: &str) -> Result<(Vec<Robot>, Vec<Snap>)> {
    let pair = |o: &JsonMap<String, Value>, field: &str| -> Result<(Robot, Snap)> {
        let (start, goal) = (
            required(o, "start", file, field)?,
            required(o, "goal", file, field)?,
        );
        let pair = snapper
            .pair(start, goal)
            .map_err(|(i, m)| Error::input(file, join(field, ["start", "goal"][i]), m))?;
        Ok(super::robot_of(pair))
    };
    match v {
        Value::Array(list) => {
            if list.len() > MAX_ROBOTS {
                return Err(Error::input(
                    file,
                    "robots",
                    format!("{} robots exceed the limit of {MAX_ROBOTS}", list.len()),
                ));
            }
            list.iter()
                .enumerate()
                .map(|(i, r)| {
                    let field = format!("robots[{i}]");
                    let o = object(r, file, &field)?;
                    allow_keys(o, &["start", "goal"], file, &field)?;
                    pair(o, &field)
                })
                .collect()
        }
        Value::Object(o) => {
            allow_keys(o, &["count", "start", "goal"], file, "robots")?;
            let count = as_index(required(o, "count", file, "robots")?, file, "robots.count")?;
            if count == 0 || count > MAX_ROBOTS {
                return Err(Error::input(
                    file,
                    "robots.count",
                    format!("{count} is outside 1..{MAX_ROBOTS}"),
                ));
            }
            let (r, s) = pair(o, "robots")?;
            Ok((vec![r; count], vec![s; count]))
        }
        _ => Err(Error::input(
            file,
            "robots",
            "must be a list of robots or {\"count\", \"start\", \"goal\"}",
        )),
    }
}
