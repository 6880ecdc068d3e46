//! The defended problem: the original with the placed hazards appended as one `hazards` model,
//! built in memory ([`defended`]) or as problem JSON ([`defended_json`]) that parses to the
//! same problem, so that the attacker's plan can be re-checked with `ksurv plan` on the file.

use super::{DefenceHazard, Sites};
use crate::graph::VertexId;
use crate::maps::{grid::GridFrame, Map, MapKind};
use crate::problem::{Problem, TrapSpec};
use crate::traps::hazard::{Hazard, Profile, Shape};
use crate::{Error, Result};
use serde_json::{json, Value};

/// The candidate sites: the listed ones, or every vertex that is no robot's start or goal,
/// ascending. Errors when `"all"` leaves no vertex, or a listed vertex is out of range.
///
/// ```
/// use ksurv::defend::{candidate_sites, Sites};
/// let p = ksurv::Problem::builder()
///     .grid(&["...."], ksurv::Neighborhood::Four)
///     .disc_traps(0.5, 0.1)
///     .robots(1, (0, 0), (3, 0))
///     .build()?;
/// assert_eq!(candidate_sites(&p, &Sites::All)?, vec![1, 2]);
/// # Ok::<(), ksurv::Error>(())
/// ```
pub fn candidate_sites(problem: &Problem, sites: &Sites) -> Result<Vec<VertexId>> {
    let nv = problem.map.graph.num_vertices();
    match sites {
        Sites::List(list) => {
            if let Some((i, v)) = list.iter().enumerate().find(|(_, &v)| v as usize >= nv) {
                return Err(Error::input(
                    &problem.file,
                    format!("defence.sites[{i}]"),
                    format!("vertex id {v} is out of range (the map has {nv} vertices)"),
                ));
            }
            if list.is_empty() {
                return Err(Error::input(
                    &problem.file,
                    "defence.sites",
                    "must name at least one site (or be \"all\")",
                ));
            }
            Ok(list.clone())
        }
        Sites::All => {
            let mut ends = vec![false; nv];
            for r in &problem.robots {
                ends[r.start as usize] = true;
                ends[r.goal as usize] = true;
            }
            let out: Vec<VertexId> = (0..nv as VertexId).filter(|&v| !ends[v as usize]).collect();
            if out.is_empty() {
                return Err(Error::input(
                    &problem.file,
                    "defence.sites",
                    "\"all\" names no vertex: every vertex is a start or a goal",
                ));
            }
            Ok(out)
        }
    }
}

/// A site in the map's notation, as the `sites` of the output name it: `[x, y]` cells on cell
/// grids, world metres on ROS maps, `[lon, lat]` on OSM maps, the id on explicit graphs.
pub fn site_notation(map: &Map, v: VertexId) -> Value {
    match &map.kind {
        MapKind::Explicit => json!(v),
        MapKind::Grid(g) if g.frame == GridFrame::Cells => {
            let [x, y] = map.graph.coord(v);
            json!([x as u64, y as u64])
        }
        _ => json!(map.vertex_notation(v)),
    }
}

/// The `at` of a placed hazard in the defended problem's JSON: the cell `[x, y]` on cell
/// grids, else the vertex id (which every map accepts), so that the centre is
/// exactly the vertex's coordinates on every map.
pub fn hazard_at(map: &Map, v: VertexId) -> Value {
    match &map.kind {
        MapKind::Grid(g) if g.frame == GridFrame::Cells => site_notation(map, v),
        _ => json!(v),
    }
}

/// A profile as problem JSON (`{"profile": "linear", "radius": 3}`, with `peak` when it is not
/// 1), as [`parse_profile`](crate::problem::parse_profile) reads it back.
///
/// ```
/// let p = ksurv::traps::hazard::Profile::step(3.0);
/// assert_eq!(ksurv::defend::profile_json(&p), serde_json::json!({"profile": "step", "radius": 3.0}));
/// ```
pub fn profile_json(p: &Profile) -> Value {
    let mut v = match &p.shape {
        Shape::Step { radius } => json!({"profile": "step", "radius": radius}),
        Shape::Linear { radius } => json!({"profile": "linear", "radius": radius}),
        Shape::Exponential { scale, radius } => {
            json!({"profile": "exponential", "scale": scale, "radius": radius})
        }
        Shape::Table { distances, values } => {
            json!({"profile": "table", "distances": distances, "values": values})
        }
    };
    if p.peak != 1.0 {
        v["peak"] = json!(p.peak);
    }
    v
}

