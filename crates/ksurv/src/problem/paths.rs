//! Paths and plan files, read as a stream into the paths alone.
//!
//! A plan file is many times the size of its paths: for every vertex id it also holds the
//! vertex's coordinates, pretty-printed, so the plan of a large team or of a long walk runs to
//! gigabytes. Parsing such a file into a `serde_json::Value` first would take about 32 bytes a
//! number. Here the file is deserialized straight into the paths (4 bytes a vertex): the
//! `vertices` of a plan path (or the vertex list of a paths file) are kept, everything else is
//! read and dropped as it streams past, with objects still refused when they repeat a key.
//!
//! Memory is therefore that of the paths, which [`MAX_PATH_VERTICES`] bounds. The file may be
//! larger than [`MAX_JSON_BYTES`] by a fixed allowance per path vertex and per path read so far
//! ([`BYTES_PER_VERTEX`], [`BYTES_PER_PATH`]: more than any plan ksurv writes), so that any plan
//! ksurv writes reads back, while a file that streams on without adding paths is still stopped
//! (`too large`). A regular file of at most [`SLICE_BYTES`] is read whole and walked from memory
//! (the faster parser); a larger one, or a pipe, streams through a 64 KiB buffer. The same walk
//! parses an in-memory `Value` ([`Problem::parse_paths`]), so all give the same paths and errors.

use super::strict::{json_reason, Unique};
use super::{Problem, MAX_JSON_BYTES};
use crate::graph::VertexId;
use crate::{Error, Result};
use serde::de::{DeserializeSeed, Error as _, MapAccess, SeqAccess, Visitor};
use serde_json::Value;
use std::cell::{Cell, RefCell};
use std::collections::HashSet;
use std::io::Read;
use std::path::Path;
use std::rc::Rc;

/// Most path vertices a paths or plan file may hold, over all its paths: 2²⁷ (512 MiB of
/// vertex ids).
pub const MAX_PATH_VERTICES: u64 = 1 << 27;
/// Largest paths or plan file read whole into memory before it is parsed (the in-memory parser
/// is several times faster than the streaming one): 256 MiB. Larger files stream. The byte
/// budget is checked on such a file once it is parsed.
pub const SLICE_BYTES: u64 = 1 << 28;
/// Bytes a paths or plan file may hold for each path vertex read, beyond [`MAX_JSON_BYTES`].
pub const BYTES_PER_VERTEX: u64 = 256;
/// Bytes a paths or plan file may hold for each path read, beyond [`MAX_JSON_BYTES`].
pub const BYTES_PER_PATH: u64 = 4096;

/// The keys of a plan file's top level.
const PLAN_KEYS: [&str; 13] = [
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
];

impl Problem {
    /// Reads a paths file (or a plan file) and validates each path against its robot.
    ///
    /// A regular file of at most [`SLICE_BYTES`] is read whole and parsed from memory (the
    /// faster parser); anything else streams through a buffer. Both walk the JSON the same way.
    pub fn read_paths(&self, path: &Path) -> Result<Vec<Vec<VertexId>>> {
        let opened = crate::maps::open_path(path)?;
        let label = opened.label.clone();
        let budget = Rc::new(Budget::default());
        let walk = Walk::new(self, &label, Some(&budget));
        // A pipe or a device reports a length of 0: it streams.
        let result = if opened.len.is_some_and(|n| n > 0 && n <= SLICE_BYTES) {
            let bytes = crate::maps::read_opened(opened, SLICE_BYTES)?;
            let mut de = serde_json::Deserializer::from_slice(&bytes);
            let r = (&walk).deserialize(&mut de).and_then(|()| de.end());
            budget.read.set(bytes.len() as u64);
            r
        } else {
            // Counted below the buffer: the budget is checked a buffer (64 KiB) at a time.
            let reader = std::io::BufReader::with_capacity(
                1 << 16,
                Counted {
                    inner: opened.reader,
                    budget: budget.clone(),
                },
            );
            let mut de = serde_json::Deserializer::from_reader(reader);
            (&walk).deserialize(&mut de).and_then(|()| de.end())
        };
        match result {
            Ok(()) if budget.read.get() > budget.allowed() => {
                budget.over.set(true);
                Err(walk.too_large(&budget))
            }
            Ok(()) => walk.finish(),
            Err(e) => Err(walk.error(e, &budget)),
        }
    }

