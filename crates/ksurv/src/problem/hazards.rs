//! The hazard models of a problem file (docs/FORMATS.md), parsed strictly.
//!
//! Kept apart from `json.rs` because hazards come in four notations (a field over every vertex,
//! an explicit list, a grey risk image, a GeoJSON layer) that all end as one
//! [`TrapSpec::Hazards`] of points in map coordinates, plus fixed traps for GeoJSON zones.
//! Every error names the file and the field, as the other models' do.

use super::files::{in_field, Files, Opened};
use super::strict::{allow_keys, as_number, join, object, required};
use super::TrapSpec;
use crate::maps::{Map, MapKind};
use crate::traps::hazard::{Hazard, Profile, Shape};
use crate::{Error, Result};
use serde_json::{Map as JsonMap, Value};
use std::collections::HashMap;

/// Parses a lethality profile (`{"profile": "linear", "radius": 4, "peak": 0.5}`).
///
/// ```
/// let v = serde_json::json!({"profile": "exponential", "scale": 1.5, "radius": 6});
/// let p = ksurv::problem::parse_profile(&v, "p.json", "traps.lethality").unwrap();
/// assert_eq!(p.lethality(0.0), 1.0);
/// let bad = serde_json::json!({"profile": "linear", "radius": -1});
/// let e = ksurv::problem::parse_profile(&bad, "p.json", "traps.lethality").unwrap_err();
/// assert!(e.to_string().contains("traps.lethality.radius"));
/// ```
pub fn parse_profile(v: &Value, file: &str, field: &str) -> Result<Profile> {
    let o = object(v, file, field)?;
    let name = required(o, "profile", file, field)?
        .as_str()
        .ok_or_else(|| Error::input(file, join(field, "profile"), "must be a string"))?;
    let num = |key: &str| as_number(required(o, key, file, field)?, file, &join(field, key));
    let list = |key: &str| -> Result<Vec<f64>> {
        let f = join(field, key);
        required(o, key, file, field)?
            .as_array()
            .ok_or_else(|| Error::input(file, &f, "must be a list of numbers"))?
            .iter()
            .enumerate()
            .map(|(i, x)| as_number(x, file, &format!("{f}[{i}]")))
            .collect()
    };
    let (keys, shape): (&[&str], Shape) = match name {
        "step" => (
            &["radius"],
            Shape::Step {
                radius: num("radius")?,
            },
        ),
        "linear" => (
            &["radius"],
            Shape::Linear {
                radius: num("radius")?,
            },
        ),
        "exponential" => (
            &["scale", "radius"],
            Shape::Exponential {
                scale: num("scale")?,
                radius: num("radius")?,
            },
        ),
        "table" => (
            &["distances", "values"],
            Shape::Table {
                distances: list("distances")?,
                values: list("values")?,
            },
        ),
        other => {
            return Err(Error::input(
                file,
                join(field, "profile"),
                format!("unknown profile `{other}` (expected step, linear, exponential, table)"),
            ))
        }
    };
    let mut allowed = vec!["profile", "peak"];
    allowed.extend_from_slice(keys);
    allow_keys(o, &allowed, file, field)?;
    let peak = match o.get("peak") {
        Some(x) => as_number(x, file, &join(field, "peak"))?,
        None => 1.0,
    };
    let profile = Profile { shape, peak };
    profile
        .check()
        .map_err(|(key, m)| Error::input(file, join(field, key), m))?;
    Ok(profile)
}

/// Distinct profiles, each stored once.
#[derive(Default)]
struct Profiles {
    list: Vec<Profile>,
    index: HashMap<String, u32>,
}

impl Profiles {
    fn id(&mut self, p: Profile) -> u32 {
        let key = format!("{p:?}");
        *self.index.entry(key).or_insert_with(|| {
            self.list.push(p);
            self.list.len() as u32 - 1
        })
    }

    fn spec(self, hazards: Vec<Hazard>) -> TrapSpec {
        TrapSpec::Hazards {
            profiles: self.list,
            hazards,
        }
    }
}

/// The `disc` model with a `lethality`: a hazard about every vertex.
pub(super) fn parse_disc_field(
    o: &JsonMap<String, Value>,
    file: &str,
    at: &str,
) -> Result<TrapSpec> {
    allow_keys(o, &["model", "lethality", "p"], file, at)?;
    let lethality = parse_profile(&o["lethality"], file, &join(at, "lethality"))?;
    let p = as_number(required(o, "p", file, at)?, file, &join(at, "p"))?;
    Ok(TrapSpec::HazardDisc { p, lethality })
}

