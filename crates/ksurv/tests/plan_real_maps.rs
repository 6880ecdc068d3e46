//! A plan on every map in `data/` (MovingAI, ROS, OSM XML, gz and PBF) is valid: each path runs on
//! the map's graph from its robot's start to its goal.

use ksurv::graph::VertexId;
use ksurv::maps::{self, MapSource};
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::problem::{Problem, Robot, TrapSpec};
use std::path::{Path, PathBuf};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

/// The vertex farthest (in hops) from `s` in its component.
fn farthest(g: &ksurv::graph::Graph, s: VertexId) -> VertexId {
    let mut seen = vec![false; g.num_vertices()];
    let mut queue = std::collections::VecDeque::from([s]);
    seen[s as usize] = true;
    let mut last = s;
    while let Some(u) = queue.pop_front() {
        last = u;
        for &v in g.neighbors(u) {
            if !seen[v as usize] {
                seen[v as usize] = true;
                queue.push_back(v);
            }
        }
    }
    last
}

#[test]
fn a_plan_on_every_shipped_map_is_valid() {
    let mut sources = Vec::new();
    for e in std::fs::read_dir(data().join("movingai")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "map") {
            sources.push(MapSource::MovingAi {
                path: p,
                neighborhood: 8,
            });
        }
    }
    sources.sort_by_key(|s| format!("{s:?}"));
    for ros in ["ros/turtlebot3/map.yaml", "ros/nav2/depot.yaml"] {
        sources.push(MapSource::Ros {
            path: data().join(ros),
            neighborhood: 4,
        });
    }
    for osm in [
        "osm/bautzen.osm",
        "osm/monaco.osm.gz",
        "osm/andorra.osm.pbf",
    ] {
        sources.push(MapSource::Osm {
            path: data().join(osm),
            spacing: Some(25.0),
            min_component: ksurv::maps::osm::DEFAULT_MIN_COMPONENT,
        });
    }
    assert_eq!(sources.len(), 16);
    for src in sources {
        let map = maps::load(&src, "test").unwrap_or_else(|e| panic!("{src:?}: {e}"));
        let g = &map.graph;
        // Start in the component of the first vertex with an edge; goal as far as possible.
        let s = (0..g.num_vertices() as VertexId)
            .find(|&v| !g.neighbors(v).is_empty())
            .unwrap();
        let t = farthest(g, s);
        let unit = g.edges().map(|e| e.2).fold(0.0, f64::max).max(1e-9);
        let traps = TrapSpec::Disc {
            radius: unit,
            p: 0.01,
        };
        let robots = vec![
            Robot { start: s, goal: t },
            Robot { start: s, goal: t },
            Robot { start: t, goal: s },
        ];
        let problem =
            Problem::new(map, traps, robots, 2, "test").unwrap_or_else(|e| panic!("{src:?}: {e}"));
        let opts = HeuristicOptions {
            candidates: 4,
            local_maxima: 1,
            ..Default::default()
        };
        let out = plan(&problem, 2, &opts).unwrap_or_else(|e| panic!("{src:?}: {e}"));
        for (i, p) in out.paths.iter().enumerate() {
            problem
                .check_path(i, p)
                .unwrap_or_else(|m| panic!("{src:?} robot {i}: {m}"));
        }
        let s2 = out.evaluation.survive_k(2);
        assert!((0.0..=1.0).contains(&s2), "{src:?}: {s2}");
    }
}