    /// Parses paths JSON: `{"paths": [[V, ...], ...]}` or a plan object.
    pub fn parse_paths(&self, value: &Value, file: &str) -> Result<Vec<Vec<VertexId>>> {
        let walk = Walk::new(self, file, None);
        match (&walk).deserialize(value) {
            Ok(()) => walk.finish(),
            Err(e) => Err(walk.error(e, &Budget::default())),
        }
    }
}

/// The bytes read and the bytes allowed so far.
#[derive(Default)]
struct Budget {
    read: Cell<u64>,
    /// Path vertices and paths read so far.
    vertices: Cell<u64>,
    paths: Cell<u64>,
    over: Cell<bool>,
}

impl Budget {
    fn allowed(&self) -> u64 {
        MAX_JSON_BYTES
            .saturating_add(self.vertices.get().saturating_mul(BYTES_PER_VERTEX))
            .saturating_add(self.paths.get().saturating_mul(BYTES_PER_PATH))
    }
}

/// A reader that stops once more bytes have passed than the [`Budget`] allows.
struct Counted<R> {
    inner: R,
    budget: Rc<Budget>,
}

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let b = &self.budget;
        if b.read.get() > b.allowed() {
            b.over.set(true);
            return Err(std::io::Error::other("too large"));
        }
        let n = self.inner.read(buf)?;
        b.read.set(b.read.get() + n as u64);
        Ok(n)
    }
}

/// The state of one walk over a paths file: what was read and the first error met.
struct Walk<'a> {
    problem: &'a Problem,
    file: &'a str,
    budget: Option<&'a Budget>,
    /// The paths by robot.
    out: RefCell<Vec<Option<Vec<VertexId>>>>,
    /// Paths in the file (also past the problem's robots, counted for the message).
    count: Cell<usize>,
    /// Path vertices kept.
    vertices: Cell<u64>,
    keys: RefCell<Vec<String>>,
    /// The first error, typed; the deserializer then only unwinds.
    failed: RefCell<Option<Error>>,
}

type DeResult<T, E> = std::result::Result<T, E>;

