//! Where the commands' output goes: stdout and stderr that a closed pipe does not break, and
//! output files that a failed or concurrent run never leaves partial.
//!
//! * A closed stdout (`ksurv demo | head -1`) is the reader's choice, not an error: what was
//!   meant for it is dropped, the command still writes its files, and it exits 0.
//! * Output files are checked before anything is written ([`check`]): none may be an input or
//!   another output, and each one's folder must exist and take a new file. Each is then written
//!   to a temporary file in its folder and renamed over the target ([`write()`]), so a reader sees
//!   the old file or the new one, never a mix, and a failed run leaves the old one intact.

use ksurv::Error;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Writes `text` to stdout; a closed pipe drops it silently.
pub fn stdout(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r.map_err(|e| Error::io("<stdout>", e))?),
    }
}

/// Writes one line to stderr; errors are ignored (there is nowhere left to report them).
pub fn stderr(line: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{line}");
}

/// `println!` that a closed stdout does not break (returns `anyhow::Result<()>`).
macro_rules! say {
    ($($t:tt)*) => {
        $crate::cmd::output::stdout(&format!("{}\n", format_args!($($t)*)))
    };
}

/// `eprintln!` that a closed stderr does not break.
macro_rules! note {
    ($($t:tt)*) => {
        $crate::cmd::output::stderr(&format!($($t)*))
    };
}

pub(crate) use {note, say};

fn refuse(flag: &str, path: &Path, message: impl std::fmt::Display) -> anyhow::Error {
    Error::input(path.display(), flag, message).into()
}

/// The input files read so far (what they are, canonical path), for [`check`].
static INPUTS: Mutex<Vec<(String, PathBuf)>> = Mutex::new(Vec::new());

/// Records that `path` is an input (`name`: "problem file", "map file", ...): no output may
/// replace it.
pub fn input(name: &str, path: &Path) {
    if let Ok(c) = std::fs::canonicalize(path) {
        let mut inputs = INPUTS.lock().unwrap_or_else(|e| e.into_inner());
        inputs.push((name.to_string(), c));
    }
}

/// Checks the output files `outputs` (flag, path) before any is written: none may be an input
/// recorded by [`input`] or another output (compared as canonical paths), none may be a
/// directory, and each one's folder must exist and accept a new file (tried by creating and
/// removing an empty temporary file in it).
pub fn check(outputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    let canonical = |p: &Path| std::fs::canonicalize(p).ok();
    let inputs = INPUTS.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let mut seen: Vec<(&str, PathBuf)> = Vec::new();
    for &(flag, path) in outputs {
        let target = target(path);
        let full = match (canonical(&target), target.file_name()) {
            (Some(c), _) => c,
            (None, Some(name)) => canonical(&folder(&target))
                .map(|d| d.join(name))
                .unwrap_or_else(|| target.clone()),
            (None, None) => return Err(refuse(flag, path, "is not a file name")),
        };
        if let Some((name, _)) = inputs.iter().find(|(_, c)| *c == full) {
            return Err(refuse(flag, path, format!("is the {name}")));
        }
        if let Some((other, _)) = seen.iter().find(|(_, c)| *c == full) {
            return Err(refuse(flag, path, format!("is also given to {other}")));
        }
        seen.push((flag, full));
        match std::fs::metadata(&target) {
            Ok(m) if m.is_dir() => return Err(refuse(flag, path, "is a directory")),
            Ok(m) if !m.is_file() => continue, // a device or pipe (`/dev/stdout`): written in place
            _ => {}
        }
        let dir = folder(&target);
        if !dir.is_dir() {
            return Err(refuse(
                flag,
                path,
                format!("its folder `{}` does not exist", dir.display()),
            ));
        }
        let probe = temp_name(&target);
        std::fs::File::create(&probe).map_err(|e| {
            refuse(
                flag,
                path,
                format!("cannot create a file in `{}`: {e}", dir.display()),
            )
        })?;
        let _ = std::fs::remove_file(&probe);
    }
    Ok(())
}

/// The file a write to `path` replaces: the target of a symbolic link, else `path`.
fn target(path: &Path) -> PathBuf {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).unwrap_or(path.into()),
        _ => path.to_path_buf(),
    }
}

/// The folder of `path` (`.` for a bare file name).
fn folder(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A fresh hidden name next to `path`, unique to this process.
fn temp_name(path: &Path) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    folder(path).join(format!(
        ".{name}.ksurv-{}-{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ))
}

/// Writes `bytes` to `path` through a temporary file in its folder, renamed over it (keeping
/// an existing file's permissions). A device or pipe (`/dev/stdout`) is written in place.
pub fn write(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let target = target(path);
    let io = |e| -> anyhow::Error { Error::io(path.display(), e).into() };
    let old = std::fs::metadata(&target).ok();
    if old.as_ref().is_some_and(|m| !m.is_file() && !m.is_dir()) {
        return std::fs::write(&target, bytes).map_err(io);
    }
    let temp = temp_name(&target);
    let result = (|| {
        let mut f = std::fs::File::create(&temp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        if let Some(m) = &old {
            f.set_permissions(m.permissions())?;
        }
        drop(f);
        std::fs::rename(&temp, &target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result.map_err(io)
}
