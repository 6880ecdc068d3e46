//! Hazards whose lethality falls with distance (docs/FORMATS.md; the paper's conclusion names
//! them as the next model).
//!
//! A hazard has a centre, a presence probability `p` and a lethality profile `ℓ(d)`. A present
//! hazard destroys each robot independently with probability `ℓ(d)`, where `d` is the robot's
//! closest approach to the centre (the least distance from the centre to a vertex of its path).
//! So robots on one route no longer live or die together, unless the profile is a `step` of
//! peak 1, which is exactly a fixed trap over the vertices within its radius (and is turned into
//! one when the model is bound, see [`super::composite`]).
//!
//! [`HazardField`] holds the hazards bound to a map, with a spatial hash of their centres, and
//! computes a path's [`Exposure`]: the lethality of every hazard within reach of the path, at
//! the path's closest approach.

use super::disc::SpatialHash;
use super::DISC_TOLERANCE;
use crate::graph::{Graph, VertexId};

/// The shape of a lethality profile, before its peak is applied.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// `1` for `d ≤ radius` (tolerance 1e-9), else 0.
    Step {
        /// Radius, in map units.
        radius: f64,
    },
    /// `1 − d / radius` for `d < radius`, else 0.
    Linear {
        /// Radius, in map units.
        radius: f64,
    },
    /// `exp(−d / scale)` for `d ≤ radius` (tolerance 1e-9), else 0.
    Exponential {
        /// Decay length, in map units.
        scale: f64,
        /// Cut-off radius, in map units.
        radius: f64,
    },
    /// Piecewise linear through `(distances[i], values[i])`, 0 past the last distance
    /// (tolerance 1e-9). Distances strictly increase from 0; values lie in `[0, 1]`.
    Table {
        /// `0 = d_0 < d_1 < … < d_m`.
        distances: Vec<f64>,
        /// `ℓ_0, …, ℓ_m`.
        values: Vec<f64>,
    },
}

/// A lethality profile `ℓ(d) = peak · shape(d)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The shape.
    pub shape: Shape,
    /// The peak `L` in `(0, 1]`.
    pub peak: f64,
}

impl Profile {
    /// The step profile of radius `r` and peak 1: today's disc trap.
    pub fn step(radius: f64) -> Profile {
        Profile {
            shape: Shape::Step { radius },
            peak: 1.0,
        }
    }

    /// `ℓ(d)`, in `[0, 1]`.
    ///
    /// ```
    /// use ksurv::traps::hazard::{Profile, Shape};
    /// let l = Profile { shape: Shape::Linear { radius: 4.0 }, peak: 0.5 };
    /// assert_eq!((l.lethality(0.0), l.lethality(2.0), l.lethality(4.0)), (0.5, 0.25, 0.0));
    /// ```
    pub fn lethality(&self, d: f64) -> f64 {
        let within = |r: f64| d <= r + DISC_TOLERANCE;
        let base = match &self.shape {
            Shape::Step { radius } => f64::from(u8::from(within(*radius))),
            Shape::Linear { radius } => {
                if d < *radius {
                    1.0 - d / radius
                } else {
                    0.0
                }
            }
            Shape::Exponential { scale, radius } => {
                if within(*radius) {
                    (-d / scale).exp()
                } else {
                    0.0
                }
            }
            Shape::Table { distances, values } => table(distances, values, d),
        };
        (self.peak * base).clamp(0.0, 1.0)
    }

    /// The non-increasing envelope `max_{d' ≥ d} ℓ(d')`: `ℓ` itself except for tables that
    /// rise with distance somewhere.
    pub fn envelope(&self, d: f64) -> f64 {
        let here = self.lethality(d);
        match &self.shape {
            Shape::Table { distances, values } => distances
                .iter()
                .zip(values)
                .filter(|(&x, _)| x >= d)
                .map(|(_, &v)| (self.peak * v).clamp(0.0, 1.0))
                .fold(here, f64::max),
            _ => here,
        }
    }

    /// The distance past which `ℓ` is 0 (tolerance included).
    pub fn reach(&self) -> f64 {
        match &self.shape {
            Shape::Step { radius } | Shape::Exponential { radius, .. } => radius + DISC_TOLERANCE,
            Shape::Linear { radius } => *radius,
            Shape::Table { distances, .. } => {
                distances.last().copied().unwrap_or(0.0) + DISC_TOLERANCE
            }
        }
    }

    /// Is this the step profile of peak 1, whose hazard is exactly a fixed trap over the
    /// vertices within its radius?
    pub fn is_hard(&self) -> bool {
        matches!(self.shape, Shape::Step { .. }) && self.peak == 1.0
    }