impl<'a> Walk<'a> {
    fn new(problem: &'a Problem, file: &'a str, budget: Option<&'a Budget>) -> Walk<'a> {
        Walk {
            problem,
            file,
            budget,
            out: RefCell::new(Vec::new()),
            count: Cell::new(0),
            vertices: Cell::new(0),
            keys: RefCell::new(Vec::new()),
            failed: RefCell::new(None),
        }
    }

    /// Records `e` as the walk's error and returns the deserializer error that unwinds it.
    fn fail<E: serde::de::Error>(&self, field: impl Into<String>, message: impl ToString) -> E {
        let mut slot = self.failed.borrow_mut();
        if slot.is_none() {
            *slot = Some(Error::input(self.file, field.into(), message.to_string()));
        }
        E::custom("stopped")
    }

    /// The error of a failed walk: the recorded one, the byte limit, or the JSON syntax error.
    fn error(&self, e: serde_json::Error, budget: &Budget) -> Error {
        if let Some(e) = self.failed.borrow_mut().take() {
            return e;
        }
        if budget.over.get() {
            return self.too_large(budget);
        }
        if e.line() == 0 {
            return Error::input(self.file, "top level", json_reason(&e));
        }
        Error::input(
            self.file,
            format!("line {} column {}", e.line(), e.column()),
            json_reason(&e),
        )
    }

    /// The error of a file past its byte budget.
    fn too_large(&self, budget: &Budget) -> Error {
        Error::input(
            self.file,
            "",
            format!(
                "too large: more than {} bytes ({MAX_JSON_BYTES} plus {BYTES_PER_VERTEX} a path vertex and {BYTES_PER_PATH} a path read so far)",
                budget.allowed()
            ),
        )
    }

    /// The paths, once the whole file was read.
    fn finish(self) -> Result<Vec<Vec<VertexId>>> {
        let keys = self.keys.into_inner();
        let is_plan = keys
            .iter()
            .any(|k| k == "survivability" || k == "distribution");
        let allowed: &[&str] = if is_plan { &PLAN_KEYS } else { &["paths"] };
        if let Some(k) = keys.iter().find(|k| !allowed.contains(&k.as_str())) {
            return Err(Error::input(
                self.file,
                k.as_str(),
                format!("unknown field (expected one of: {})", allowed.join(", ")),
            ));
        }
        if !keys.iter().any(|k| k == "paths") {
            return Err(Error::input(self.file, "paths", "missing required field"));
        }
        let n = self.problem.n();
        if self.count.get() != n {
            return Err(Error::input(
                self.file,
                "paths",
                format!("has {} paths, the problem has {n} robots", self.count.get()),
            ));
        }
        Ok(self.out.into_inner().into_iter().flatten().collect())
    }

    /// Counts `more` path vertices against [`MAX_PATH_VERTICES`] (and the byte budget).
    fn add_vertices<E: serde::de::Error>(
        &self,
        more: u64,
        field: &dyn Fn() -> String,
    ) -> DeResult<(), E> {
        let total = self.vertices.get() + more;
        if total > MAX_PATH_VERTICES {
            return Err(self.fail(
                field(),
                format!("more than {MAX_PATH_VERTICES} path vertices in all exceed the limit (problem::MAX_PATH_VERTICES)"),
            ));
        }
        self.vertices.set(total);
        if let Some(b) = self.budget {
            b.vertices.set(total);
        }
        Ok(())
    }

    /// Resolves vertex `j` of a path (`list` names its list) and counts it.
    fn vertex<E: serde::de::Error>(
        &self,
        v: &Value,
        plan: bool,
        list: &str,
        j: usize,
    ) -> DeResult<VertexId, E> {
        let field = || format!("{list}[{j}]");
        self.add_vertices(1, &field)?;
        let map = &self.problem.map;
        if plan {
            let id = v
                .as_u64()
                .ok_or_else(|| self.fail(field(), "must be a vertex id"))?;
            map.resolve_vertex(&Value::from(id))
        } else {
            map.resolve_vertex(v)
        }
        .map_err(|m| self.fail(field(), m))
    }

    /// Stores the path at position `at` of the list, of robot `robot`, after checking it.
    fn store<E: serde::de::Error>(
        &self,
        at: usize,
        robot: usize,
        path: Vec<VertexId>,
    ) -> DeResult<(), E> {
        let field = format!("paths[{at}]");
        let mut out = self.out.borrow_mut();
        if out[robot].is_some() {
            return Err(self.fail(
                format!("{field}.robot"),
                format!("robot {robot} has two paths"),
            ));
        }
        self.problem
            .check_path(robot, &path)
            .map_err(|m| self.fail(&field, m))?;
        out[robot] = Some(path);
        if let Some(b) = self.budget {
            b.paths.set(b.paths.get() + 1);
        }
        Ok(())
    }
}

/// Calls `refuse` for every JSON type but the one a visitor takes.
macro_rules! refuse_others {
    ($($m:ident: $t:ty),*) => {
        $(fn $m<E: serde::de::Error>(self, _: $t) -> DeResult<Self::Value, E> { Err(self.refuse()) })*
        fn visit_unit<E: serde::de::Error>(self) -> DeResult<Self::Value, E> { Err(self.refuse()) }
    };
}

/// The top level: an object.
impl<'de> DeserializeSeed<'de> for &Walk<'_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> DeResult<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for &Walk<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON object")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> DeResult<(), A::Error> {
        while let Some(key) = map.next_key::<String>()? {
            if self.keys.borrow().contains(&key) {
                return Err(A::Error::custom(format_args!(
                    "duplicate key `{}`",
                    crate::error::excerpt(&key)
                )));
            }
            if key == "paths" {
                map.next_value_seed(List(self))?;
            } else {
                map.next_value_seed(Skip)?;
            }
            self.keys.borrow_mut().push(key);
        }
        Ok(())
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> DeResult<(), A::Error> {
        Err(self.refuse())
    }
    refuse_others!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);
}

impl Walk<'_> {
    fn refuse<E: serde::de::Error>(&self) -> E {
        self.fail("top level", "must be a JSON object")
    }
}

/// The `paths` list.
struct List<'w, 'a>(&'w Walk<'a>);

impl<'de> DeserializeSeed<'de> for List<'_, '_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> DeResult<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for List<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a list of paths")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> DeResult<(), A::Error> {
        let w = self.0;
        let n = w.problem.n();
        *w.out.borrow_mut() = vec![None; n];
        loop {
            let at = w.count.get();
            let more = if at < n {
                seq.next_element_seed(PathSeed { walk: w, at })?.is_some()
            } else {
                // Past the robots: counted for the message, not kept.
                seq.next_element_seed(Skip)?.is_some()
            };
            if !more {
                return Ok(());
            }
            w.count.set(at + 1);
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> DeResult<(), A::Error> {
        Err(self.refuse())
    }
    refuse_others!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);
}