/// The name of the file that field `key` names (relative to the problem's folder), and the
/// field's name.
fn name_field<'a>(
    o: &'a JsonMap<String, Value>,
    key: &str,
    file: &str,
    at: &str,
) -> Result<(&'a str, String)> {
    let field = join(at, key);
    let name = required(o, key, file, at)?
        .as_str()
        .ok_or_else(|| Error::input(file, &field, "must be a file path"))?;
    Ok((name, field))
}

/// Opens the file `name` of `field` through `files`, its errors naming the field.
fn open_named(files: &dyn Files, name: &str, file: &str, field: &str) -> Result<Opened> {
    files
        .open(name, file, field)
        .map_err(|e| in_field(e, file, field))
}

/// A hazard's centre in map coordinates from the map's notation.
fn centre(map: &Map, v: &Value, file: &str, field: &str) -> Result<[f64; 2]> {
    if let Some(id) = v.as_u64() {
        let n = map.graph.num_vertices();
        if id as usize >= n {
            return Err(Error::input(
                file,
                field,
                format!("vertex id {id} is out of range (the map has {n} vertices)"),
            ));
        }
        return Ok(map.graph.coord(id as u32));
    }
    let pair = v
        .as_array()
        .filter(|a| a.len() == 2)
        .ok_or_else(|| Error::input(file, field, "must be a point [x, y] or a vertex id"))?;
    let xy = [
        as_number(&pair[0], file, field)?,
        as_number(&pair[1], file, field)?,
    ];
    Ok(match &map.kind {
        MapKind::Geo(geo) => geo.project(xy),
        _ => xy,
    })
}

/// The `hazards` model: an explicit list of `{"at", "p", "lethality"}`.
pub(super) fn parse_hazards(
    o: &JsonMap<String, Value>,
    map: &Map,
    file: &str,
    at: &str,
) -> Result<TrapSpec> {
    allow_keys(o, &["model", "hazards"], file, at)?;
    let lf = join(at, "hazards");
    let list = required(o, "hazards", file, at)?
        .as_array()
        .ok_or_else(|| Error::input(file, &lf, "must be a list"))?;
    let mut profiles = Profiles::default();
    let mut hazards = Vec::with_capacity(list.len());
    for (i, h) in list.iter().enumerate() {
        let field = format!("{lf}[{i}]");
        let ho = object(h, file, &field)?;
        allow_keys(ho, &["at", "p", "lethality"], file, &field)?;
        let xy = centre(
            map,
            required(ho, "at", file, &field)?,
            file,
            &join(&field, "at"),
        )?;
        let p = as_number(required(ho, "p", file, &field)?, file, &join(&field, "p"))?;
        let lethality = parse_profile(
            required(ho, "lethality", file, &field)?,
            file,
            &join(&field, "lethality"),
        )?;
        hazards.push(Hazard {
            at: xy,
            p,
            profile: profiles.id(lethality),
        });
    }
    Ok(profiles.spec(hazards))
}

/// The `raster` model: a grey image of the map's size, one hazard per pixel of value > 0.
pub(super) fn parse_raster(
    o: &JsonMap<String, Value>,
    map: &Map,
    files: &dyn Files,
    file: &str,
    at: &str,
) -> Result<TrapSpec> {
    allow_keys(
        o,
        &["model", "image", "p_max", "lethality", "negate"],
        file,
        at,
    )?;
    let MapKind::Grid(info) = &map.kind else {
        return Err(Error::input(
            file,
            join(at, "model"),
            "a `raster` model needs a grid map (MovingAI, inline or ROS)",
        ));
    };
    let (image, image_f) = name_field(o, "image", file, at)?;
    let p_max = as_number(required(o, "p_max", file, at)?, file, &join(at, "p_max"))?;
    if !(0.0..=1.0).contains(&p_max) {
        return Err(Error::input(
            file,
            join(at, "p_max"),
            format!("{p_max} is outside [0, 1]"),
        ));
    }
    let negate = match o.get("negate") {
        None => false,
        Some(v) => v
            .as_bool()
            .ok_or_else(|| Error::input(file, join(at, "negate"), "must be true or false"))?,
    };
    let lethality = parse_profile(
        required(o, "lethality", file, at)?,
        file,
        &join(at, "lethality"),
    )?;
    let image = open_named(files, image, file, &image_f)?;
    let raster = read_risk_image(image, file, &image_f)?;
    if (raster.width, raster.height) != (info.width, info.height) {
        return Err(Error::input(
            file,
            &image_f,
            format!(
                "the image is {}x{} pixels, the map {}x{} cells (one pixel per cell)",
                raster.width, raster.height, info.width, info.height
            ),
        ));
    }
    let max = f64::from(raster.max);
    let mut hazards = Vec::new();
    for y in 0..raster.height {
        for x in 0..raster.width {
            let s = raster.samples[y * raster.width + x];
            let v = if negate { raster.max - s } else { s };
            if v > 0 {
                hazards.push(Hazard {
                    at: info.cell_coord(x, y),
                    p: p_max * f64::from(v) / max,
                    profile: 0,
                });
            }
        }
    }
    Ok(TrapSpec::Hazards {
        profiles: vec![lethality],
        hazards,
    })
}

