//! The defence on the paper's environment (section VI.A: 50 × 50, 80 obstacles, 5 robots):
//! six hazards of p = 0.5 with a step or a linear lethality of radius 3, at k = 1 and 3: the
//! defence leaves the attacker less than every baseline, except where a tie is forced (both at
//! the least value any placement allows, checked), and its attacker is `ksurv plan`'s. A run
//! takes 6 to 30 s in a release build, so these are ignored by default:
//! `cargo test --release -p ksurv --test defend_paper -- --ignored`.

use ksurv::defend::{defend, Defence, DefenceHazard, DefendOptions, Sites};
use ksurv::plan::{plan_report, Planner};
use ksurv::traps::hazard::{Profile, Shape};
use ksurv::PlanOptions;

/// Every free cell at least 8 from both corners (no hazard reaches the start's or the goal's
/// surroundings, where every route passes).
fn mid_sites(problem: &ksurv::Problem) -> Vec<u32> {
    let g = &problem.map.graph;
    let (s, t) = (
        g.coord(problem.robots[0].start),
        g.coord(problem.robots[0].goal),
    );
    let far = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) >= 8.0;
    (0..g.num_vertices() as u32)
        .filter(|&v| far(g.coord(v), s) && far(g.coord(v), t))
        .collect()
}

fn check(k: usize, lethality: Profile, mid: bool, attacker_time: Option<f64>) {
    let problem = ksurv::paper::environment(1, 5, k);
    let sites = if mid {
        Sites::List(mid_sites(&problem))
    } else {
        Sites::All
    };
    let defence = Defence {
        budget: 6,
        sites,
        hazard: DefenceHazard { p: 0.5, lethality },
    };
    let opts = DefendOptions {
        attacker: PlanOptions {
            time_limit: attacker_time.map(std::time::Duration::from_secs_f64),
            ..Default::default()
        },
        ..Default::default()
    };
    let out = defend(&problem, &defence, &opts, &ksurv::progress::Silent).unwrap();
    let r = &out.report;
    let tag = format!(
        "k {k} {:?} mid {mid} attacker {attacker_time:?}",
        defence.hazard
    );
    let b = &r.baselines;
    for (name, x) in [
        ("random", b.random.attacker_survivability),
        ("shortest-path", b.shortest_path.attacker_survivability),
        ("plan-routes", b.plan_routes.attacker_survivability),
    ] {
        // Not below a baseline only where the defence is proven optimal: each of its hazards
        // meets every route with lethality 1, so that against it the attacker's optimum is
        // exactly (1 - p)^6 times its undefended optimum, the least any placement allows (with
        // probability (1 - p)^6 no hazard is present). A baseline's value can then be lower
        // only by the heuristic attacker's own shortfall on that baseline's problem.
        let proven = blocks_every_route(&problem, &out.sites, &defence.hazard);
        assert!(
            r.attacker_survivability < x || (proven && r.attacker_survivability <= x * 1.001),
            "{tag}: defence {} against {name} {x} (defence proven optimal: {proven})",
            r.attacker_survivability
        );
        if proven {
            let base = match name {
                "random" => &b.random,
                "shortest-path" => &b.shortest_path,
                _ => &b.plan_routes,
            };
            let also =
                blocks_every_route(&problem, &vertices(&problem, &base.sites), &defence.hazard);
            eprintln!(
                "{tag}: the defence is proven optimal; {name} blocks every route too: {also}"
            );
        }
    }
    if attacker_time.is_none() {
        let again = plan_report(
            &out.problem,
            k,
            Planner::Heuristic,
            &PlanOptions::default(),
            &ksurv::progress::Silent,
        )
        .unwrap();
        assert_eq!(again.paths, out.paths, "{tag}");
        assert_eq!(
            again.report.survivability, r.attacker_survivability,
            "{tag}"
        );
    }
    eprintln!(
        "{tag}: defence {:.5} floor {:.5} random {:.5} shortest-path {:.5} plan-routes {:.5}",
        r.attacker_survivability,
        r.method.floor,
        b.random.attacker_survivability,
        b.shortest_path.attacker_survivability,
        b.plan_routes.attacker_survivability
    );
}

/// The vertices of sites in the map's notation (cells `[x, y]`).
fn vertices(problem: &ksurv::Problem, sites: &[serde_json::Value]) -> Vec<u32> {
    sites
        .iter()
        .map(|s| problem.map.resolve_vertex(s).unwrap())
        .collect()
}

/// Does every hazard at `sites` meet every start-goal route with lethality 1? That is: do the
/// vertices it kills surely (closest approach of lethality 1) separate the start from the goal?
fn blocks_every_route(problem: &ksurv::Problem, sites: &[u32], h: &DefenceHazard) -> bool {
    let g = &problem.map.graph;
    let r = problem.robots[0];
    sites.iter().all(|&s| {
        let c = g.coord(s);
        let sure = |v: u32| {
            let p = g.coord(v);
            h.lethality.lethality((p[0] - c[0]).hypot(p[1] - c[1])) >= 1.0
        };
        if sure(r.start) || sure(r.goal) {
            return true;
        }
        let mut seen = vec![false; g.num_vertices()];
        let mut stack = vec![r.start];
        seen[r.start as usize] = true;
        while let Some(v) = stack.pop() {
            if v == r.goal {
                return false;
            }
            for &w in g.neighbors(v) {
                if !seen[w as usize] && !sure(w) {
                    seen[w as usize] = true;
                    stack.push(w);
                }
            }
        }
        true
    })
}

fn linear() -> Profile {
    Profile {
        shape: Shape::Linear { radius: 3.0 },
        peak: 1.0,
    }
}

#[test]
#[ignore = "about 2 minutes in a release build"]
fn paper_environment_default_attacker() {
    for k in [1, 3] {
        for mid in [false, true] {
            check(k, Profile::step(3.0), mid, None);
            check(k, linear(), mid, None);
        }
    }
}

#[test]
#[ignore = "about 4 minutes in a release build"]
fn paper_environment_timed_attacker() {
    for k in [1, 3] {
        for mid in [false, true] {
            check(k, Profile::step(3.0), mid, Some(3.0));
            check(k, linear(), mid, Some(3.0));
        }
    }
}
