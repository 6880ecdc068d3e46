//! Running the built `ksurv` binary, shared by the CLI test files.
#![allow(dead_code)] // each test file uses its own part

pub mod http;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// A plan report without its timings: the phases' `ms`, and the `load` phase that `ksurv plan`
/// adds for its own reading of the files (the library's reports, as the server and the
/// defence's attacker give them, have none).
pub fn untimed(mut v: Value) -> Value {
    if let Some(phases) = v.get_mut("phases").and_then(Value::as_array_mut) {
        phases.retain(|p| p["name"] != "load");
        for p in phases {
            if let Some(o) = p.as_object_mut() {
                o.remove("ms");
            }
        }
    }
    v
}

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh, empty temporary directory for one test.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p.display().to_string()
}

/// Runs `ksurv args` in the workspace root.
pub fn ksurv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .output()
        .expect("run ksurv")
}

/// Runs `ksurv args`, which must succeed; returns the JSON on stdout and the stderr text.
pub fn ok_with_stderr(args: &[&str]) -> (Value, String) {
    let out = ksurv(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "ksurv {args:?} failed ({:?}): {stderr}",
        out.status
    );
    let v = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("ksurv {args:?}: stdout is not JSON ({e})"));
    (v, stderr)
}

/// Runs `ksurv args`, which must succeed with nothing on stderr; returns the JSON on stdout.
pub fn ok(args: &[&str]) -> Value {
    let (v, stderr) = ok_with_stderr(args);
    assert!(
        stderr.is_empty(),
        "ksurv {args:?}: unexpected stderr {stderr}"
    );
    v
}

/// Runs `ksurv args`, which must be refused: exit 2 and exactly one `error:` line on stderr,
/// containing every needle. Returns the line.
pub fn refused(args: &[&str], needles: &[&str]) -> String {
    one_error(&ksurv(args), args, needles)
}

/// [`refused`] for a run already made: exit 2, one `error:` line with every needle, nothing on
/// stdout.
pub fn one_error(out: &Output, args: &[&str], needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "ksurv {args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert!(
        lines.len() == 1 && lines[0].starts_with("error: "),
        "ksurv {args:?}: stderr is not one error line: {stderr}"
    );
    for n in needles {
        assert!(
            lines[0].contains(n),
            "ksurv {args:?}: `{n}` not in {stderr}"
        );
    }
    assert!(out.stdout.is_empty(), "ksurv {args:?} printed output");
    lines[0].to_string()
}

/// The vertex ids of every path of a plan.
pub fn paths(plan: &Value) -> Vec<Vec<u64>> {
    plan["paths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            p["vertices"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap())
                .collect()
        })
        .collect()
}

/// The coordinates of robot `i`'s path.
pub fn coords(plan: &Value, i: usize) -> Vec<[f64; 2]> {
    plan["paths"][i]["coords"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()])
        .collect()
}

/// The plan's `survivability`.
pub fn survivability(plan: &Value) -> f64 {
    plan["survivability"].as_f64().unwrap()
}

/// A run of the binary under an address-space limit: its output and its peak resident set.
pub struct LimitedRun {
    pub out: Output,
    pub peak_rss: u64,
}

/// Runs `ksurv args` in `cwd` with its address space limited to `limit` bytes (`RLIMIT_AS`),
/// its output going to files in `out_dir` (no pipe to drain), and reaps it with `wait4` for its
/// peak RSS.
#[allow(clippy::zombie_processes)] // reaped by `wait4`, not by `Child::wait`
pub fn ksurv_limited(cwd: &Path, out_dir: &Path, limit: u64, args: &[&str]) -> LimitedRun {
    use std::os::unix::process::{CommandExt, ExitStatusExt};
    let (so, se) = (out_dir.join("stdout.txt"), out_dir.join("stderr.txt"));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ksurv"));
    cmd.args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&so).expect("stdout file"))
        .stderr(std::fs::File::create(&se).expect("stderr file"));
    // SAFETY: the closure runs in the forked child before `exec`; it only calls `setrlimit`,
    // which is async-signal-safe, and allocates nothing (an OS error is a plain code).
    unsafe {
        cmd.pre_exec(move || {
            let limit = libc::rlimit {
                rlim_cur: limit as libc::rlim_t,
                rlim_max: limit as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let child = cmd.spawn().expect("spawn ksurv");
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: a zeroed `rusage` is a valid value of this plain C struct.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: waits for our own child (not reaped by `Child`, which is never waited on),
        // writing only into the two locals.
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        if r == pid {
            break;
        }
        let e = std::io::Error::last_os_error();
        assert_eq!(e.kind(), std::io::ErrorKind::Interrupted, "wait4: {e}");
    }
    LimitedRun {
        out: Output {
            status: std::process::ExitStatus::from_raw(status),
            stdout: std::fs::read(&so).expect("stdout"),
            stderr: std::fs::read(&se).expect("stderr"),
        },
        peak_rss: usage.ru_maxrss as u64 * 1024,
    }
}

/// Runs a worst case under the address-space limit: it must exit 0 (`refused` empty) or be
/// refused with one `error:` line holding every needle, never panic or abort; prints its
/// peak RSS and time (`--nocapture`).
pub fn worst_case(
    cwd: &Path,
    out_dir: &Path,
    limit: u64,
    what: &str,
    args: &[&str],
    refused: &[&str],
) -> LimitedRun {
    let t = std::time::Instant::now();
    let run = ksurv_limited(cwd, out_dir, limit, args);
    let stderr = String::from_utf8_lossy(&run.out.stderr).into_owned();
    eprintln!(
        "{what}: exit {:?}, peak RSS {:.2} GB, {:.1} s",
        run.out.status.code(),
        run.peak_rss as f64 / 1e9,
        t.elapsed().as_secs_f64()
    );
    assert!(
        matches!(run.out.status.code(), Some(0 | 2)),
        "{what}: ksurv {args:?} ended with {:?}: {stderr}",
        run.out.status
    );
    if refused.is_empty() {
        assert!(
            run.out.status.success(),
            "{what}: ksurv {args:?} failed: {stderr}"
        );
    } else {
        one_error(&run.out, args, refused);
    }
    run
}
