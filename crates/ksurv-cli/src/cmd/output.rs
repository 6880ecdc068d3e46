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
use std::sync::{Mutex, PoisonError};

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

/// The temporary files being written now, removed by [`remove_temporaries`] when a signal ends
/// the process.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes the temporary files being written; called on SIGINT, SIGTERM and SIGHUP before the
/// process exits, so that an interrupted `--out` write leaves nothing behind.
pub fn remove_temporaries() {
    let list = TEMPORARIES.lock().unwrap_or_else(PoisonError::into_inner);
    for p in list.iter() {
        let _ = std::fs::remove_file(p);
    }
}

fn register(temp: &Path, add: bool) {
    let mut list = TEMPORARIES.lock().unwrap_or_else(PoisonError::into_inner);
    if add {
        list.push(temp.to_path_buf());
    } else {
        list.retain(|p| p != temp);
    }
}

/// Removes the temporary files that dead ksurv processes left in `dir` (`kill -9` runs no
/// handler): names `.NAME.ksurv-PID-N.tmp` whose PID is not a running process here and that
/// were last written [`STALE_AFTER`] ago or more (a folder shared with other machines may hold
/// a running writer's file under a PID this one does not know). Only where `/proc` tells which
/// processes run (Linux); elsewhere nothing is removed.
fn sweep(dir: &Path) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(pid) = stale_pid(name) else { continue };
        let old = entry
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age >= STALE_AFTER);
        if pid != me && old && !proc.join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// How long a dead process's temporary file must have been left before a write sweeps it.
const STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(600);

/// The PID in a temporary name `.NAME.ksurv-PID-N.tmp`, if `name` is one.
fn stale_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (_, tail) = rest.rsplit_once(".ksurv-")?;
    let (pid, n) = tail.split_once('-')?;
    n.parse::<u64>().ok()?;
    pid.parse().ok()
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
    write_with(path, &mut |w| w.write_all(bytes))
}

/// [`write()`] of what `fill` writes, streamed through a buffer: the output is never held in
/// memory whole (a plan of a million robots runs to gigabytes).
pub fn write_with(
    path: &Path,
    fill: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let target = target(path);
    let io = |e| -> anyhow::Error { Error::io(path.display(), e).into() };
    let buffered =
        |f: std::fs::File, fill: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>| {
            let mut w = std::io::BufWriter::with_capacity(1 << 16, f);
            fill(&mut w)?;
            w.into_inner().map_err(std::io::IntoInnerError::into_error)
        };
    let old = std::fs::metadata(&target).ok();
    if old.as_ref().is_some_and(|m| !m.is_file() && !m.is_dir()) {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&target)
            .map_err(io)?;
        return buffered(f, fill).map(drop).map_err(io);
    }
    sweep(&folder(&target));
    let temp = temp_name(&target);
    register(&temp, true);
    let result = (|| {
        let f = buffered(std::fs::File::create(&temp)?, fill)?;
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
    register(&temp, false);
    result.map_err(io)
}

/// Streams what `fill` writes to stdout through a buffer; a closed pipe drops the rest
/// silently, as [`stdout`] does.
pub fn stdout_with(
    fill: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let out = std::io::stdout().lock();
    let mut w = std::io::BufWriter::with_capacity(1 << 16, out);
    match fill(&mut w).and_then(|_| w.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r.map_err(|e| Error::io("<stdout>", e))?),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_recognised() {
        let t = temp_name(Path::new("dir/plan.json"));
        let name = t.file_name().unwrap().to_str().unwrap();
        assert_eq!(stale_pid(name), Some(std::process::id()));
        assert_eq!(stale_pid(".a.b.ksurv-123-4.tmp"), Some(123));
        for other in [
            "plan.json",
            ".plan.json.tmp",
            ".x.ksurv-12.tmp",
            ".x.ksurv-a-1.tmp",
        ] {
            assert_eq!(stale_pid(other), None, "{other}");
        }
    }
}
