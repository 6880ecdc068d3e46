//! The independent implementation's expected answers (`data/vectors` in the repository), for all methods.

use ksurv::eval::{evaluate, Method};
use ksurv::problem::Problem;
use std::path::{Path, PathBuf};

/// The repository's `data/` folder (maps and test vectors).
fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

#[test]
fn eval_vectors_match_to_1e9() {
    let dir = data().join("vectors/eval");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("vectors dir")
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(
        files.len() >= 30,
        "expected the test vectors, found {}",
        files.len()
    );
    let mut models = std::collections::BTreeSet::new();
    for f in files {
        let case: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        let label = f.display().to_string();
        let problem = Problem::from_json(&case["problem"], Path::new("."), &label)
            .unwrap_or_else(|e| panic!("{e}"));
        models.insert(
            case["problem"]["traps"]["model"]
                .as_str()
                .unwrap()
                .to_string(),
        );
        let paths = problem
            .parse_paths(&case["paths"], &label)
            .unwrap_or_else(|e| panic!("{e}"));
        let want: Vec<f64> =
            serde_json::from_value(case["expected"]["distribution"].clone()).unwrap();
        let want_s = case["expected"]["survivability"].as_f64().unwrap();
        assert_eq!(case["expected"]["k"].as_u64().unwrap() as usize, problem.k);
        let mut methods = vec![Method::Exact];
        if ksurv::eval::inclusion_exclusion::terms(paths.len())
            <= ksurv::eval::inclusion_exclusion::MAX_TERMS
        {
            methods.push(Method::InclusionExclusion);
        }
        for m in methods {
            let e = evaluate(&problem.traps, &problem.map.graph, &paths, problem.k, m).unwrap();
            assert_eq!(e.distribution.len(), want.len(), "{label}");
            for (a, b) in e.distribution.iter().zip(&want) {
                assert!(
                    (a - b).abs() <= 1e-9,
                    "{label} {m:?}: got {:?}, want {want:?}",
                    e.distribution
                );
            }
            assert!(
                (e.survive_k(problem.k) - want_s).abs() <= 1e-9,
                "{label} {m:?}"
            );
        }
    }
    assert_eq!(models.len(), 4, "vectors cover every model: {models:?}");
}

#[test]
fn movingai_counts_match() {
    let counts: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(data().join("vectors/movingai-counts.json")).unwrap(),
    )
    .unwrap();
    for c in counts.as_array().unwrap() {
        let path = data().join("movingai").join(c["map"].as_str().unwrap());
        for (nb, key) in [(4u8, "edges_4"), (8, "edges_8")] {
            let map = ksurv::maps::grid::load_movingai(&path, nb).unwrap();
            assert_eq!(
                map.graph.num_vertices() as u64,
                c["vertices"].as_u64().unwrap(),
                "{}",
                path.display()
            );
            assert_eq!(
                map.graph.num_edges() as u64,
                c[key].as_u64().unwrap(),
                "{} {nb}",
                path.display()
            );
        }
    }
}