/// The hazards model of a placement, as it appears in the defended problem's `traps`.
fn hazards_model(map: &Map, sites: &[VertexId], hazard: &DefenceHazard) -> Value {
    let lethality = profile_json(&hazard.lethality);
    let list: Vec<Value> = sites
        .iter()
        .map(|&v| json!({"at": hazard_at(map, v), "p": hazard.p, "lethality": lethality}))
        .collect();
    json!({"model": "hazards", "hazards": list})
}

/// The defended problem as JSON: `problem_json` (the problem `problem` was parsed from) without
/// its `defence` block, with `k` set to `problem.k` and one `hazards` model appended to
/// `traps` (made a list if it was one model), a hazard per site in the order of `sites`.
/// [`Problem::from_json`] of it gives [`defended`]'s problem.
pub fn defended_json(
    problem_json: &Value,
    problem: &Problem,
    sites: &[VertexId],
    hazard: &DefenceHazard,
) -> Value {
    let mut v = problem_json.clone();
    if let Some(top) = v.as_object_mut() {
        top.remove("defence");
        top.insert("k".into(), json!(problem.k));
        let model = hazards_model(&problem.map, sites, hazard);
        let traps = match top.remove("traps") {
            Some(Value::Array(mut list)) => {
                list.push(model);
                list
            }
            Some(one) => vec![one, model],
            None => vec![model],
        };
        top.insert("traps".into(), Value::Array(traps));
    }
    v
}

/// The defended problem in memory: `problem` with one hazard of `hazard`'s kind at each site,
/// appended to its trap models as the hazards model of [`defended_json`] (the same
/// [`TrapSpec`], so the same problem: the planner plans it identically).
///
/// No site gives `problem` itself. Errors: a site out of range; as [`Problem::new`] does.
///
/// ```
/// use ksurv::defend::{defended, DefenceHazard};
/// let p = ksurv::paper::environment(1, 2, 1);
/// let h = DefenceHazard { p: 0.5, lethality: ksurv::traps::hazard::Profile::step(3.0) };
/// let d = defended(&p, &[700, 900], &h)?;
/// assert!(matches!(&d.trap_spec, ksurv::problem::TrapSpec::List(l) if l.len() == 2));
/// # Ok::<(), ksurv::Error>(())
/// ```
pub fn defended(problem: &Problem, sites: &[VertexId], hazard: &DefenceHazard) -> Result<Problem> {
    let graph = &problem.map.graph;
    let nv = graph.num_vertices();
    if let Some(v) = sites.iter().find(|&&v| v as usize >= nv) {
        return Err(Error::input(
            &problem.file,
            "defence.sites",
            format!("vertex id {v} is out of range (the map has {nv} vertices)"),
        ));
    }
    if sites.is_empty() {
        return Ok(problem.clone());
    }
    let hazards = sites
        .iter()
        .map(|&v| Hazard {
            at: graph.coord(v),
            p: hazard.p,
            profile: 0,
        })
        .collect();
    let model = TrapSpec::Hazards {
        profiles: vec![hazard.lethality.clone()],
        hazards,
    };
    let mut specs = match &problem.trap_spec {
        TrapSpec::List(list) => list.clone(),
        one => vec![one.clone()],
    };
    specs.push(model);
    let mut out = Problem::new(
        problem.map.clone(),
        TrapSpec::List(specs),
        problem.robots.clone(),
        problem.k,
        &problem.file,
    )?;
    out.snaps = problem.snaps.clone();
    out.snap_tolerance = problem.snap_tolerance;
    Ok(out)
}
