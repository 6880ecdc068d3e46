//! Shared by the subcommands: loading the problem (from a file or from flags) and writing output.

use super::output;
use anyhow::Context;
use ksurv::problem::{read_json, Problem};
use ksurv::Error;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Writes `report` as pretty JSON with a trailing newline (the bytes of `Report::to_json`) to
/// `out` (through [`output::write_with`]), or to stdout when `out` is `None`, serialized
/// straight into the file: a report of a million robots is never held as text.
pub fn write_json(out: Option<&Path>, report: &impl serde::Serialize) -> anyhow::Result<()> {
    let mut fill = |w: &mut dyn std::io::Write| -> std::io::Result<()> {
        serde_json::to_writer_pretty(&mut *w, report).map_err(std::io::Error::from)?;
        w.write_all(b"\n")
    };
    match out {
        Some(p) => output::write_with(p, &mut fill).context("writing output"),
        None => output::stdout_with(&mut fill),
    }
}

/// `--time-limit SECONDS` as a duration, checked by [`ksurv::plan::time_limit`].
pub fn time_limit(t: Option<f64>) -> anyhow::Result<Option<Duration>> {
    Ok(
        t.map(|t| ksurv::plan::time_limit(t, "<flags>", "--time-limit"))
            .transpose()?,
    )
}

/// Loads a problem file, with `k` overridden when given.
pub fn load_problem(path: &Path, k: Option<usize>) -> anyhow::Result<Problem> {
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    problem_from_json(read_json(path)?, &base, &path.display().to_string(), k)
}

/// Parses a problem (relative paths against `base`), with `k` overridden when given, and notes
/// on stderr an endpoint that snapping moved farther than the map's snap tolerance.
pub fn problem_from_json(
    mut value: Value,
    base: &Path,
    label: &str,
    k: Option<usize>,
) -> anyhow::Result<Problem> {
    if let (Some(_), Some(top)) = (k, value.as_object_mut()) {
        // A valid placeholder: the given k is checked below, against the robots' count.
        top.insert("k".into(), 1.into());
    }
    if !label.starts_with('<') {
        output::input("problem file", Path::new(label));
    }
    if let Some(map) = value.get("map").and_then(Value::as_object) {
        for key in ["movingai", "ros", "osm"] {
            if let Some(file) = map.get(key).and_then(Value::as_str) {
                output::input("map file", &base.join(file));
            }
        }
    }
    let mut p = Problem::from_json(&value, base, label)?;
    if let Some(k) = k {
        if k < 1 || k > p.n() {
            return Err(
                Error::input("<flags>", "--k", format!("k = {k} is outside 1..{}", p.n())).into(),
            );
        }
        p.k = k;
    }
    note_far_snaps(&p);
    Ok(p)
}

/// One `note:` line on stderr when an endpoint was snapped farther than the snap tolerance.
fn note_far_snaps(p: &Problem) {
    let Some(tol) = p.snap_tolerance else { return };
    let far: Vec<(usize, &str, f64)> = p
        .snaps
        .iter()
        .enumerate()
        .flat_map(|(i, s)| [(i, "start", s.start_m), (i, "goal", s.goal_m)])
        .filter_map(|(i, end, d)| d.filter(|&d| d > tol).map(|d| (i, end, d)))
        .collect();
    if let Some(&(i, end, d)) = far
        .iter()
        .max_by(|a, b| a.2.total_cmp(&b.2).then(b.0.cmp(&a.0)))
    {
        let robots = {
            let mut r: Vec<usize> = far.iter().map(|f| f.0).collect();
            r.dedup();
            r.len()
        };
        output::note!(
            "note: {}: robot {i}'s {end} is {d} m from the vertex it snapped to, more than the snap tolerance of {tol} m ({robots} robot(s) affected; check the coordinates)",
            p.file
        );
    }
}

/// `--out FILE` as the list [`output::check`] takes.
pub fn out_flag(out: &Option<PathBuf>) -> Vec<(&'static str, &Path)> {
    out.iter().map(|p| ("--out", p.as_path())).collect()
}

/// Path helper for optional outputs.
pub fn opt_path(p: &Option<PathBuf>) -> Option<&Path> {
    p.as_deref()
}

#[cfg(test)]
mod tests {
    /// The streamed report is byte for byte `Report::to_json`.
    #[test]
    fn a_streamed_report_is_its_json() {
        let p = ksurv::paper::environment(1, 1, 1);
        let paths = vec![vec![p.robots[0].start, p.robots[0].goal]];
        let eval = ksurv::eval::Evaluation {
            distribution: vec![0.25, 0.75],
            survival: vec![0.75],
            confidence_interval: None,
            evaluator: ksurv::eval::Evaluator::SubsetTransform,
        };
        let report = ksurv::report::Report::new(&p, 1, &paths, &eval);
        let dir = std::env::temp_dir().join(format!("ksurv-common-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("report.json");
        let r = super::write_json(Some(&file), &report);
        let bytes = std::fs::read(&file);
        let _ = std::fs::remove_dir_all(&dir);
        r.unwrap();
        assert_eq!(bytes.unwrap(), report.to_json().into_bytes());
    }
}
