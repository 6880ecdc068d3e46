//! The JSON Lines of `bench paper --jsonl`: one line per finished unit, with everything the
//! tables and figures need and the sweep's parameters. Reading is strict: every field is
//! required, unknown fields and repeated keys are refused, and errors name the file, the line
//! and the field. (`bench merge` then checks every path against the environment of its unit.)
//!
//! A line (wrapped here; one line in the file):
//!
//! ```text
//! {"format":1,"sweep":{"ksurv":"0.1.0","reps":2,"seed":3,"candidates":12},"shard":"1/3",
//!  "unit":4,"rep":1,"generator":"penalty","joint":false,"threads":2,"ms":812.4,
//!  "trials":[{"row":5,"method":"penalty + random","k":1,
//!             "ms":{"generation":30.1,"selection":0.2,"replacement":4.5,"improvement":61.0},
//!             "survive":{"selection":0.81,"replacement":0.86,"improvement":0.9},
//!             "paths":[[0,1,51],[0,50,51],...]}, ...]}
//! ```
//!
//! Numbers are written in the shortest form that reads back to the same `f64` (serde_json's
//! `float_roundtrip` reads them exactly), so a merge sees the very values of the run; a
//! `Survive_k` that is not a number is written `null`.

use ksurv::experiment::{self, Setup, Trial, Unit, PHASES};
use ksurv::{Error, Result};
use serde_json::{Map, Value};
use std::fmt::Display;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The version of the line format.
const FORMAT: u64 = 1;
/// Most milliseconds a unit or phase may report: about 31 years (the time limits' own bound),
/// so that no merged table prints a 309-digit sum.
const MAX_MS: f64 = 1e12;

/// The names of the three `Survive_k` values of a trial.
const SURVIVE: [&str; 3] = ["selection", "replacement", "improvement"];

/// The sweep a line belongs to: lines can be merged only when these are equal.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The ksurv version that ran the unit.
    pub ksurv: String,
    /// The run's parameters.
    pub setup: Setup,
}

/// One line read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// The sweep.
    pub sweep: Sweep,
    /// `(I, N)` of the shard that ran the unit (`(0, 1)` for an unsplit run).
    pub shard: (usize, usize),
    /// The unit.
    pub unit: Unit,
}

/// Appends one line per unit to a file, from any thread, flushing each line so that an
/// interrupted shard leaves only whole lines (and at most one truncated last line).
pub struct Writer {
    path: PathBuf,
    file: Mutex<std::fs::File>,
    sweep: Sweep,
    shard: (usize, usize),
}

impl Writer {
    /// Creates (truncates) `path`, and its parent directory if missing.
    pub fn create(path: &Path, setup: Setup, shard: (usize, usize)) -> Result<Writer> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir.display(), e))?;
        }
        let file = std::fs::File::create(path).map_err(|e| Error::io(path.display(), e))?;
        Ok(Writer {
            path: path.to_path_buf(),
            file: Mutex::new(file),
            sweep: Sweep {
                ksurv: env!("CARGO_PKG_VERSION").to_string(),
                setup,
            },
            shard,
        })
    }

    /// Writes `unit`'s line.
    pub fn write(&self, unit: &Unit) -> Result<()> {
        let mut line = encode(&self.sweep, self.shard, unit);
        line.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes())
            .and_then(|_| f.flush())
            .map_err(|e| Error::io(self.path.display(), e))
    }
}

fn float(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// `{"name":value,...}` in the order of `names`.
fn named(names: &[&str], values: &[f64]) -> String {
    let fields: Vec<String> = names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("\"{n}\":{}", float(*v)))
        .collect();
    format!("{{{}}}", fields.join(","))
}

/// The line of `unit` (without the newline), fields in the documented order.
pub fn encode(sweep: &Sweep, shard: (usize, usize), unit: &Unit) -> String {
    let rows = experiment::rows();
    let s = &sweep.setup;
    let trials: Vec<String> = unit
        .trials
        .iter()
        .map(|t| {
            format!(
                "{{\"row\":{},\"method\":{},\"k\":{},\"ms\":{},\"survive\":{},\"paths\":{}}}",
                t.row,
                Value::from(rows[t.row].name()),
                t.k,
                named(&PHASES, &t.ms),
                named(&SURVIVE, &t.survive),
                Value::from(t.paths.clone()),
            )
        })
        .collect();
    format!(
        "{{\"format\":{FORMAT},\"sweep\":{{\"ksurv\":{},\"reps\":{},\"seed\":{},\"candidates\":{}}},\"shard\":\"{}/{}\",\"unit\":{},\"rep\":{},\"generator\":{},\"joint\":{},\"threads\":{},\"ms\":{},\"trials\":[{}]}}",
        Value::from(sweep.ksurv.as_str()),
        s.reps,
        s.seed,
        s.candidates,
        shard.0,
        shard.1,
        unit.index,
        unit.rep,
        Value::from(unit.generator.name()),
        unit.joint,
        rayon::current_num_threads(),
        float(unit.ms),
        trials.join(",")
    )
}