    /// The radius of a step profile.
    pub fn step_radius(&self) -> Option<f64> {
        match self.shape {
            Shape::Step { radius } => Some(radius),
            _ => None,
        }
    }

    /// Checks the parameters: the field (relative to the profile) and what is wrong.
    ///
    /// ```
    /// use ksurv::traps::hazard::{Profile, Shape};
    /// let bad = Profile { shape: Shape::Linear { radius: 0.0 }, peak: 1.0 };
    /// assert_eq!(bad.check().unwrap_err().0, "radius");
    /// ```
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if !(self.peak > 0.0 && self.peak <= 1.0) {
            return Err(("peak", format!("{} is outside (0, 1]", self.peak)));
        }
        let positive = |name: &'static str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err((name, format!("must be positive and finite, got {x}")))
            }
        };
        match &self.shape {
            Shape::Step { radius } | Shape::Linear { radius } => positive("radius", *radius),
            Shape::Exponential { scale, radius } => {
                positive("scale", *scale)?;
                positive("radius", *radius)
            }
            Shape::Table { distances, values } => {
                if distances.is_empty() || distances.len() != values.len() {
                    return Err((
                        "values",
                        format!(
                            "{} values for {} distances (need as many, at least one)",
                            values.len(),
                            distances.len()
                        ),
                    ));
                }
                if distances[0] != 0.0 {
                    return Err((
                        "distances",
                        format!("must start at 0, not {}", distances[0]),
                    ));
                }
                if let Some(i) = (1..distances.len())
                    .find(|&i| !(distances[i] > distances[i - 1] && distances[i].is_finite()))
                {
                    return Err((
                        "distances",
                        format!(
                            "must increase strictly and be finite: [{i}] is {}",
                            distances[i]
                        ),
                    ));
                }
                if let Some((i, v)) = values
                    .iter()
                    .enumerate()
                    .find(|(_, v)| !(0.0..=1.0).contains(*v))
                {
                    return Err(("values", format!("[{i}] is {v}, outside [0, 1]")));
                }
                Ok(())
            }
        }
    }
}

impl std::fmt::Display for Profile {
    /// `linear r = 4`, `exponential s = 1.5 r = 6, peak 0.5`, `table to 3`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.shape {
            Shape::Step { radius } => write!(f, "step r = {radius}")?,
            Shape::Linear { radius } => write!(f, "linear r = {radius}")?,
            Shape::Exponential { scale, radius } => {
                write!(f, "exponential s = {scale} r = {radius}")?
            }
            Shape::Table { distances, .. } => {
                write!(f, "table to {}", distances.last().copied().unwrap_or(0.0))?
            }
        }
        if self.peak != 1.0 {
            write!(f, ", peak {}", self.peak)?;
        }
        Ok(())
    }
}

/// Piecewise-linear interpolation through the table, 0 past its last distance.
fn table(distances: &[f64], values: &[f64], d: f64) -> f64 {
    let last = distances.len() - 1;
    if d > distances[last] + DISC_TOLERANCE {
        return 0.0;
    }
    if d >= distances[last] {
        return values[last];
    }
    // The first point past d (distances[0] = 0 <= d).
    let i = distances.partition_point(|&x| x <= d).max(1);
    let (d0, d1, v0, v1) = (distances[i - 1], distances[i], values[i - 1], values[i]);
    v0 + (v1 - v0) * (d - d0) / (d1 - d0)
}

/// One hazard: where it is, how likely it is present, and its profile (an index into the
/// field's profiles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hazard {
    /// Centre, in map coordinates.
    pub at: [f64; 2],
    /// Presence probability.
    pub p: f64,
    /// Index of its profile in [`HazardField::profiles`].
    pub profile: u32,
}

/// The hazards a path is within reach of: `(hazard id, ℓ at the closest approach)`, sorted by
/// id, only entries with `ℓ > 0`. The lethality is kept as its bits so that exposures compare
/// and hash exactly.
pub type Exposure = Vec<(u32, u64)>;

/// Hazards bound to a map, with a spatial index of their centres.
#[derive(Debug, Clone)]
pub struct HazardField {
    /// The distinct profiles.
    pub profiles: Vec<Profile>,
    /// The hazards.
    pub hazards: Vec<Hazard>,
    centres: Vec<[f64; 2]>,
    hash: SpatialHash,
    /// The largest reach of any profile.
    reach: f64,
}

impl HazardField {
    /// Indexes `hazards` (whose profile ids index `profiles`).
    pub fn new(profiles: Vec<Profile>, hazards: Vec<Hazard>) -> HazardField {
        let reach = profiles.iter().map(Profile::reach).fold(0.0, f64::max);
        let centres: Vec<[f64; 2]> = hazards.iter().map(|h| h.at).collect();
        let hash = SpatialHash::new(&centres, reach.max(1e-6));
        HazardField {
            profiles,
            hazards,
            centres,
            hash,
            reach,
        }
    }