/// A decoded grey image.
struct Risk {
    width: usize,
    height: usize,
    max: u16,
    samples: Vec<u16>,
}

/// Reads a grey PNG or PGM, bounded as map images are (no decompression bombs).
#[cfg(feature = "ros")]
fn read_risk_image(image: Opened, file: &str, field: &str) -> Result<Risk> {
    use crate::maps::{self, ros, MAX_CELLS};
    let label = image.label.clone();
    let limit = (MAX_CELLS as u64) * 8 + (1 << 16);
    let data =
        maps::read_opened(image, limit).map_err(|e| Error::input(file, field, e.to_string()))?;
    let raster =
        ros::decode_image(&data, &label).map_err(|e| Error::input(file, field, e.to_string()))?;
    if raster.channels != 1 {
        return Err(Error::input(
            file,
            field,
            format!(
                "{label} has {} channels; a risk image must be grey (8 or 16 bit PNG, or PGM)",
                raster.channels
            ),
        ));
    }
    Ok(Risk {
        width: raster.width,
        height: raster.height,
        max: raster.max,
        samples: raster.samples,
    })
}

#[cfg(not(feature = "ros"))]
fn read_risk_image(_: Opened, file: &str, field: &str) -> Result<Risk> {
    Err(Error::input(
        file,
        field,
        "risk images need ksurv's `ros` feature (its image decoders), which this build leaves out",
    ))
}

/// The `geojson` model: `Point` features are hazards, `Polygon` and `MultiPolygon` features
/// are fixed traps over the vertices inside them.
pub(super) fn parse_geojson(
    o: &JsonMap<String, Value>,
    map: &Map,
    files: &dyn Files,
    file: &str,
    at: &str,
) -> Result<TrapSpec> {
    allow_keys(o, &["model", "file"], file, at)?;
    let MapKind::Geo(geo) = &map.kind else {
        return Err(Error::input(
            file,
            join(at, "model"),
            "a `geojson` model needs an OSM map (its coordinates are longitude and latitude)",
        ));
    };
    let (name, ff) = name_field(o, "file", file, at)?;
    let opened = open_named(files, name, file, &ff)?;
    let layer = opened.label.clone();
    let doc = super::strict::read_json_opened(opened)
        .map_err(|e| Error::input(file, &ff, e.to_string()))?;
    let top = object(&doc, &layer, "")?;
    if top.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
        return Err(Error::input(
            &layer,
            "type",
            "must be \"FeatureCollection\"",
        ));
    }
    let features = required(top, "features", &layer, "")?
        .as_array()
        .ok_or_else(|| Error::input(&layer, "features", "must be a list"))?;
    let mut profiles = Profiles::default();
    let mut hazards = Vec::new();
    let mut zones = Vec::new();
    for (i, f) in features.iter().enumerate() {
        let field = format!("features[{i}]");
        let fo = object(f, &layer, &field)?;
        let gf = join(&field, "geometry");
        let g = object(required(fo, "geometry", &layer, &field)?, &layer, &gf)?;
        let kind = required(g, "type", &layer, &gf)?
            .as_str()
            .ok_or_else(|| Error::input(&layer, join(&gf, "type"), "must be a string"))?;
        let coords = required(g, "coordinates", &layer, &gf)?;
        let cf = join(&gf, "coordinates");
        let pf = join(&field, "properties");
        let empty = JsonMap::new();
        let props = match fo.get("properties") {
            None | Some(Value::Null) => &empty,
            Some(v) => object(v, &layer, &pf)?,
        };
        let p = as_number(required(props, "p", &layer, &pf)?, &layer, &join(&pf, "p"))?;
        match kind {
            "Point" => {
                let xy = geo.project(position(coords, &layer, &cf)?);
                let lethality = parse_profile(
                    required(props, "lethality", &layer, &pf)?,
                    &layer,
                    &join(&pf, "lethality"),
                )?;
                hazards.push(Hazard {
                    at: xy,
                    p,
                    profile: profiles.id(lethality),
                });
            }
            "Polygon" | "MultiPolygon" => {
                if props.contains_key("lethality") {
                    return Err(Error::input(
                        &layer,
                        join(&pf, "lethality"),
                        "a zone is a fixed trap over the vertices inside it; lethality applies to points",
                    ));
                }
                let polygons = if kind == "Polygon" {
                    vec![rings(coords, &layer, &cf)?]
                } else {
                    list(coords, &layer, &cf)?
                        .iter()
                        .enumerate()
                        .map(|(j, c)| rings(c, &layer, &format!("{cf}[{j}]")))
                        .collect::<Result<_>>()?
                };
                let projected: Vec<Vec<Vec<[f64; 2]>>> = polygons
                    .into_iter()
                    .map(|poly| {
                        poly.into_iter()
                            .map(|ring| ring.into_iter().map(|q| geo.project(q)).collect())
                            .collect()
                    })
                    .collect();
                zones.push((inside(map, &projected), p));
            }
            other => {
                return Err(Error::input(
                    &layer,
                    join(&gf, "type"),
                    format!("`{other}` is not supported (expected Point, Polygon, MultiPolygon)"),
                ))
            }
        }
    }
    let points = profiles.spec(hazards);
    Ok(
        match (
            zones.is_empty(),
            matches!(&points, TrapSpec::Hazards { hazards, .. } if hazards.is_empty()),
        ) {
            (true, _) => points,
            (false, true) => TrapSpec::Fixed(zones),
            (false, false) => TrapSpec::List(vec![points, TrapSpec::Fixed(zones)]),
        },
    )
}