/// Where a value is: file, line and field, for errors.
struct At<'a> {
    file: &'a Path,
    line: usize,
}

impl At<'_> {
    fn err(&self, field: &str, message: impl Display) -> Error {
        let at = if field.is_empty() {
            format!("line {}", self.line)
        } else {
            format!("line {}: {field}", self.line)
        };
        Error::input(self.file.display(), at, message)
    }

    /// `v` as an object with exactly the fields `keys`.
    fn object<'v>(
        &self,
        v: &'v Value,
        field: &str,
        keys: &[&str],
    ) -> Result<&'v Map<String, Value>> {
        let m = v
            .as_object()
            .ok_or_else(|| self.err(field, "expected an object"))?;
        if let Some(k) = m.keys().find(|k| !keys.contains(&k.as_str())) {
            return Err(self.err(field, format!("unknown field `{k}`")));
        }
        if let Some(k) = keys.iter().find(|k| !m.contains_key(**k)) {
            let name = if field.is_empty() {
                k.to_string()
            } else {
                format!("{field}.{k}")
            };
            return Err(self.err(&name, "missing field"));
        }
        Ok(m)
    }

    fn uint(&self, v: &Value, field: &str) -> Result<u64> {
        v.as_u64()
            .ok_or_else(|| self.err(field, format!("expected a whole number, got {v}")))
    }

    fn index(&self, v: &Value, field: &str) -> Result<usize> {
        usize::try_from(self.uint(v, field)?).map_err(|_| self.err(field, "number too large"))
    }

    fn str<'v>(&self, v: &'v Value, field: &str) -> Result<&'v str> {
        v.as_str()
            .ok_or_else(|| self.err(field, format!("expected a string, got {v}")))
    }

    fn ms(&self, v: &Value, field: &str) -> Result<f64> {
        v.as_f64()
            .filter(|x| x.is_finite() && (0.0..=MAX_MS).contains(x))
            .ok_or_else(|| {
                self.err(
                    field,
                    format!(
                        "expected milliseconds (a number from 0 to {MAX_MS:e}), got {}",
                        ksurv::error::excerpt(&v.to_string())
                    ),
                )
            })
    }

    fn probability(&self, v: &Value, field: &str) -> Result<f64> {
        match v {
            Value::Null => Ok(f64::NAN),
            _ => v
                .as_f64()
                .filter(|x| (0.0..=1.0).contains(x))
                .ok_or_else(|| {
                    self.err(
                        field,
                        format!("expected a probability in [0, 1] or null, got {v}"),
                    )
                }),
        }
    }

    fn array<'v>(&self, v: &'v Value, field: &str) -> Result<&'v Vec<Value>> {
        v.as_array()
            .ok_or_else(|| self.err(field, "expected an array"))
    }
}

