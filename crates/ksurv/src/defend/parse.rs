//! The `defence` block of a problem file, parsed strictly.
//!
//! The problem parser refuses unknown top-level keys, so a front-end takes the block out of the
//! problem's JSON first ([`take_defence`]), parses the problem, then the block against the
//! problem's map ([`parse_defence`]). Every error names the file and the field
//! (`defence.budget`, `defence.sites[2]`, `defence.hazard.lethality.radius`), as the problem's
//! own errors do.

use super::{Defence, DefenceHazard, Sites};
use crate::maps::Map;
use crate::problem::parse_profile;
use crate::problem::strict::{allow_keys as allow, object, required};
use crate::{Error, Result};
use serde_json::Value;

/// Removes the top-level `"defence"` block from a problem's JSON and returns it (`None` when
/// there is none, or the JSON is not an object).
///
/// ```
/// let mut v = serde_json::json!({"k": 1, "defence": {"budget": 2}});
/// let d = ksurv::defend::take_defence(&mut v).unwrap();
/// assert_eq!(d["budget"], 2);
/// assert!(v.get("defence").is_none());
/// ```
pub fn take_defence(problem: &mut Value) -> Option<Value> {
    problem.as_object_mut()?.remove("defence")
}

/// Parses a `defence` block, `{"budget": B, "sites": "all" | [V, ...], "hazard": {"p": P,
/// "lethality": {...}}}`, with vertices in `map`'s notation (docs/FORMATS.md: cells on grids,
/// ids on explicit graphs, world metres on ROS maps, `[lon, lat]` on OSM maps).
///
/// Errors ([`Error::Input`] of `file`, field `defence...`): unknown or missing fields, a budget
/// that is not a positive integer, sites that are neither `"all"` nor a non-empty list of
/// distinct free vertices, `p` outside `[0, 1]`, an invalid profile.
///
/// ```
/// let map = ksurv::maps::grid::from_rows(&["...".into(), "...".into()], 4, "p.json", "grid").unwrap();
/// let v = serde_json::json!({"budget": 2, "sites": [[1, 0], [1, 1]],
///                            "hazard": {"p": 0.5, "lethality": {"profile": "step", "radius": 1}}});
/// let d = ksurv::defend::parse_defence(&v, &map, "p.json").unwrap();
/// assert_eq!(d.sites, ksurv::defend::Sites::List(vec![1, 4]));
/// let bad = serde_json::json!({"budget": 0, "sites": "all", "hazard": {"p": 0.5, "lethality": {"profile": "step", "radius": 1}}});
/// let e = ksurv::defend::parse_defence(&bad, &map, "p.json").unwrap_err();
/// assert_eq!(e.to_string(), "p.json: defence.budget: must be at least 1");
/// ```
pub fn parse_defence(v: &Value, map: &Map, file: &str) -> Result<Defence> {
    let at = "defence";
    let o = object(v, file, at)?;
    allow(o, &["budget", "sites", "hazard"], file, at)?;
    let budget = parse_budget(required(o, "budget", file, at)?, file)?;
    let sites = parse_sites(required(o, "sites", file, at)?, map, file)?;
    let hazard = parse_hazard(required(o, "hazard", file, at)?, file)?;
    Ok(Defence {
        budget,
        sites,
        hazard,
    })
}

fn parse_budget(v: &Value, file: &str) -> Result<usize> {
    let field = "defence.budget";
    match v.as_u64() {
        Some(0) => Err(Error::input(file, field, "must be at least 1")),
        Some(b) => Ok(usize::try_from(b).unwrap_or(usize::MAX)),
        None => Err(Error::input(
            file,
            field,
            format!(
                "{} is not a positive integer",
                crate::error::excerpt(&v.to_string())
            ),
        )),
    }
}

fn parse_sites(v: &Value, map: &Map, file: &str) -> Result<Sites> {
    let field = "defence.sites";
    match v {
        Value::String(s) if s == "all" => Ok(Sites::All),
        Value::Array(list) => {
            if list.is_empty() {
                return Err(Error::input(
                    file,
                    field,
                    "must name at least one site (or be \"all\")",
                ));
            }
            let mut out = Vec::with_capacity(list.len());
            let mut seen = std::collections::HashMap::new();
            for (i, x) in list.iter().enumerate() {
                let f = format!("{field}[{i}]");
                let id = map
                    .resolve_vertex(x)
                    .map_err(|m| Error::input(file, &f, m))?;
                if let Some(j) = seen.insert(id, i) {
                    return Err(Error::input(
                        file,
                        &f,
                        format!("vertex {id} is already site [{j}]"),
                    ));
                }
                out.push(id);
            }
            Ok(Sites::List(out))
        }
        _ => Err(Error::input(
            file,
            field,
            "must be \"all\" or a list of vertices",
        )),
    }
}

fn parse_hazard(v: &Value, file: &str) -> Result<DefenceHazard> {
    let at = "defence.hazard";
    let o = object(v, file, at)?;
    allow(o, &["p", "lethality"], file, at)?;
    let pv = required(o, "p", file, at)?;
    let p = pv.as_f64().filter(|p| p.is_finite()).ok_or_else(|| {
        Error::input(
            file,
            "defence.hazard.p",
            format!("{} is not a number", crate::error::excerpt(&pv.to_string())),
        )
    })?;
    if !(0.0..=1.0).contains(&p) {
        return Err(Error::input(
            file,
            "defence.hazard.p",
            format!("probability {p} is outside [0, 1]"),
        ));
    }
    let lethality = parse_profile(
        required(o, "lethality", file, at)?,
        file,
        "defence.hazard.lethality",
    )?;
    Ok(DefenceHazard { p, lethality })
}