fn list<'a>(v: &'a Value, file: &str, field: &str) -> Result<&'a Vec<Value>> {
    v.as_array()
        .ok_or_else(|| Error::input(file, field, "must be a list"))
}

/// A GeoJSON position `[lon, lat]` (a third value, the altitude, is allowed and ignored).
fn position(v: &Value, file: &str, field: &str) -> Result<[f64; 2]> {
    let a = list(v, file, field)?;
    if a.len() < 2 || a.len() > 3 {
        return Err(Error::input(file, field, "must be a position [lon, lat]"));
    }
    Ok([
        as_number(&a[0], file, field)?,
        as_number(&a[1], file, field)?,
    ])
}

/// A polygon's rings (the first the outline, the rest holes), each of at least 4 positions.
fn rings(v: &Value, file: &str, field: &str) -> Result<Vec<Vec<[f64; 2]>>> {
    let rs = list(v, file, field)?;
    if rs.is_empty() {
        return Err(Error::input(
            file,
            field,
            "a polygon needs at least one ring",
        ));
    }
    rs.iter()
        .enumerate()
        .map(|(i, r)| {
            let rf = format!("{field}[{i}]");
            let ps = list(r, file, &rf)?;
            if ps.len() < 4 {
                return Err(Error::input(
                    file,
                    &rf,
                    format!("a ring needs at least 4 positions, it has {}", ps.len()),
                ));
            }
            ps.iter()
                .enumerate()
                .map(|(j, q)| position(q, file, &format!("{rf}[{j}]")))
                .collect()
        })
        .collect()
}

/// The vertices inside any of the polygons (even-odd rule over each polygon's rings, so holes
/// are outside), sorted.
fn inside(map: &Map, polygons: &[Vec<Vec<[f64; 2]>>]) -> Vec<u32> {
    let graph = &map.graph;
    let mut out = Vec::new();
    for poly in polygons {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in &poly[0] {
            for a in 0..2 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
        }
        for v in 0..graph.num_vertices() as u32 {
            let c = graph.coord(v);
            if c[0] < lo[0] || c[0] > hi[0] || c[1] < lo[1] || c[1] > hi[1] {
                continue;
            }
            let crossings = poly.iter().filter(|ring| crosses_odd(ring, c)).count();
            if crossings % 2 == 1 {
                out.push(v);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// Does a ray from `c` towards +x cross `ring` an odd number of times?
fn crosses_odd(ring: &[[f64; 2]], c: [f64; 2]) -> bool {
    let mut odd = false;
    for w in ring.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a[1] > c[1]) != (b[1] > c[1]) {
            let x = a[0] + (c[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if c[0] < x {
                odd = !odd;
            }
        }
    }
    odd
}
