//! Shared by the subcommands: loading the problem (from a file or from flags) and writing output.

use anyhow::Context;
use ksurv::problem::Problem;
use ksurv::Error;
use std::path::{Path, PathBuf};

/// Writes `text` to `out`, or to stdout when `out` is `None`.
pub fn write_output(out: Option<&Path>, text: &str) -> anyhow::Result<()> {
    match out {
        Some(p) => std::fs::write(p, text)
            .map_err(|e| Error::io(p.display(), e))
            .context("writing output")?,
        None => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            // A closed pipe (`ksurv ... | head`) is the reader's choice, not an error.
            match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                r => r.map_err(|e| Error::io("<stdout>", e))?,
            }
        }
    }
    Ok(())
}

/// Loads a problem file, with `k` overridden when given.
pub fn load_problem(path: &Path, k: Option<usize>) -> anyhow::Result<Problem> {
    let mut p = Problem::from_file(path)?;
    if let Some(k) = k {
        if k < 1 || k > p.n() {
            return Err(
                Error::input("<flags>", "--k", format!("k = {k} is outside 1..{}", p.n())).into(),
            );
        }
        p.k = k;
    }
    Ok(p)
}

/// Path helper for optional outputs.
pub fn opt_path(p: &Option<PathBuf>) -> Option<&Path> {
    p.as_deref()
}