    /// Number of hazards.
    pub fn len(&self) -> usize {
        self.hazards.len()
    }

    /// `true` when there is no hazard.
    pub fn is_empty(&self) -> bool {
        self.hazards.is_empty()
    }

    /// `ℓ_h(d)`.
    pub fn lethality(&self, h: u32, d: f64) -> f64 {
        let hz = &self.hazards[h as usize];
        self.profiles[hz.profile as usize].lethality(d)
    }

    /// Calls `f(h, d²)` for every hazard whose reach may cover point `xy` (those within the
    /// largest reach).
    pub fn for_each_near(&self, xy: [f64; 2], mut f: impl FnMut(u32, f64)) {
        self.hash
            .for_each_within(&self.centres, xy, self.reach, |h| {
                let c = self.centres[h as usize];
                f(h, (c[0] - xy[0]).powi(2) + (c[1] - xy[1]).powi(2))
            });
    }

    /// The exposure of a path: every hazard whose lethality at the path's closest approach is
    /// positive, with that lethality. `best` is scratch (one entry per hazard, all infinite
    /// between calls).
    ///
    /// Complexity: `O(|P| · h)` for `h` hazards within the largest reach of a vertex.
    pub fn exposure(&self, graph: &Graph, path: &[VertexId], best: &mut Vec<f64>) -> Exposure {
        if best.len() < self.hazards.len() {
            best.resize(self.hazards.len(), f64::INFINITY);
        }
        let mut touched: Vec<u32> = Vec::new();
        for &v in path {
            self.for_each_near(graph.coord(v), |h, d2| {
                let b = &mut best[h as usize];
                if *b == f64::INFINITY {
                    touched.push(h);
                }
                if d2 < *b {
                    *b = d2;
                }
            });
        }
        touched.sort_unstable();
        let mut out = Vec::with_capacity(touched.len());
        for h in touched {
            let d = std::mem::replace(&mut best[h as usize], f64::INFINITY).sqrt();
            let l = self.lethality(h, d);
            if l > 0.0 {
                out.push((h, l.to_bits()));
            }
        }
        out
    }

    /// `ln Pr(a path with this exposure survives the hazards)`:
    /// `Σ_h ln(1 − p_h ℓ_h)`.
    pub fn log_survival(&self, exposure: &[(u32, u64)]) -> f64 {
        exposure
            .iter()
            .map(|&(h, l)| (-(self.hazards[h as usize].p * f64::from_bits(l))).ln_1p())
            .sum()
    }

    /// Calls `f(h, v, d²)` for every hazard `h` (in order) and every vertex `v` within its
    /// profile's reach, with `d²` computed exactly as [`HazardField::exposure`] does.
    pub fn for_each_reached(&self, graph: &Graph, mut f: impl FnMut(u32, VertexId, f64)) {
        let vhash = SpatialHash::new(graph.coords(), self.reach.max(1e-6));
        for (h, hz) in self.hazards.iter().enumerate() {
            let profile = &self.profiles[hz.profile as usize];
            vhash.for_each_within(graph.coords(), hz.at, profile.reach(), |v| {
                let c = graph.coord(v);
                f(
                    h as u32,
                    v,
                    (hz.at[0] - c[0]).powi(2) + (hz.at[1] - c[1]).powi(2),
                );
            });
        }
    }

    /// Per-vertex charge for the planner's risk-aware searches: each hazard's
    /// `−ln(1 − p·ℓ(d))` at every vertex it reaches, divided by the number of vertices it
    /// reaches (as a fixed trap's weight is spread over its vertices).
    pub fn vertex_charge(&self, graph: &Graph) -> Vec<f64> {
        let n = graph.num_vertices();
        let mut charge = vec![0.0; n];
        let vhash = SpatialHash::new(graph.coords(), self.reach.max(1e-6));
        let mut row: Vec<(u32, f64)> = Vec::new();
        for hz in &self.hazards {
            let profile = &self.profiles[hz.profile as usize];
            row.clear();
            vhash.for_each_within(graph.coords(), hz.at, profile.reach(), |v| {
                let c = graph.coord(v);
                let d = ((c[0] - hz.at[0]).powi(2) + (c[1] - hz.at[1]).powi(2)).sqrt();
                let w = -(-(hz.p * profile.lethality(d)).min(1.0 - 1e-12)).ln_1p();
                if w > 0.0 {
                    row.push((v, w));
                }
            });
            let count = row.len().max(1) as f64;
            for &(v, w) in &row {
                charge[v as usize] += w / count;
            }
        }
        charge
    }
}
