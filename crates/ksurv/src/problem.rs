//! Problem and paths files (SPEC section 3), parsed strictly.
//!
//! The JSON is walked by hand rather than derived, so that every error names its field
//! (`traps.traps[3].p`) and unknown fields are rejected everywhere. Vertices are written in the
//! map's own notation and resolved through [`Map::resolve_vertex`].

use crate::graph::VertexId;
use crate::maps::{self, explicit::GraphSpec, grid::GridFrame, Map, MapKind, MapSource, Snapper};
use crate::traps::{self, FixedTraps, TrapModel, VariableDisc, VariableTraps};
use crate::{Error, Result};
use serde_json::{Map as JsonMap, Value};
use std::path::{Path, PathBuf};

/// Largest accepted JSON file (problem, paths or plan), in bytes: 64 MiB. Parsed, a file of
/// small numbers takes up to about 32 times its size (a `serde_json::Value` of 32 bytes per
/// two-byte `0,`, and a list's spare capacity), so this keeps a hostile file near 2 GB.
pub const MAX_JSON_BYTES: u64 = 1 << 26;
/// Most robots a problem may have.
pub const MAX_ROBOTS: usize = 1_000_000;

/// One robot's start and goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Robot {
    /// Start vertex.
    pub start: VertexId,
    /// Goal vertex.
    pub goal: VertexId,
}

/// How far snapping moved one robot's endpoints, in metres (OSM: great-circle; ROS: world).
/// `None` for an endpoint that was not snapped (given as a vertex id).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Snap {
    /// Distance from the given start to the start vertex.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_m: Option<f64>,
    /// Distance from the given goal to the goal vertex.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_m: Option<f64>,
}

/// The trap model as written in the problem file (before it is bound to the map).
#[derive(Debug, Clone, PartialEq)]
pub enum TrapSpec {
    /// Uniform fixed r-disc.
    Disc {
        /// Radius in map units.
        radius: f64,
        /// Probability of each centre.
        p: f64,
    },
    /// Variable disc with geometric radius.
    VariableDisc {
        /// Mean radius.
        mean_radius: f64,
        /// Probability of each centre.
        p: f64,
    },
    /// Explicit fixed traps `(vertices, p)`.
    Fixed(Vec<(Vec<VertexId>, f64)>),
    /// Explicit variable traps, each a list of `(vertices, p)` shapes.
    Variable(Vec<Vec<(Vec<VertexId>, f64)>>),
}

impl TrapSpec {
    /// Binds the spec to a map.
    pub fn build(&self, map: &Map) -> TrapModel {
        let n = map.graph.num_vertices();
        match self {
            TrapSpec::Disc { radius, p } => {
                TrapModel::Fixed(traps::disc::build_disc(map, *radius, *p))
            }
            TrapSpec::VariableDisc { mean_radius, p } => TrapModel::VariableDisc(VariableDisc {
                p: *p,
                mean_radius: *mean_radius,
            }),
            TrapSpec::Fixed(t) => TrapModel::Fixed(FixedTraps::new(t.clone(), n)),
            TrapSpec::Variable(t) => TrapModel::Variable(VariableTraps::new(t.clone(), n)),
        }
    }

    /// The disc radius, for disc models.
    pub fn radius(&self) -> Option<f64> {
        match self {
            TrapSpec::Disc { radius, .. } => Some(*radius),
            TrapSpec::VariableDisc { mean_radius, .. } => Some(*mean_radius),
            _ => None,
        }
    }
}

/// A complete kSP instance `(G, M, {(s_i, g_i)}, k)`.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The map and its graph `G`.
    pub map: Map,
    /// The trap model as written.
    pub trap_spec: TrapSpec,
    /// The trap model bound to the map.
    pub traps: TrapModel,
    /// The robots, in order.
    pub robots: Vec<Robot>,
    /// The survivability parameter.
    pub k: usize,
    /// Where the problem came from, for error messages.
    pub file: String,
    /// Per robot, how far its endpoints were snapped (empty unless coordinates were snapped on
    /// an OSM or ROS map).
    pub snaps: Vec<Snap>,
    /// The map's snap tolerance ([`maps::snap_tolerance`]), on maps that snap.
    pub snap_tolerance: Option<f64>,
}

