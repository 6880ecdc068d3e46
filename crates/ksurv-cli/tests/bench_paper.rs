//! `ksurv bench paper` end to end: every output file is written, the CSV has one row per method
//! per k with the documented columns, and the `Survive_k` columns do not depend on the thread count.
//!
//! The runs use one repetition and the hidden `--candidates 12` (instead of w = 100) so that the
//! test stays well under a minute in a debug build; the code paths are those of the full run. The
//! shard test runs `--reps 2 --candidates 6` as one unsplit run and three shards, side by side.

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

fn ksurv(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ksurv"));
    c.args(args).env("RAYON_NUM_THREADS", "1");
    c
}

/// `bench paper --reps 2 --candidates 6 --seed 3` with `extra` flags, started, not awaited.
fn spawn_paper(extra: &[&str]) -> std::process::Child {
    let mut c = ksurv(&[
        "bench",
        "paper",
        "--reps",
        "2",
        "--candidates",
        "6",
        "--seed",
        "3",
    ]);
    c.args(extra)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run ksurv")
}

fn succeeded(out: Output) {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Exit 2 with one `error:` line containing every one of `parts`.
fn refused(out: Output, parts: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    for p in parts {
        assert!(err.contains(p), "`{p}` not in: {err}");
    }
}

/// `table1.md` and `table1.csv` of `dir` without what depends on the split: the `Timing:` line
/// and the five ms columns.
fn untimed(dir: &Path) -> (String, Vec<Vec<String>>) {
    let md = std::fs::read_to_string(dir.join("table1.md")).expect("table1.md");
    let md: Vec<String> = md
        .lines()
        .filter(|l| !l.starts_with("Timing: "))
        .map(|l| {
            if l.starts_with('|') {
                let cells: Vec<&str> = l.split('|').collect();
                [&cells[..2], &cells[7..]].concat().join("|")
            } else {
                l.to_string()
            }
        })
        .collect();
    let csv = csv(dir)
        .into_iter()
        .map(|r| [&r[..7], &r[12..]].concat())
        .collect();
    (md.join("\n"), csv)
}

#[test]
fn bench_shards_merge_into_the_unsplit_tables() {
    let d = temp_dir("shards");
    let (a, b, c, s) = (d.join("A"), d.join("B"), d.join("C"), d.join("s"));
    let p = |x: &Path| x.to_str().expect("utf-8 path").to_string();
    let shard = |i: usize| s.join(format!("shard-{i}.jsonl"));
    // The unsplit run (also writing its units) and the three shards, side by side.
    let all = d.join("all.jsonl");
    let mut jobs = vec![spawn_paper(&["--out", &p(&a), "--jsonl", &p(&all)])];
    for i in 0..3 {
        jobs.push(spawn_paper(&[
            "--shard",
            &format!("{i}/3"),
            "--jsonl",
            &p(&shard(i)),
        ]));
    }
    for j in jobs {
        succeeded(j.wait_with_output().expect("wait"));
    }
    for i in 0..3 {
        let text = std::fs::read_to_string(shard(i)).expect("shard file");
        assert_eq!(text.lines().count(), 2, "6 units, 2 per shard");
    }

    let merge = |files: &[PathBuf], out: &Path| {
        let mut c = ksurv(&["bench", "merge"]);
        c.args(files)
            .arg("--out")
            .arg(out)
            .output()
            .expect("run ksurv")
    };
    succeeded(merge(&[shard(2), shard(0), shard(1)], &b));
    succeeded(merge(std::slice::from_ref(&all), &c));
    let want = untimed(&a);
    assert_eq!(want.1.len(), 48);
    assert_eq!(
        untimed(&b),
        want,
        "merged shards differ from the unsplit run"
    );
    assert_eq!(
        untimed(&c),
        want,
        "the unsplit run's --jsonl merges to its own tables"
    );
    for f in [
        "figure6.svg",
        "figure6.png",
        "figure5-k1.png",
        "figure5-k2.png",
        "figure5-k4.png",
    ] {
        assert!(
            std::fs::metadata(b.join(f)).is_ok_and(|m| m.len() > 100),
            "{f}"
        );
    }
    let timing = std::fs::read_to_string(b.join("table1.md")).unwrap();
    assert!(timing.contains("Timing: merged by `ksurv bench merge` from 3 files"));

    // Refusals: a missing shard, a shard given twice, another sweep, bad lines.
    refused(
        merge(&[shard(0), shard(1)], &c),
        &["unit", "2 of the 6 units are missing: 2, 5", "shard 2/3"],
    );
    refused(
        merge(&[shard(0), shard(1), shard(0), shard(2)], &c),
        &[&format!(
            "{}: line 1: unit: unit 0 is also in {} line 1",
            p(&shard(0)),
            p(&shard(0))
        )],
    );
    let edited = |name: &str, f: &dyn Fn(&str) -> String| {
        let path = d.join(name);
        std::fs::write(&path, f(&std::fs::read_to_string(shard(2)).unwrap())).unwrap();
        path
    };
    let other = edited("other.jsonl", &|t| t.replace("\"seed\":3", "\"seed\":4"));
    refused(
        merge(&[shard(0), shard(1), other.clone()], &c),
        &[
            &p(&other),
            "line 1: sweep.seed: 4 here but 3 in",
            "different sweeps",
        ],
    );
    let unknown = edited("unknown.jsonl", &|t| {
        t.replacen("\"ms\":", "\"msec\":1,\"ms\":", 1)
    });
    refused(
        merge(std::slice::from_ref(&unknown), &c),
        &[&p(&unknown), "line 1: unknown field `msec`"],
    );
    let repeated = edited("repeated.jsonl", &|t| {
        t.replacen("\"format\":1,", "\"format\":1,\"format\":1,", 1)
    });
    refused(
        merge(std::slice::from_ref(&repeated), &c),
        &[&p(&repeated), "line 1", "duplicate key `format`"],
    );
    // Invalid paths: a vertex off the map, an empty path, a step that is not an edge, a wrong
    // start. Each names the file, the line, the trial and the path.
    let first_path = |t: &str| t.find("\"paths\":[[").unwrap() + "\"paths\":[[".len();
    type Edit<'a> = &'a dyn Fn(&str) -> String;
    let invalid: [(&str, Edit, &str); 4] = [
        (
            "off-map",
            &|t| t.replacen("\"paths\":[[0,", "\"paths\":[[0,4294967295,", 1),
            "4294967295",
        ),
        (
            "empty",
            &|t| {
                let i = first_path(t);
                let j = i + t[i..].find(']').unwrap();
                format!("{}{}", &t[..i], &t[j..])
            },
            "empty",
        ),
        (
            "jump",
            &|t| t.replacen("\"paths\":[[0,", "\"paths\":[[0,2499,", 1),
            "2499",
        ),
        (
            "start",
            &|t| t.replacen("\"paths\":[[0,", "\"paths\":[[1,0,", 1),
            "start",
        ),
    ];
    for (name, edit, what) in invalid {
        let bad = edited(&format!("{name}.jsonl"), edit);
        refused(
            merge(&[shard(0), shard(1), bad.clone()], &c),
            &[&p(&bad), "line 1: trials[0].paths[0]", what],
        );
    }
    let huge = edited("huge-ms.jsonl", &|t| {
        let i = t.find("\"ms\":").unwrap() + 5;
        let j = i + t[i..].find(',').unwrap();
        format!("{}1e308{}", &t[..i], &t[j..])
    });
    refused(
        merge(&[shard(0), shard(1), huge.clone()], &c),
        &[
            &p(&huge),
            "line 1: ms: expected milliseconds (a number from 0 to 1e12)",
        ],
    );
    let cut = edited("cut.jsonl", &|t| t[..t.len() - 40].to_string());
    refused(
        merge(&[shard(0), shard(1), cut.clone()], &c),
        &[&p(&cut), "line 2: truncated line"],
    );

    // Bad --shard values, and a shard without --jsonl.
    for bad in ["3/3", "0/0", "1", "a/2", "-1/2"] {
        let out = ksurv(&["bench", "paper", "--reps", "1", "--shard", bad, "--jsonl"])
            .arg(d.join("x.jsonl"))
            .output()
            .unwrap();
        refused(out, &["<flags>: --shard:"]);
    }
    let out = ksurv(&["bench", "paper", "--shard", "0/2"])
        .output()
        .unwrap();
    refused(out, &["--shard", "--jsonl"]);
    let _ = std::fs::remove_dir_all(&d);
}
