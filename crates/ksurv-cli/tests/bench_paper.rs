//! `ksurv bench paper` end to end: every output file is written, the CSV has one row per method
//! per k with the SPEC's columns, and the `Survive_k` columns do not depend on the thread count.
//!
//! The runs use one repetition and the hidden `--candidates 12` (instead of w = 100) so that the
//! test stays well under a minute in a debug build; the code paths are those of the full run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ksurv-bench-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn bench(out: &Path, threads: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args([
            "bench",
            "paper",
            "--reps",
            "1",
            "--candidates",
            "12",
            "--seed",
            "3",
            "--out",
        ])
        .arg(out)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run ksurv")
}

const HEADER: &str = "k,method,generator,selector,mode,ours,reps,generation_ms,selection_ms,replacement_ms,improvement_ms,total_ms,survive_selection,survive_replacement,survive_improvement";

/// The CSV's lines split into fields, without the header (checked here).
fn csv(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("table1.csv")).expect("table1.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HEADER));
    lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn bench_paper_writes_everything_and_is_thread_independent() {
    let one = temp_dir("t1");
    let out = bench(&one, "1");
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    for f in [
        "table1.md",
        "table1.csv",
        "figure6.svg",
        "figure6.png",
        "figure5-k1.png",
        "figure5-k2.png",
        "figure5-k4.png",
    ] {
        let bytes = std::fs::read(one.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(bytes.len() > 100, "{f} is nearly empty");
        if f.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f} is not a PNG");
        }
    }
    let svg = std::fs::read_to_string(one.join("figure6.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("k = 4") && svg.contains("ksurv default"));
    let md = std::fs::read_to_string(one.join("table1.md")).unwrap();
    assert!(md.contains("### k = 1") && md.contains("### k = 4"));
    assert!(
        md.contains("19533.3") && md.contains("75144.8"),
        "the paper's Table I is beside ours"
    );

    let rows = csv(&one);
    assert_eq!(rows.len(), 48, "12 methods x 4 values of k");
    for &k in &["1", "2", "3", "4"] {
        let ks: Vec<_> = rows.iter().filter(|r| r[0] == k).collect();
        assert_eq!(ks.len(), 12);
        assert_eq!(
            ks.iter().filter(|r| r[5] == "true").count(),
            1,
            "one row is ours"
        );
        assert_eq!(ks.iter().filter(|r| r[4] == "paper").count(), 11);
    }
    for r in &rows {
        assert_eq!(r.len(), 15, "{r:?}");
        let v: Vec<f64> = r[7..].iter().map(|x| x.parse().expect("number")).collect();
        assert!(v[..5].iter().all(|&ms| ms >= 0.0), "{r:?}");
        let total: f64 = v[..4].iter().sum();
        assert!(
            (total - v[4]).abs() < 0.01,
            "total is the sum of the phases: {r:?}"
        );
        let (sel, rep, imp) = (v[5], v[6], v[7]);
        assert!((0.0..=1.0).contains(&sel) && sel > 0.0, "{r:?}");
        assert!(
            rep >= sel - 1e-6 && imp >= rep - 1e-6,
            "local search never loses: {r:?}"
        );
    }

    let two = temp_dir("t2");
    let out = bench(&two, "2");
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, b) = (rows, csv(&two));
    assert_eq!(a.len(), b.len());
    let keep = |r: &Vec<String>| [&r[..7], &r[12..]].concat();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(
            keep(x),
            keep(y),
            "non-timing columns differ between 1 and 2 threads"
        );
    }
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&two);
}

#[test]
fn bench_paper_rejects_zero_reps() {
    let out = Command::new(env!("CARGO_BIN_EXE_ksurv"))
        .args(["bench", "paper", "--reps", "0", "--out"])
        .arg(temp_dir("zero"))
        .output()
        .expect("run ksurv");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error:"));
}