impl Problem {
    /// Assembles and validates a problem built in code.
    ///
    /// ```
    /// use ksurv::problem::{Problem, Robot, TrapSpec};
    /// let map = ksurv::maps::grid::from_rows(&["...".into(), "...".into()], 4, "code", "grid").unwrap();
    /// let p = Problem::new(map, TrapSpec::Disc { radius: 1.0, p: 0.1 }, vec![Robot { start: 0, goal: 5 }; 2], 1, "code").unwrap();
    /// assert_eq!(p.robots.len(), 2);
    /// ```
    pub fn new(
        map: Map,
        trap_spec: TrapSpec,
        robots: Vec<Robot>,
        k: usize,
        file: &str,
    ) -> Result<Problem> {
        if robots.is_empty() {
            return Err(Error::input(
                file,
                "robots",
                "there must be at least one robot",
            ));
        }
        if k < 1 || k > robots.len() {
            return Err(Error::input(
                file,
                "k",
                format!(
                    "k = {k} is outside 1..{} (n = {})",
                    robots.len(),
                    robots.len()
                ),
            ));
        }
        let nv = map.graph.num_vertices();
        let comps = map.graph.components();
        for (i, r) in robots.iter().enumerate() {
            for (name, v) in [("start", r.start), ("goal", r.goal)] {
                if v as usize >= nv {
                    return Err(Error::input(
                        file,
                        format!("robots[{i}].{name}"),
                        format!("vertex {v} is out of range"),
                    ));
                }
            }
            if comps[r.start as usize] != comps[r.goal as usize] {
                return Err(Error::input(
                    file,
                    format!("robots[{i}].goal"),
                    format!(
                        "goal vertex {} is unreachable from start vertex {} (different components)",
                        r.goal, r.start
                    ),
                ));
            }
        }
        validate_traps(&trap_spec, nv, file)?;
        if let TrapSpec::Disc { radius, .. } = trap_spec {
            let size = traps::disc::membership_estimate(&map, radius) / nv.max(1) as f64;
            if size > traps::disc::MAX_DISC_SIZE as f64 {
                return Err(Error::input(
                    file,
                    "traps.radius",
                    format!(
                        "radius {radius} makes each disc hold about {size:.3e} vertices, over the limit of {}",
                        traps::disc::MAX_DISC_SIZE
                    ),
                ));
            }
        }
        let traps = trap_spec.build(&map);
        Ok(Problem {
            map,
            trap_spec,
            traps,
            robots,
            k,
            file: file.to_string(),
            snaps: Vec::new(),
            snap_tolerance: None,
        })
    }

    /// Reads a problem file.
    pub fn from_file(path: &Path) -> Result<Problem> {
        let label = path.display().to_string();
        let value = read_json(path)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Problem::from_json(&value, &base, &label)
    }

    /// Parses a problem from JSON; relative map paths are resolved against `base`.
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
        let top = object(value, file, "")?;
        allow_keys(top, &["map", "traps", "robots", "k"], file, "")?;
        let map_v = required(top, "map", file, "")?;
        let source = parse_map_source(map_v, base, file)?;
        let map = maps::load(&source, file)?;
        let trap_spec = parse_traps(required(top, "traps", file, "")?, &map, file)?;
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

    /// Number of robots `n`.
    pub fn n(&self) -> usize {
        self.robots.len()
    }

    /// Reads a paths file (or a plan file) and validates each path against its robot.
    pub fn read_paths(&self, path: &Path) -> Result<Vec<Vec<VertexId>>> {
        let label = path.display().to_string();
        self.parse_paths(&read_json(path)?, &label)
    }

    /// Parses paths JSON: `{"paths": [[V, ...], ...]}` or a plan object.
    pub fn parse_paths(&self, value: &Value, file: &str) -> Result<Vec<Vec<VertexId>>> {
        let top = object(value, file, "")?;
        let is_plan = top.contains_key("survivability") || top.contains_key("distribution");
        if is_plan {
            allow_keys(
                top,
                &[
                    "k",
                    "n",
                    "survivability",
                    "distribution",
                    "confidence_interval",
                    "paths",
                    "method",
                    "phases",
                    "optimal",
                    "upper_bound",
                    "stats",
                    "exact",
                    "evaluator",
                ],
                file,
                "",
            )?;
        } else {
            allow_keys(top, &["paths"], file, "")?;
        }
        let list = required(top, "paths", file, "")?
            .as_array()
            .ok_or_else(|| Error::input(file, "paths", "must be a list of paths"))?;
        if list.len() != self.n() {
            return Err(Error::input(
                file,
                "paths",
                format!(
                    "has {} paths, the problem has {} robots",
                    list.len(),
                    self.n()
                ),
            ));
        }
        // A plan's paths name their robots: 0..n-1, each once, in any order.
        let mut out: Vec<Option<Vec<VertexId>>> = vec![None; list.len()];
        for (at, p) in list.iter().enumerate() {
            let field = format!("paths[{at}]");
            let i = match p {
                Value::Object(o) => {
                    let r = o.get("robot").ok_or_else(|| {
                        Error::input(file, &field, "a plan path needs a `robot` field")
                    })?;
                    match r.as_u64() {
                        Some(r) if (r as usize) < list.len() => r as usize,
                        _ => {
                            return Err(Error::input(
                                file,
                                format!("{field}.robot"),
                                format!(
                                    "must be a robot index in 0..{} (got {})",
                                    list.len(),
                                    crate::error::excerpt(&r.to_string())
                                ),
                            ))
                        }
                    }
                }
                _ => at,
            };
            if out[i].is_some() {
                return Err(Error::input(
                    file,
                    format!("{field}.robot"),
                    format!("robot {i} has two paths"),
                ));
            }
            let vertices: Vec<VertexId> = match p {
                Value::Array(vs) => vs
                    .iter()
                    .enumerate()
                    .map(|(j, v)| {
                        self.map
                            .resolve_vertex(v)
                            .map_err(|m| Error::input(file, format!("{field}[{j}]"), m))
                    })
                    .collect::<Result<_>>()?,
                Value::Object(o) => {
                    let vs = o.get("vertices").and_then(Value::as_array).ok_or_else(|| {
                        Error::input(file, &field, "a plan path needs a `vertices` list")
                    })?;
                    vs.iter()
                        .enumerate()
                        .map(|(j, v)| {
                            let id = v.as_u64().ok_or_else(|| {
                                Error::input(
                                    file,
                                    format!("{field}.vertices[{j}]"),
                                    "must be a vertex id",
                                )
                            })?;
                            self.map.resolve_vertex(&Value::from(id)).map_err(|m| {
                                Error::input(file, format!("{field}.vertices[{j}]"), m)
                            })
                        })
                        .collect::<Result<_>>()?
                }
                _ => return Err(Error::input(file, &field, "must be a list of vertices")),
            };
            self.check_path(i, &vertices)
                .map_err(|m| Error::input(file, &field, m))?;
            out[i] = Some(vertices);
        }
        Ok(out.into_iter().flatten().collect())
    }

