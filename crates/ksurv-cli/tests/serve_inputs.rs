//! `ksurv serve`'s inputs and outputs besides plans: the files a problem may read (none on
//! disk, the examples and uploads held in memory, one folder given with `--allow-files`), the
//! scene the page draws, samples, pictures and the progress stream.

mod support;

use serde_json::{json, Value};
use support::http::{demo_problem, post, request, serve};
use support::{root, temp_dir};

#[test]
fn allow_files_opens_one_folder_and_nothing_outside_it() {
    let dir = temp_dir("serve-allow");
    let inside = dir.join("maps");
    std::fs::create_dir_all(&inside).unwrap();
    std::fs::copy(
        root().join("data/movingai/den312d.map"),
        inside.join("den.map"),
    )
    .unwrap();
    let problem = |name: &str| {
        json!({"problem": {
            "map": {"movingai": name, "neighborhood": 8},
            "traps": {"model": "disc", "radius": 3, "p": 0.004},
            "robots": {"count": 2, "start": [10, 10], "goal": [40, 30]}, "k": 1},
            "options": {"candidates": 10}})
    };
    // Without the flag, no file is read.
    let server = serve(&[]);
    let r = post(&server.addr, "/api/plan", &problem("maps/den.map"));
    assert_eq!(r.status, 400);
    assert!(
        r.error()
            .starts_with("problem: map.movingai: names the file"),
        "{}",
        r.error()
    );
    drop(server);
    let server = serve(&["--allow-files", inside.to_str().unwrap()]);
    let r = post(&server.addr, "/api/plan", &problem("den.map"));
    assert_eq!(r.status, 200, "{}", r.error());
    let outside = root().join("data/movingai/den312d.map");
    std::os::unix::fs::symlink(&outside, inside.join("link.map")).unwrap();
    for name in [
        "../maps/../../x.map".to_string(),
        outside.display().to_string(),
        "link.map".to_string(),
    ] {
        let r = post(&server.addr, "/api/plan", &problem(&name));
        assert_eq!(
            r.status,
            400,
            "{name}: {}",
            String::from_utf8_lossy(&r.body)
        );
        assert!(
            r.error().starts_with("problem: map.movingai: "),
            "{name}: {}",
            r.error()
        );
        assert!(
            !r.error().contains(inside.to_str().unwrap()),
            "{}",
            r.error()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn examples_and_uploads_are_read_from_memory() {
    let server = serve(&[]);
    let a = &server.addr;
    let ex = request(a, "GET", "/api/examples", b"").json();
    let list = ex["examples"].as_array().unwrap();
    assert!(list.len() >= 5);
    for e in list {
        let r = post(a, "/api/scene", &json!({"problem": e["problem"]}));
        assert_eq!(r.status, 200, "{}: {}", e["name"], r.error());
        let s = r.json();
        assert!(s["robots"].as_array().is_some_and(|r| !r.is_empty()));
    }
    // A MovingAI map uploaded: a problem on it that plans.
    let map = std::fs::read(root().join("data/movingai/den312d.map")).unwrap();
    use base64::Engine;
    let b64 = base64::engine::general_purpose::STANDARD.encode(map);
    let r = post(
        a,
        "/api/upload",
        &json!({"files": [{"name": "den.map", "base64": b64}], "template": demo_problem()}),
    );
    assert_eq!(r.status, 200, "{}", r.error());
    let up = r.json();
    let name = up["names"][0].as_str().unwrap();
    assert!(
        name.starts_with("uploads/") && name.ends_with("/den.map"),
        "{name}"
    );
    let r = post(
        a,
        "/api/plan",
        &json!({"problem": up["problem"], "options": {"candidates": 10}}),
    );
    assert_eq!(r.status, 200, "{}", r.error());
    // A ROS map and its image.
    let files: Vec<Value> = ["map.yaml", "map.pgm"]
        .iter()
        .map(|f| {
            let bytes = std::fs::read(root().join("data/ros/turtlebot3").join(f)).unwrap();
            json!({"name": f, "base64": base64::engine::general_purpose::STANDARD.encode(bytes)})
        })
        .collect();
    let r = post(a, "/api/upload", &json!({"files": files}));
    assert_eq!(r.status, 200, "{}", r.error());
    let r = post(a, "/api/scene", &json!({"problem": r.json()["problem"]}));
    assert_eq!(r.json()["frame"], "world");
    // Hostile names are refused.
    let r = post(
        a,
        "/api/upload",
        &json!({"files": [{"name": "../x.map", "base64": "AA=="}]}),
    );
    assert_eq!(r.status, 400);
    assert!(
        r.error().starts_with("request: files[0].name:"),
        "{}",
        r.error()
    );
}

#[test]
fn scene_sample_render_and_stream() {
    let server = serve(&[]);
    let a = &server.addr;
    let problem = demo_problem();
    let s = post(a, "/api/scene", &json!({"problem": problem})).json();
    assert_eq!(s["kind"], "grid");
    assert_eq!(s["grid"]["width"], 50);
    assert_eq!(s["uniform"]["model"], "disc");
    assert_eq!(s["editable"], true);
    let plan = post(a, "/api/plan", &json!({"problem": problem})).json();
    let sample = post(
        a,
        "/api/sample",
        &json!({"problem": problem, "paths": plan, "options": {"seed": 4}}),
    )
    .json();
    let arrived = sample["arrived"].as_array().unwrap();
    assert_eq!(arrived.len(), 5);
    assert_eq!(
        sample["survivors"].as_u64().unwrap() as usize,
        arrived.iter().filter(|a| a.as_bool() == Some(true)).count()
    );
    // The SVG equals `ksurv render --traps-seed`.
    let r = post(
        a,
        "/api/render?format=svg",
        &json!({"problem": problem, "paths": plan, "options": {"traps_seed": 4}}),
    );
    assert_eq!(r.status, 200);
    let dir = temp_dir("serve-render");
    let plan_file = support::write(&dir, "plan.json", plan.to_string());
    let svg = dir.join("p.svg");
    let problem_file = root().join("docs/demo-problem.json");
    let out = support::ksurv(&[
        "render",
        problem_file.to_str().unwrap(),
        &plan_file,
        "--svg",
        svg.to_str().unwrap(),
        "--traps-seed",
        "4",
    ]);
    assert!(out.status.success());
    assert_eq!(r.body, std::fs::read(&svg).unwrap());
    let png = post(a, "/api/render?format=png", &json!({"problem": problem}));
    assert_eq!(&png.body[1..4], b"PNG");
    // The stream: progress events, then the result, which equals the plain plan.
    let r = post(a, "/api/plan/stream", &json!({"problem": problem}));
    let text = String::from_utf8_lossy(&r.body).to_string();
    assert!(text.contains("event: progress"), "{text}");
    // An event's data may span lines: each is a `data:` line, joined by newlines.
    let result: String = text
        .split("event: result\n")
        .nth(1)
        .and_then(|t| t.split("\n\n").next())
        .expect("a result event")
        .lines()
        .map(|l| {
            l.strip_prefix("data: ")
                .or(l.strip_prefix("data:"))
                .unwrap_or(l)
        })
        .collect::<Vec<_>>()
        .join("\n");
    let got: Value = serde_json::from_str(&result).unwrap();
    assert_eq!(got["paths"], plan["paths"]);
    assert_eq!(got["survivability"], plan["survivability"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every flag of `ksurv serve --help` is applied: a check for each (the others are in the tests
/// above: `--bind` port 0 in each, `--allow-files`, `--slots` and `--queue` in serve.rs).
#[test]
fn every_serve_flag_is_applied() {
    let help = support::ksurv(&["serve", "--help"]);
    let listed: std::collections::BTreeSet<String> = String::from_utf8_lossy(&help.stdout)
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            l.starts_with("--")
                .then(|| l.split([' ', '<', ',']).next().unwrap_or("").to_string())
        })
        .filter(|f| f != "--help")
        .collect();
    let checked = [
        "--allow-files",
        "--bind",
        "--queue",
        "--request-timeout",
        "--slots",
        "--upload-mb",
    ];
    assert_eq!(
        listed,
        checked.iter().map(|s| s.to_string()).collect(),
        "a serve flag without a check"
    );
    // --slots and --queue: the health report shows them.
    let server = serve(&[
        "--slots",
        "3",
        "--queue",
        "5",
        "--request-timeout",
        "1",
        "--upload-mb",
        "1",
    ]);
    let a = &server.addr;
    let h = request(a, "GET", "/api/health", b"").json();
    assert_eq!(
        (h["plans"]["slots"].as_u64(), h["plans"]["queue"].as_u64()),
        (Some(3), Some(5))
    );
    assert_eq!(h["uploads"]["cap"], 1 << 20);
    // --request-timeout: a time limit above it is refused, a plan without one is stopped at it.
    let p = demo_problem();
    let r = post(
        a,
        "/api/plan",
        &json!({"problem": p, "options": {"time_limit": 2}}),
    );
    assert_eq!(r.status, 400);
    assert!(
        r.error()
            .starts_with("options: time_limit: is over the server's limit of 1 seconds"),
        "{}",
        r.error()
    );
    let t0 = std::time::Instant::now();
    let r = post(
        a,
        "/api/plan",
        &json!({"problem": p, "options": {"candidates": 100000, "local_maxima": 1000}}),
    );
    assert_eq!(r.status, 408, "{}", String::from_utf8_lossy(&r.body));
    assert!(t0.elapsed() < std::time::Duration::from_secs(5));
    // --upload-mb: two megabytes are refused.
    use base64::Engine;
    let big = base64::engine::general_purpose::STANDARD.encode(vec![b'.'; 2 << 20]);
    let r = post(
        a,
        "/api/upload",
        &json!({"files": [{"name": "big.map", "base64": big}]}),
    );
    assert_eq!(r.status, 413, "{}", r.error());
    assert!(r.error().contains("upload cap"), "{}", r.error());
    // Refused values.
    for (flag, value, needle) in [
        ("--slots", "0", "--slots: must be at least 1"),
        (
            "--request-timeout",
            "0",
            "--request-timeout: 0 must be a positive number",
        ),
        ("--bind", "nowhere", "--bind"),
    ] {
        let out = support::ksurv(&["serve", flag, value]);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error:") && err.contains(needle),
            "{flag} {value}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