/// Reads line `line` (1-based) of `file`.
pub fn decode(file: &Path, line: usize, text: &str) -> Result<Line> {
    let at = At { file, line };
    let v: Value = ksurv::problem::parse_json(text.as_bytes()).map_err(|e| {
        if e.is_eof() {
            at.err(
                "",
                format!("truncated line ({e}); was the run interrupted? run its shard again"),
            )
        } else {
            at.err("", format!("invalid JSON: {e}"))
        }
    })?;
    let m = at.object(
        &v,
        "",
        &[
            "format",
            "sweep",
            "shard",
            "unit",
            "rep",
            "generator",
            "joint",
            "threads",
            "ms",
            "trials",
        ],
    )?;
    let format = at.uint(&m["format"], "format")?;
    if format != FORMAT {
        return Err(at.err(
            "format",
            format!("version {format} is not {FORMAT}, the version this ksurv reads"),
        ));
    }
    let sw = at.object(
        &m["sweep"],
        "sweep",
        &["ksurv", "reps", "seed", "candidates"],
    )?;
    let reps = at.index(&sw["reps"], "sweep.reps")?;
    if reps == 0 {
        return Err(at.err("sweep.reps", "must be at least 1"));
    }
    let sweep = Sweep {
        ksurv: at.str(&sw["ksurv"], "sweep.ksurv")?.to_string(),
        setup: Setup {
            reps,
            seed: at.uint(&sw["seed"], "sweep.seed")?,
            candidates: at.index(&sw["candidates"], "sweep.candidates")?,
        },
    };
    let shard =
        super::parse_shard(at.str(&m["shard"], "shard")?).map_err(|e| at.err("shard", e))?;
    let index = at.index(&m["unit"], "unit")?;
    let units = experiment::unit_count(reps);
    if index >= units {
        return Err(at.err(
            "unit",
            format!("{index} is outside 0..{units} ({reps} repetitions)"),
        ));
    }
    if index % shard.1 != shard.0 {
        return Err(at.err(
            "unit",
            format!("unit {index} is not in shard {}/{}", shard.0, shard.1),
        ));
    }
    let keys = experiment::generation_keys();
    let (generator, joint) = keys[index % keys.len()];
    let rep = at.index(&m["rep"], "rep")?;
    if rep != index / keys.len() {
        return Err(at.err(
            "rep",
            format!(
                "unit {index} is repetition {}, not {rep}",
                index / keys.len()
            ),
        ));
    }
    let name = at.str(&m["generator"], "generator")?;
    if name != generator.name() {
        return Err(at.err(
            "generator",
            format!("unit {index} uses `{}`, not `{name}`", generator.name()),
        ));
    }
    if m["joint"].as_bool() != Some(joint) {
        return Err(at.err(
            "joint",
            format!("unit {index} has joint = {joint}, not {}", m["joint"]),
        ));
    }
    at.uint(&m["threads"], "threads")?;
    let ms = at.ms(&m["ms"], "ms")?;

    let rows = experiment::rows();
    let want = experiment::unit_plans(index);
    let list = at.array(&m["trials"], "trials")?;
    if list.len() != want.len() {
        return Err(at.err(
            "trials",
            format!("unit {index} has {} plans, not {}", want.len(), list.len()),
        ));
    }
    let mut trials = Vec::with_capacity(list.len());
    for (j, (t, &(row, k))) in list.iter().zip(&want).enumerate() {
        let f = |name: &str| format!("trials[{j}].{name}");
        let o = at.object(
            t,
            &format!("trials[{j}]"),
            &["row", "method", "k", "ms", "survive", "paths"],
        )?;
        if at.index(&o["row"], &f("row"))? != row || at.index(&o["k"], &f("k"))? != k {
            return Err(at.err(
                &format!("trials[{j}]"),
                format!("expected row {row}, k = {k} here (plans ordered by row, then k)"),
            ));
        }
        if at.str(&o["method"], &f("method"))? != rows[row].name() {
            return Err(at.err(
                &f("method"),
                format!("row {row} is `{}`, not {}", rows[row].name(), o["method"]),
            ));
        }
        let phases = at.object(&o["ms"], &f("ms"), &PHASES)?;
        let mut tms = [0.0; 4];
        for (x, p) in tms.iter_mut().zip(PHASES) {
            *x = at.ms(&phases[p], &f(&format!("ms.{p}")))?;
        }
        let sv = at.object(&o["survive"], &f("survive"), &SURVIVE)?;
        let mut survive = [0.0; 3];
        for (x, p) in survive.iter_mut().zip(SURVIVE) {
            *x = at.probability(&sv[p], &f(&format!("survive.{p}")))?;
        }
        let ps = at.array(&o["paths"], &f("paths"))?;
        if ps.len() != experiment::N {
            return Err(at.err(
                &f("paths"),
                format!("expected {} paths, got {}", experiment::N, ps.len()),
            ));
        }
        let mut paths = Vec::with_capacity(ps.len());
        for (i, p) in ps.iter().enumerate() {
            let field = f(&format!("paths[{i}]"));
            let path = at
                .array(p, &field)?
                .iter()
                .map(|x| {
                    x.as_u64()
                        .and_then(|x| u32::try_from(x).ok())
                        .ok_or_else(|| at.err(&field, format!("expected vertex ids, got {x}")))
                })
                .collect::<Result<Vec<u32>>>()?;
            paths.push(path);
        }
        trials.push(Trial {
            rep,
            row,
            k,
            ms: tms,
            survive,
            paths,
        });
    }
    Ok(Line {
        sweep,
        shard,
        unit: Unit {
            index,
            rep,
            generator,
            joint,
            ms,
            trials,
        },
    })
}

