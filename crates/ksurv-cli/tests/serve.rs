//! `ksurv serve` against a server on an ephemeral port: its answers equal the CLI's (timings
//! aside), bad requests get a 4xx with the CLI's kind of message and the server lives on, the
//! limits hold (body size, the plan slots and queue), and a client that goes away cancels its
//! plan.

mod support;

use serde_json::{json, Value};
use std::io::Write;
use std::net::TcpStream;
use std::time::{Duration, Instant};
use support::http::{demo_problem, post, request, serve};
use support::{ok as cli, root, untimed};

#[test]
fn plan_and_eval_equal_the_cli() {
    let server = serve(&[]);
    let a = &server.addr;
    let health = request(a, "GET", "/api/health", b"");
    assert_eq!(health.status, 200);
    assert_eq!(health.json()["status"], "ok");
    let problem = demo_problem();
    let file = root().join("docs/demo-problem.json");
    let file = file.to_str().unwrap();
    for (options, flags) in [
        (json!({}), vec![]),
        (
            json!({"seed": 3, "candidates": 30, "k": 2, "generate": "k-shortest"}),
            vec![
                "--seed",
                "3",
                "--candidates",
                "30",
                "-k",
                "2",
                "--generate",
                "k-shortest",
            ],
        ),
    ] {
        let r = post(
            a,
            "/api/plan",
            &json!({"problem": problem, "options": options}),
        );
        assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
        let mut args = vec!["plan", file];
        args.extend(flags.iter().copied());
        let want = cli(&args);
        assert_eq!(
            untimed(r.json()),
            untimed(want.clone()),
            "options {options}"
        );
        // eval of the plan, exact and Monte Carlo.
        let dir = std::env::temp_dir().join(format!("ksurv-serve-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let plan_file = dir.join("plan.json");
        std::fs::write(&plan_file, want.to_string()).unwrap();
        let pf = plan_file.to_str().unwrap();
        let k = want["k"].as_u64().unwrap().to_string();
        for (eval_opts, eval_flags) in [
            (json!({"k": want["k"]}), vec!["-k", &k]),
            (
                json!({"k": want["k"], "method": "monte-carlo", "samples": 2000, "seed": 5}),
                vec![
                    "-k",
                    &k,
                    "--method",
                    "monte-carlo",
                    "--samples",
                    "2000",
                    "--seed",
                    "5",
                ],
            ),
        ] {
            let r = post(
                a,
                "/api/eval",
                &json!({"problem": problem, "paths": want, "options": eval_opts}),
            );
            assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
            let mut args = vec!["eval", file, pf];
            args.extend(eval_flags.iter().copied());
            assert_eq!(r.json(), cli(&args), "eval options {eval_opts}");
        }
        // The paths as a list of coordinate lists give the same evaluation.
        let coords: Vec<Value> = want["paths"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["coords"].clone())
            .collect();
        let r = post(
            a,
            "/api/eval",
            &json!({"problem": problem, "paths": coords, "options": {"k": want["k"]}}),
        );
        assert_eq!(r.json()["survivability"], want["survivability"]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn bad_requests_get_a_4xx_with_the_message_and_the_server_lives_on() {
    let server = serve(&[]);
    let a = &server.addr;
    let p = demo_problem();
    let mut file_problem = p.clone();
    file_problem["map"] = json!({"movingai": root().join("data/movingai/den312d.map")});
    let mut k0 = p.clone();
    k0["k"] = json!(0);
    let cases: Vec<(&str, Vec<u8>, u16, &str)> = vec![
        ("bad JSON", b"{bad".to_vec(), 400, "request: invalid JSON"),
        (
            "k = 0",
            json!({"problem": p, "options": {"k": 0}})
                .to_string()
                .into_bytes(),
            400,
            "options: k: k = 0 is outside 1..5",
        ),
        (
            "k = 0 in the problem",
            json!({"problem": k0}).to_string().into_bytes(),
            400,
            "problem: k: ",
        ),
        (
            "unknown option",
            json!({"problem": p, "options": {"candidatez": 3}})
                .to_string()
                .into_bytes(),
            400,
            "options: candidatez: unknown option",
        ),
        (
            "unknown field",
            json!({"problem": p, "extra": 1}).to_string().into_bytes(),
            400,
            "request: extra: unknown field",
        ),
        (
            "a file path",
            json!({"problem": file_problem}).to_string().into_bytes(),
            400,
            "problem: map.movingai: names the file",
        ),
        (
            "a negative time limit",
            json!({"problem": p, "options": {"time_limit": -1}})
                .to_string()
                .into_bytes(),
            400,
            "options: time_limit: -1 must be a positive number of seconds",
        ),
    ];
    for (what, body, status, message) in cases {
        let r = request(a, "POST", "/api/plan", &body);
        assert_eq!(
            r.status,
            status,
            "{what}: {}",
            String::from_utf8_lossy(&r.body)
        );
        assert!(r.error().starts_with(message), "{what}: {}", r.error());
        assert!(!r.error().contains('\n'));
    }
    assert_eq!(request(a, "GET", "/api/health", b"").status, 200);
}

#[test]
fn bodies_past_the_limit_get_413() {
    let server = serve(&[]);
    let a = &server.addr;
    let body = vec![b' '; 80 << 20];
    let r = request(a, "POST", "/api/plan", &body);
    assert_eq!(r.status, 413, "{}", String::from_utf8_lossy(&r.body));
    assert!(r.error().contains("too large"), "{}", r.error());
    assert_eq!(request(a, "GET", "/api/health", b"").status, 200);
}

/// Sixteen plans at once against two slots and a queue of four: each is answered 200 or 503
/// (with Retry-After), none is lost, and the server is healthy and idle after.
#[test]
fn concurrent_plans_are_answered_or_turned_away() {
    let server = serve(&["--slots", "2", "--queue", "4"]);
    let a = server.addr.clone();
    let body = json!({"problem": demo_problem(), "options": {"time_limit": 0.5}});
    let handles: Vec<_> = (0..16)
        .map(|_| {
            let (a, body) = (a.clone(), body.clone());
            std::thread::spawn(move || post(&a, "/api/plan", &body))
        })
        .collect();
    let mut ok = 0;
    let mut busy = 0;
    for h in handles {
        let r = h.join().expect("a request thread");
        match r.status {
            200 => {
                assert!(r.json()["survivability"].as_f64().unwrap() > 0.0);
                ok += 1;
            }
            503 => {
                assert!(r.headers.iter().any(|(k, _)| k == "retry-after"));
                assert!(r.error().contains("busy"), "{}", r.error());
                busy += 1;
            }
            s => panic!("status {s}: {}", String::from_utf8_lossy(&r.body)),
        }
    }
    assert_eq!(ok + busy, 16);
    assert!(ok >= 2, "{ok} answered, {busy} turned away");
    let h = request(&a, "GET", "/api/health", b"").json();
    assert_eq!(h["plans"]["running"], 0, "{h}");
    assert_eq!(h["plans"]["queued"], 0, "{h}");
}

/// CPU seconds the process has used (user + system), from /proc.
fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // Fields 14 and 15 (utime, stime), counted from the state field (3) after the name.
    (f.get(11).unwrap_or(&0.0) + f.get(12).unwrap_or(&0.0)) / 100.0
}

/// A client that goes away cancels its plan: the slot frees and the CPU goes idle.
#[test]
fn a_disconnect_cancels_its_plan() {
    let server = serve(&[]);
    let a = server.addr.clone();
    let body = json!({"problem": demo_problem(), "options": {"time_limit": 60, "candidates": 400}})
        .to_string();
    for path in ["/api/plan", "/api/plan/stream"] {
        let mut s = TcpStream::connect(&a).unwrap();
        write!(
            s,
            "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        )
        .unwrap();
        let t0 = Instant::now();
        while request(&a, "GET", "/api/health", b"").json()["plans"]["running"] != 1 {
            assert!(
                t0.elapsed() < Duration::from_secs(10),
                "{path}: the plan did not start"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        std::thread::sleep(Duration::from_millis(500));
        drop(s);
        let t0 = Instant::now();
        while request(&a, "GET", "/api/health", b"").json()["plans"]["running"] != 0 {
            assert!(
                t0.elapsed() < Duration::from_secs(5),
                "{path}: the plan was not cancelled"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let pid = server.child.id();
        let c0 = cpu_seconds(pid);
        std::thread::sleep(Duration::from_secs(1));
        let used = cpu_seconds(pid) - c0;
        assert!(
            used < 0.2,
            "{path}: {used} CPU seconds in the second after the disconnect"
        );
    }
}

/// Hostile clients: garbage in place of HTTP, idle connections, headers that never end, and
/// bodies shorter than they claim. The server answers what it can, closes the rest, and stays
/// healthy; a connection that sends no complete headers is closed within the header deadline.
#[test]
fn hostile_clients_do_not_take_the_server_down() {
    use std::io::Read;
    let server = serve(&[]);
    let a = server.addr.clone();
    // A hundred idle connections and a trickle of headers that never ends.
    let idle: Vec<TcpStream> = (0..100).map(|_| TcpStream::connect(&a).unwrap()).collect();
    let mut trickle = TcpStream::connect(&a).unwrap();
    trickle
        .write_all(b"POST /api/plan HTTP/1.1\r\nHost: x\r\n")
        .unwrap();
    // Garbage, from many threads at once.
    let garbage: Vec<_> = (0..32)
        .map(|i| {
            let a = a.clone();
            std::thread::spawn(move || {
                let mut s = TcpStream::connect(&a).unwrap();
                s.set_read_timeout(Some(Duration::from_secs(15))).unwrap();
                let junk: Vec<u8> = (0..4096u32).map(|j| (j * 31 + i) as u8).collect();
                let _ = s.write_all(&junk);
                let mut out = Vec::new();
                let _ = s.read_to_end(&mut out);
            })
        })
        .collect();
    for g in garbage {
        g.join().unwrap();
    }
    // A body shorter than its Content-Length, then the client goes.
    {
        let mut s = TcpStream::connect(&a).unwrap();
        let _ = s.write_all(
            b"POST /api/plan HTTP/1.1\r\nHost: x\r\nContent-Length: 1000\r\n\r\n{\"problem\":",
        );
    }
    let h = request(&a, "GET", "/api/health", b"");
    assert_eq!(h.status, 200);
    // The trickling connection is closed by the header deadline (10 s).
    trickle
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    let t0 = Instant::now();
    let mut buf = Vec::new();
    let _ = trickle.read_to_end(&mut buf);
    assert!(
        t0.elapsed() < Duration::from_secs(15),
        "open after {:?}",
        t0.elapsed()
    );
    drop(idle);
    let r = post(
        &a,
        "/api/plan",
        &json!({"problem": demo_problem(), "options": {"candidates": 10}}),
    );
    assert_eq!(r.status, 200);
}

/// The complete search through the API equals `ksurv plan --method exact` (its bound too).
#[test]
fn the_exact_method_equals_the_cli() {
    let server = serve(&[]);
    let dir = support::temp_dir("serve-exact");
    let problem = json!({
        "map": {"grid": ["......", ".@@.@.", "......", ".@.@@.", "......"]},
        "traps": {"model": "disc", "radius": 1, "p": 0.1},
        "robots": {"count": 3, "start": [0, 0], "goal": [5, 4]}, "k": 2
    });
    let file = support::write(&dir, "tiny.json", problem.to_string());
    for (options, flags) in [
        (json!({"method": "exact"}), vec!["--method", "exact"]),
        (
            json!({"method": "exact", "node_limit": 5, "k": 1}),
            vec!["--method", "exact", "--node-limit", "5", "-k", "1"],
        ),
    ] {
        let r = post(
            &server.addr,
            "/api/plan",
            &json!({"problem": problem, "options": options}),
        );
        assert_eq!(r.status, 200, "{}", r.error());
        let mut args = vec!["plan", file.as_str()];
        args.extend(flags);
        assert_eq!(untimed(r.json()), untimed(cli(&args)), "{options}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