impl List<'_, '_> {
    fn refuse<E: serde::de::Error>(&self) -> E {
        self.0.fail("paths", "must be a list of paths")
    }
}

/// One path: a list of vertices (paths file) or a plan path object.
struct PathSeed<'w, 'a> {
    walk: &'w Walk<'a>,
    at: usize,
}

impl<'de> DeserializeSeed<'de> for PathSeed<'_, '_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> DeResult<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for PathSeed<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a path")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> DeResult<(), A::Error> {
        let field = format!("paths[{}]", self.at);
        let path = Vertices {
            walk: self.walk,
            field: &field,
            plan: false,
        }
        .visit_seq(seq)?;
        self.walk.store(self.at, self.at, path)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> DeResult<(), A::Error> {
        let (w, n) = (self.walk, self.walk.problem.n());
        let field = format!("paths[{}]", self.at);
        let mut seen: HashSet<String> = HashSet::new();
        let (mut robot, mut path) = (None, None);
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) {
                return Err(A::Error::custom(format_args!(
                    "duplicate key `{}`",
                    crate::error::excerpt(&key)
                )));
            }
            match key.as_str() {
                "robot" => {
                    let Unique(r) = map.next_value()?;
                    match r.as_u64() {
                        Some(r) if (r as usize) < n => robot = Some(r as usize),
                        _ => {
                            return Err(w.fail(
                                format!("{field}.robot"),
                                format!(
                                    "must be a robot index in 0..{n} (got {})",
                                    crate::error::excerpt(&r.to_string())
                                ),
                            ))
                        }
                    }
                }
                "vertices" => {
                    let vs = Vertices {
                        walk: w,
                        field: &format!("{field}.vertices"),
                        plan: true,
                    };
                    path = Some(map.next_value_seed(vs)?);
                }
                _ => {
                    map.next_value_seed(Skip)?;
                }
            }
        }
        let robot = robot.ok_or_else(|| w.fail(&field, "a plan path needs a `robot` field"))?;
        let path = path.ok_or_else(|| w.fail(&field, "a plan path needs a `vertices` list"))?;
        w.store(self.at, robot, path)
    }
    refuse_others!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);
}

impl PathSeed<'_, '_> {
    fn refuse<E: serde::de::Error>(&self) -> E {
        self.walk
            .fail(format!("paths[{}]", self.at), "must be a list of vertices")
    }
}

/// A path's vertices: ids in a plan (`plan`), any vertex notation in a paths file.
struct Vertices<'w, 'a, 'f> {
    walk: &'w Walk<'a>,
    field: &'f str,
    plan: bool,
}

impl<'de> DeserializeSeed<'de> for Vertices<'_, '_, '_> {
    type Value = Vec<VertexId>;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> DeResult<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Vertices<'_, '_, '_> {
    type Value = Vec<VertexId>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a list of vertices")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> DeResult<Self::Value, A::Error> {
        let mut path = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 16));
        while let Some(Unique(v)) = seq.next_element()? {
            path.push(self.walk.vertex(&v, self.plan, self.field, path.len())?);
        }
        path.shrink_to_fit();
        Ok(path)
    }
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> DeResult<Self::Value, A::Error> {
        Err(self.refuse())
    }
    refuse_others!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);
}

impl Vertices<'_, '_, '_> {
    fn refuse<E: serde::de::Error>(&self) -> E {
        // `paths[i].vertices` names the plan path itself, as the message says what it needs.
        match self.field.strip_suffix(".vertices") {
            Some(path) if self.plan => self.walk.fail(path, "a plan path needs a `vertices` list"),
            _ => self.walk.fail(self.field, "must be a list of vertices"),
        }
    }
}

/// Any JSON value, read and dropped; its objects must not repeat a key (serde's `IgnoredAny`
/// would let them).
struct Skip;

impl<'de> DeserializeSeed<'de> for Skip {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> DeResult<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Skip {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> DeResult<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> DeResult<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> DeResult<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> DeResult<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> DeResult<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> DeResult<(), E> {
        Ok(())
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> DeResult<(), A::Error> {
        while seq.next_element_seed(Skip)?.is_some() {}
        Ok(())
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> DeResult<(), A::Error> {
        let mut seen: HashSet<String> = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if seen.contains(&key) {
                return Err(A::Error::custom(format_args!(
                    "duplicate key `{}`",
                    crate::error::excerpt(&key)
                )));
            }
            seen.insert(key);
            map.next_value_seed(Skip)?;
        }
        Ok(())
    }
}