/// Reads `file` line by line and hands each decoded line (with its 1-based number) to `each`;
/// an empty file has no units. The file may be of any size (a shard of the largest `--reps`
/// is over a gigabyte): only one line is held at a time, and each line may be at most
/// [`ksurv::problem::MAX_JSON_BYTES`] long.
pub fn read(file: &Path, each: impl FnMut(usize, Line) -> Result<()>) -> Result<()> {
    read_lines(file, ksurv::problem::MAX_JSON_BYTES, each)
}

/// [`read`] with lines of at most `limit` bytes.
fn read_lines(
    file: &Path,
    limit: u64,
    mut each: impl FnMut(usize, Line) -> Result<()>,
) -> Result<()> {
    use std::io::{BufRead, Read};
    let label = file.display().to_string();
    let mut reader = std::io::BufReader::with_capacity(1 << 16, ksurv::maps::open_input(file)?);
    let mut bytes = Vec::new();
    for number in 1.. {
        bytes.clear();
        let read = (&mut reader)
            .take(limit + 1)
            .read_until(b'\n', &mut bytes)
            .map_err(|e| Error::io(&label, e))?;
        if read == 0 {
            break;
        }
        if bytes.last() == Some(&b'\n') {
            bytes.pop();
        } else if bytes.len() as u64 > limit {
            return Err(Error::input(
                &label,
                format!("line {number}"),
                format!("too large: more than {limit} bytes (problem::MAX_JSON_BYTES)"),
            ));
        }
        if bytes.last() == Some(&b'\r') {
            bytes.pop();
        }
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            Error::input(
                &label,
                format!("line {number}"),
                format!("not UTF-8 text (byte {})", e.valid_up_to()),
            )
        })?;
        if text.trim().is_empty() {
            return Err(Error::input(&label, format!("line {number}"), "empty line"));
        }
        each(number, decode(file, number, text)?)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_reads_back_exactly() {
        let setup = Setup {
            reps: 1,
            seed: 5,
            candidates: 3,
        };
        let units =
            experiment::run_units(&setup, &|u| u == 1 || u == 2, &|_, _| {}, &|_| Ok(())).unwrap();
        let sweep = Sweep {
            ksurv: "x".into(),
            setup,
        };
        for u in units {
            let line = encode(&sweep, (u.index % 2, 2), &u);
            assert!(!line.contains('\n'));
            let back = decode(Path::new("t.jsonl"), 1, &line).unwrap();
            assert_eq!(
                back,
                Line {
                    sweep: sweep.clone(),
                    shard: (u.index % 2, 2),
                    unit: u
                }
            );
            let e = decode(Path::new("t.jsonl"), 7, &line[..line.len() - 3]).unwrap_err();
            assert!(
                e.to_string().starts_with("t.jsonl: line 7: truncated line"),
                "{e}"
            );
            let extra = line.replacen("\"format\":1,", "\"format\":1,\"x\":0,", 1);
            let e = decode(Path::new("t.jsonl"), 2, &extra).unwrap_err();
            assert_eq!(e.to_string(), "t.jsonl: line 2: unknown field `x`");
        }
    }

    /// A file of any size reads back, one line at a time; only a line over the limit is
    /// refused, naming it.
    #[test]
    fn files_are_read_a_line_at_a_time() {
        let setup = Setup {
            reps: 1,
            seed: 2,
            candidates: 3,
        };
        let units = experiment::run_units(&setup, &|u| u == 2, &|_, _| {}, &|_| Ok(())).unwrap();
        let sweep = Sweep {
            ksurv: "x".into(),
            setup,
        };
        let line = encode(&sweep, (0, 1), &units[0]);
        let size = line.len() as u64;
        let dir = std::env::temp_dir().join(format!("ksurv-jsonl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("s.jsonl");
        std::fs::write(&file, format!("{line}\r\n{line}\n")).unwrap();
        // The file is twice the limit; each line fits (a CR before the newline is dropped).
        let mut back = Vec::new();
        let r = read_lines(&file, size + 1, |n, l| {
            back.push((n, l.unit));
            Ok(())
        });
        let e = read_lines(&file, size - 1, |_, _| Ok(())).unwrap_err();
        let _ = std::fs::remove_dir_all(&dir);
        r.unwrap();
        assert_eq!(back, vec![(1, units[0].clone()), (2, units[0].clone())]);
        assert_eq!(
            e.to_string(),
            format!(
                "{}: line 1: too large: more than {} bytes (problem::MAX_JSON_BYTES)",
                file.display(),
                size - 1
            )
        );
    }
}