    /// Checks that `path` is a walk of `G` from robot `i`'s start to its goal.
    pub fn check_path(&self, i: usize, path: &[VertexId]) -> std::result::Result<(), String> {
        let r = self.robots[i];
        let (Some(&first), Some(&last)) = (path.first(), path.last()) else {
            return Err("the path is empty".into());
        };
        if first != r.start {
            return Err(format!(
                "starts at vertex {first}, robot {i} starts at vertex {}",
                r.start
            ));
        }
        if last != r.goal {
            return Err(format!(
                "ends at vertex {last}, robot {i}'s goal is vertex {}",
                r.goal
            ));
        }
        for (j, w) in path.windows(2).enumerate() {
            if self.map.graph.edge_length(w[0], w[1]).is_none() {
                return Err(format!(
                    "vertices {} and {} (positions {j} and {}) are not adjacent",
                    w[0],
                    w[1],
                    j + 1
                ));
            }
        }
        Ok(())
    }
}

fn validate_traps(spec: &TrapSpec, nv: usize, file: &str) -> Result<()> {
    let check_p = |p: f64, field: &str| {
        if !(0.0..=1.0).contains(&p) {
            return Err(Error::input(
                file,
                field,
                format!("probability {p} is outside [0, 1]"),
            ));
        }
        Ok(())
    };
    let check_ids = |vs: &[VertexId], field: &str| match vs.iter().find(|&&v| v as usize >= nv) {
        Some(v) => Err(Error::input(
            file,
            field,
            format!("vertex id {v} is out of range"),
        )),
        None => Ok(()),
    };
    match spec {
        TrapSpec::Disc { radius: r, p } | TrapSpec::VariableDisc { mean_radius: r, p } => {
            if !(r.is_finite() && *r >= 0.0) {
                return Err(Error::input(
                    file,
                    "traps.radius",
                    format!("radius {r} must be a finite non-negative number"),
                ));
            }
            check_p(*p, "traps.p")
        }
        TrapSpec::Fixed(ts) => ts.iter().enumerate().try_for_each(|(i, (vs, p))| {
            check_p(*p, &format!("traps.traps[{i}].p"))?;
            check_ids(vs, &format!("traps.traps[{i}].vertices"))
        }),
        TrapSpec::Variable(ts) => ts.iter().enumerate().try_for_each(|(i, shapes)| {
            for (j, (vs, p)) in shapes.iter().enumerate() {
                check_p(*p, &format!("traps.traps[{i}].shapes[{j}].p"))?;
                check_ids(vs, &format!("traps.traps[{i}].shapes[{j}].vertices"))?;
            }
            let sum: f64 = shapes.iter().map(|s| s.1).sum();
            if sum > 1.0 + 1e-12 {
                return Err(Error::input(
                    file,
                    format!("traps.traps[{i}].shapes"),
                    format!("shape probabilities sum to {sum}, over 1"),
                ));
            }
            Ok(())
        }),
    }
}

