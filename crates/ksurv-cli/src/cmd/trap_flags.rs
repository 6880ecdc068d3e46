//! The trap flags of `ksurv plan`: `--radius`, `--p`, `--lethality`, `--risk` and `--p-max`,
//! written into the problem's `traps` (docs/FORMATS.md). Each flag applies
//! to the model it names or is refused with the reason; none is dropped.

use ksurv::Error;
use serde_json::{json, Map, Value};
use std::path::Path;

const FLAGS: &str = "<flags>";

/// The trap flags' values, checked for range by the caller.
pub struct TrapFlags<'a> {
    pub radius: Option<f64>,
    pub p: Option<f64>,
    pub lethality: Option<&'a str>,
    pub risk: Option<&'a Path>,
    pub p_max: Option<f64>,
}

/// A `--lethality` value as a profile object: `step:R[:PEAK]`, `linear:R[:PEAK]`,
/// `exponential:S:R[:PEAK]` or `table:D0,D1,..:V0,V1,..[:PEAK]`.
///
/// The library checks the numbers (radius positive, peak in (0, 1], ...).
pub fn parse_lethality(s: &str) -> anyhow::Result<Value> {
    let bad = |why: &str| -> anyhow::Error {
        Error::input(FLAGS, "--lethality", format!("`{s}`: {why}")).into()
    };
    let mut parts = s.split(':');
    let name = parts.next().unwrap_or("");
    let rest: Vec<&str> = parts.collect();
    let num = |t: &str| -> anyhow::Result<f64> {
        t.trim()
            .parse::<f64>()
            .map_err(|_| bad(&format!("`{t}` is not a number")))
    };
    let list = |t: &str| -> anyhow::Result<Vec<f64>> { t.split(',').map(num).collect() };
    let (mut v, used) = match (name, rest.len()) {
        ("step" | "linear", 1 | 2) => (json!({"profile": name, "radius": num(rest[0])?}), 1),
        ("exponential", 2 | 3) => (
            json!({"profile": name, "scale": num(rest[0])?, "radius": num(rest[1])?}),
            2,
        ),
        ("table", 2 | 3) => (
            json!({"profile": name, "distances": list(rest[0])?, "values": list(rest[1])?}),
            2,
        ),
        ("step" | "linear" | "exponential" | "table", _) => {
            return Err(bad(
                "expected step:R[:PEAK], linear:R[:PEAK], exponential:S:R[:PEAK] or table:D,..:V,..[:PEAK]",
            ))
        }
        _ => {
            return Err(bad(
                "unknown profile (expected step, linear, exponential, table)",
            ))
        }
    };
    if let Some(peak) = rest.get(used) {
        v["peak"] = json!(num(peak)?);
    }
    Ok(v)
}

/// Writes the flags into `traps`; `cannot(flag, why)` builds the refusal of a flag that does
/// not apply to the problem's model.
pub fn apply(
    flags: &TrapFlags<'_>,
    traps: &mut Value,
    cannot: &dyn Fn(&str, String) -> anyhow::Error,
) -> anyhow::Result<()> {
    let lethality = flags.lethality.map(parse_lethality).transpose()?;
    if flags.radius.is_some() && lethality.is_some() {
        return Err(Error::input(
            FLAGS,
            "--lethality",
            "give --radius (a step of peak 1) or --lethality, not both",
        )
        .into());
    }
    if let Some(image) = flags.risk {
        for (flag, given) in [
            ("--radius", flags.radius.is_some()),
            ("--p", flags.p.is_some()),
        ] {
            if given {
                return Err(Error::input(
                    FLAGS,
                    flag,
                    "--risk replaces the traps with a risk raster, whose presence is --p-max times each pixel's value",
                )
                .into());
            }
        }
        let Some(lethality) = lethality else {
            return Err(Error::input(
                FLAGS,
                "--risk",
                "needs --lethality, the profile of each cell's hazard (e.g. linear:3)",
            )
            .into());
        };
        if let Err(e) = std::fs::metadata(image) {
            return Err(Error::input(FLAGS, "--risk", format!("{}: {e}", image.display())).into());
        }
        let image = std::env::current_dir()?.join(image);
        *traps = json!({"model": "raster", "image": image.to_string_lossy(),
            "p_max": flags.p_max.unwrap_or(1.0), "lethality": lethality});
        return Ok(());
    }
    let any =
        flags.radius.is_some() || flags.p.is_some() || lethality.is_some() || flags.p_max.is_some();
    let Some(o) = traps.as_object_mut() else {
        if any && traps.is_array() {
            let flag = first_given(flags);
            return Err(cannot(flag, "its traps are a list of models".into()));
        }
        return Ok(()); // the parser reports anything else
    };
    let model = o
        .get("model")
        .and_then(Value::as_str)
        .unwrap_or("")
        .to_string();
    let soft = o.contains_key("lethality");
    if let Some(r) = flags.radius {
        match model.as_str() {
            "disc" if soft => {
                return Err(cannot(
                    "--radius",
                    "its disc has a lethality profile (use --lethality)".into(),
                ))
            }
            "disc" => set(o, "radius", json!(r)),
            "variable-disc" => set(o, "mean_radius", json!(r)),
            _ => return Err(cannot("--radius", not_disc(&model))),
        }
    }
    if let Some(p) = flags.p {
        match model.as_str() {
            "disc" | "variable-disc" => set(o, "p", json!(p)),
            _ => return Err(cannot("--p", not_disc(&model))),
        }
    }
    if let Some(l) = lethality {
        match model.as_str() {
            "disc" => {
                o.remove("radius");
                set(o, "lethality", l);
            }
            "raster" => set(o, "lethality", l),
            _ => {
                return Err(cannot(
                    "--lethality",
                    format!("only disc models and risk rasters take one profile, and its traps are `{model}`"),
                ))
            }
        }
    }
    if let Some(p_max) = flags.p_max {
        if model != "raster" {
            return Err(cannot(
                "--p-max",
                format!("only risk rasters (--risk, or a `raster` model) take p_max, and its traps are `{model}`"),
            ));
        }
        set(o, "p_max", json!(p_max));
    }
    Ok(())
}

fn set(o: &mut Map<String, Value>, key: &str, v: Value) {
    o.insert(key.into(), v);
}

fn not_disc(model: &str) -> String {
    match model {
        "fixed" | "variable" => {
            format!("its traps are an explicit `{model}` list, not a disc model")
        }
        _ => format!("its traps are a `{model}` model, not a disc model"),
    }
}

fn first_given(f: &TrapFlags<'_>) -> &'static str {
    if f.radius.is_some() {
        "--radius"
    } else if f.p.is_some() {
        "--p"
    } else if f.lethality.is_some() {
        "--lethality"
    } else {
        "--p-max"
    }
}