/// Reads and parses a JSON file, refusing files over [`MAX_JSON_BYTES`].
pub fn read_json(path: &Path) -> Result<Value> {
    let label = path.display().to_string();
    let bytes = maps::read_limited(path, MAX_JSON_BYTES)?;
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
fn parse_json(bytes: &[u8]) -> serde_json::Result<Value> {
    use serde::Deserialize;
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let v = Unique::deserialize(&mut de)?;
    de.end()?;
    Ok(v.0)
}

/// A JSON value whose objects have distinct keys.
struct Unique(Value);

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

fn json_reason(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

fn object<'a>(v: &'a Value, file: &str, field: &str) -> Result<&'a JsonMap<String, Value>> {
    v.as_object().ok_or_else(|| {
        Error::input(
            file,
            if field.is_empty() { "top level" } else { field },
            "must be a JSON object",
        )
    })
}

fn allow_keys(o: &JsonMap<String, Value>, allowed: &[&str], file: &str, field: &str) -> Result<()> {
    for k in o.keys() {
        if !allowed.contains(&k.as_str()) {
            return Err(Error::input(
                file,
                join(field, k),
                format!(
                    "unknown field `{k}` (expected one of: {})",
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

fn required<'a>(
    o: &'a JsonMap<String, Value>,
    key: &str,
    file: &str,
    field: &str,
) -> Result<&'a Value> {
    o.get(key)
        .ok_or_else(|| Error::input(file, join(field, key), "missing required field"))
}

fn as_number(v: &Value, file: &str, field: &str) -> Result<f64> {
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

fn as_index(v: &Value, file: &str, field: &str) -> Result<usize> {
    v.as_u64()
        .map(|x| x as usize)
        .ok_or_else(|| Error::input(file, field, format!("{v} is not a non-negative integer")))
}

fn parse_map_source(v: &Value, base: &Path, file: &str) -> Result<MapSource> {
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
        Ok(base.join(s))
    };
    Ok(match kind {
        "movingai" => MapSource::MovingAi {
            path: path_of("movingai")?,
            neighborhood,
        },
        "ros" => MapSource::Ros {
            path: path_of("ros")?,
            neighborhood,
        },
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

fn parse_traps(v: &Value, map: &Map, file: &str) -> Result<TrapSpec> {
    let o = object(v, file, "traps")?;
    let model = required(o, "model", file, "traps")?
        .as_str()
        .ok_or_else(|| Error::input(file, "traps.model", "must be a string"))?;
    let num = |key: &str| -> Result<f64> {
        as_number(
            required(o, key, file, "traps")?,
            file,
            &format!("traps.{key}"),
        )
    };
    let spec = match model {
        "disc" => {
            allow_keys(o, &["model", "radius", "p"], file, "traps")?;
            TrapSpec::Disc {
                radius: num("radius")?,
                p: num("p")?,
            }
        }
        "variable-disc" => {
            allow_keys(o, &["model", "mean_radius", "p"], file, "traps")?;
            let mean_radius = num("mean_radius")?;
            if mean_radius < 0.0 {
                return Err(Error::input(
                    file,
                    "traps.mean_radius",
                    format!("{mean_radius} must be non-negative"),
                ));
            }
            TrapSpec::VariableDisc {
                mean_radius,
                p: num("p")?,
            }
        }
        "fixed" | "variable" => {
            allow_keys(o, &["model", "traps"], file, "traps")?;
            let list = required(o, "traps", file, "traps")?
                .as_array()
                .ok_or_else(|| Error::input(file, "traps.traps", "must be a list"))?;
            if model == "fixed" {
                let ts = list
                    .iter()
                    .enumerate()
                    .map(|(i, t)| parse_shape(t, map, file, &format!("traps.traps[{i}]")))
                    .collect::<Result<_>>()?;
                TrapSpec::Fixed(ts)
            } else {
                let mut ts = Vec::with_capacity(list.len());
                for (i, t) in list.iter().enumerate() {
                    let field = format!("traps.traps[{i}]");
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
                "traps.model",
                format!("unknown model `{other}` (expected disc, variable-disc, fixed, variable)"),
            ))
        }
    };
    validate_traps(&spec, map.graph.num_vertices(), file)?;
    Ok(spec)
}

fn parse_robots(v: &Value, snapper: &Snapper, file: &str) -> Result<(Vec<Robot>, Vec<Snap>)> {
    let pair = |o: &JsonMap<String, Value>, field: &str| -> Result<(Robot, Snap)> {
        let (start, goal) = (
            required(o, "start", file, field)?,
            required(o, "goal", file, field)?,
        );
        let [s, g] = snapper
            .pair(start, goal)
            .map_err(|(i, m)| Error::input(file, join(field, ["start", "goal"][i]), m))?;
        let mm = |d: Option<f64>| d.map(|d| (d * 1e3).round() / 1e3);
        Ok((
            Robot {
                start: s.vertex,
                goal: g.vertex,
            },
            Snap {
                start_m: mm(s.moved),
                goal_m: mm(g.moved),
            },
        ))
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
