//! Several independent trap models at once, and soft hazards (docs/FORMATS.md).
//!
//! A problem's `traps` may be a list of models, whose traps and hazards are all independent, and
//! it may hold hazards whose lethality falls with distance. Both are bound to one [`Composite`]:
//! the classic models as they are (each with its own forbidden sets), and every hazard that is
//! not exactly a fixed trap in one [`HazardField`]. (A `step` hazard of peak 1 is a fixed trap
//! over the vertices within its radius and is bound as one, so that robots on one route keep
//! their shared fate and the classic evaluators and planner machinery serve it.)
//!
//! A path's [`CompositeForbid`] is the forbidden set of each part and its hazard [`Exposure`].
//! The exact distribution over such sets is computed in `eval::lattice`.

use super::disc::SpatialHash;
use super::hazard::{Exposure, Hazard, HazardField, Profile};
use super::model::{wrong_kind, Model};
use super::{ActiveTrap, FixedTraps, Forbid, ForbidScratch, TrapModel};
use crate::graph::{Graph, VertexId};
use crate::maps::Map;
use crate::{Error, Result};
use rand::{Rng, RngCore};
use std::sync::Mutex;

/// Independent classic models and soft hazards, bound to one map.
#[derive(Debug, Clone)]
pub struct Composite {
    /// The classic models (fixed, variable, variable-disc), never a composite.
    pub parts: Vec<TrapModel>,
    /// The hazards that are not fixed traps.
    pub field: HazardField,
}

/// The forbidden set of one path under a [`Composite`]: one set per part and the exposure to
/// the hazards.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct CompositeForbid {
    /// The forbidden set of each part, in the order of [`Composite::parts`].
    pub parts: Vec<Forbid>,
    /// The hazards within reach, with their lethality at the closest approach.
    pub exposure: Exposure,
    /// `Σ_h ln(1 − p_h(1 − (1 − ℓ_h)^j))` over the exposure, for `j = 1, 2, …`: the hazards'
    /// factor when `j` robots of this path are alone in their reach, kept for reuse.
    pub solo: SoloCache,
}

/// The sums of [`CompositeForbid::solo`], grown on demand: the log of every factor that is
/// positive, and the count of factors that are 0 (`p = 1`, `ℓ = 1`), for `j = 1..len`. It is
/// derived data: sets compare and hash without it.
#[derive(Debug, Default)]
pub struct SoloCache(Mutex<(Vec<f64>, Vec<i32>)>, Mutex<Vec<Option<(f64, i32)>>>);

impl Clone for SoloCache {
    fn clone(&self) -> Self {
        let parts = self
            .1
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        SoloCache(Mutex::new(self.lock().clone()), Mutex::new(parts.clone()))
    }
}

impl PartialEq for SoloCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Eq for SoloCache {}

impl std::hash::Hash for SoloCache {
    fn hash<H: std::hash::Hasher>(&self, _: &mut H) {}
}

impl SoloCache {
    fn lock(&self) -> std::sync::MutexGuard<'_, (Vec<f64>, Vec<i32>)> {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

impl CompositeForbid {
    /// Calls `f` with the solo sums for `j = 1..=steps` (logs and zero counts), computing the
    /// ones not kept yet.
    ///
    /// Complexity: `O(|exposure|)` per `j` computed, once per set.
    pub fn with_solo<T>(
        &self,
        field: &HazardField,
        steps: usize,
        f: impl FnOnce(&[f64], &[i32]) -> T,
    ) -> T {
        let mut cache = self.solo.lock();
        let have = cache.0.len();
        if have < steps {
            let (logs, zeros) = &mut *cache;
            logs.resize(steps, 0.0);
            zeros.resize(steps, 0);
            for &(h, l) in &self.exposure {
                let p = field.hazards[h as usize].p;
                let s = 1.0 - f64::from_bits(l);
                let mut sj = s.powi(have as i32);
                for j in have..steps {
                    sj *= s;
                    let phi = 1.0 - p + p * sj;
                    if phi <= 0.0 {
                        zeros[j] += 1;
                    } else {
                        logs[j] += phi.min(1.0).ln();
                    }
                }
            }
        }
        f(&cache.0[..steps], &cache.1[..steps])
    }

    /// `Σ ln(1 − p)` over the fixed traps of part `part` that this path meets (those of
    /// `p < 1`) and how many of them have `p = 1`: the part's factor when the path is alone.
    /// Kept for reuse.
    pub fn fixed_solo(&self, part: usize, model: &FixedTraps) -> (f64, i32) {
        let mut cache = self
            .solo
            .1
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if cache.len() <= part {
            cache.resize(part + 1, None);
        }
        *cache[part].get_or_insert_with(|| {
            let (mut lq, mut zeros) = (0.0, 0);
            for &t in self.parts[part].ids() {
                if model.p[t as usize] >= 1.0 {
                    zeros += 1;
                } else {
                    lq += model.log_q[t as usize];
                }
            }
            (lq, zeros)
        })
    }

    /// `true` when the path meets no trap and no hazard.
    pub fn is_empty(&self) -> bool {
        self.exposure.is_empty() && self.parts.iter().all(Forbid::is_empty)
    }
}

impl Composite {
    /// The forbidden sets and the exposure of a path.
    ///
    /// Complexity: each part's, plus `O(|P| · h)` for `h` hazards within reach of a vertex.
    pub fn forbid(
        &self,
        graph: &Graph,
        path: &[VertexId],
        scratch: &mut ForbidScratch,
    ) -> CompositeForbid {
        let parts = self
            .parts
            .iter()
            .map(|m| m.forbid(graph, path, scratch))
            .collect();
        let exposure = self.field.exposure(graph, path, &mut scratch.hazard_best);
        CompositeForbid {
            parts,
            exposure,
            solo: SoloCache::default(),
        }
    }

    /// `Pr(P)`: the path escapes every part's traps and survives every hazard.
    pub fn survival(&self, f: &CompositeForbid) -> f64 {
        let parts: f64 = self
            .parts
            .iter()
            .zip(&f.parts)
            .map(|(m, s)| m.survival(s))
            .product();
        parts * self.field.log_survival(&f.exposure).exp()
    }

    /// The set of a path that meets nothing.
    pub fn empty_forbid(&self) -> CompositeForbid {
        CompositeForbid {
            parts: self.parts.iter().map(TrapModel::empty_forbid).collect(),
            exposure: Vec::new(),
            solo: SoloCache::default(),
        }
    }

    /// Checks that `f` is a set of this composite: one set per part, each the part's, and
    /// hazard ids the field has.
    pub fn check(&self, f: &CompositeForbid) -> Result<()> {
        if f.parts.len() != self.parts.len() {
            return Err(Error::input(
                "<forbidden set>",
                "",
                format!(
                    "{} part sets for a model of {} parts",
                    f.parts.len(),
                    self.parts.len()
                ),
            ));
        }
        for (m, s) in self.parts.iter().zip(&f.parts) {
            m.check(s)?;
        }
        match f
            .exposure
            .iter()
            .find(|&&(h, l)| h as usize >= self.field.len() || !valid_lethality(l))
        {
            Some((h, _)) => Err(Error::input(
                "<forbidden set>",
                "",
                format!(
                    "hazard {h} is out of range or its lethality is not in (0, 1] (the model has {})",
                    self.field.len()
                ),
            )),
            None => Ok(()),
        }
    }
}

impl Model for Composite {
    fn name(&self) -> &'static str {
        "composite"
    }

    fn num_traps(&self, graph: &Graph) -> usize {
        self.parts.iter().map(|m| m.num_traps(graph)).sum::<usize>() + self.field.len()
    }

    /// Complexity: each part's, plus `O(|P| · h)` for `h` hazards within reach of a vertex.
    fn forbid(&self, graph: &Graph, path: &[VertexId], scratch: &mut ForbidScratch) -> Forbid {
        Forbid::Composite(Box::new(Composite::forbid(self, graph, path, scratch)))
    }

    fn empty_forbid(&self) -> Forbid {
        Forbid::Composite(Box::new(Composite::empty_forbid(self)))
    }

    fn survival(&self, forbid: &Forbid) -> f64 {
        match forbid {
            Forbid::Composite(f) => Composite::survival(self, f),
            _ => 1.0,
        }
    }

    fn check(&self, forbid: &Forbid) -> Result<()> {
        match forbid {
            Forbid::Composite(f) => Composite::check(self, f),
            _ => Err(wrong_kind(self, forbid)),
        }
    }

    /// Every part's sets survive, and each hazard is absent or every robot escapes it.
    fn all_survive(&self, sets: &[&Forbid]) -> f64 {
        let chosen: Vec<&CompositeForbid> = sets
            .iter()
            .filter_map(|f| match f {
                Forbid::Composite(c) => Some(&**c),
                _ => None,
            })
            .collect();
        let mut prob = 1.0;
        for (k, m) in self.parts.iter().enumerate() {
            let part: Vec<&Forbid> = chosen.iter().map(|f| &f.parts[k]).collect();
            prob *= m.model().all_survive(&part);
        }
        let mut escape: std::collections::BTreeMap<u32, f64> = Default::default();
        for f in &chosen {
            for &(h, l) in &f.exposure {
                *escape.entry(h).or_insert(1.0) *= 1.0 - f64::from_bits(l);
            }
        }
        for (h, s) in escape {
            let p = self.field.hazards[h as usize].p;
            prob *= 1.0 - p + p * s;
        }
        prob
    }

    /// Each part's traps in effect, then each hazard present (drawn as a disc of its reach).
    fn sample_realisation(&self, graph: &Graph, rng: &mut dyn RngCore) -> Vec<ActiveTrap> {
        let mut out: Vec<ActiveTrap> = self
            .parts
            .iter()
            .flat_map(|m| m.model().sample_realisation(graph, rng))
            .collect();
        for h in &self.field.hazards {
            if rng.random::<f64>() < h.p {
                let reach = self.field.profiles[h.profile as usize].reach();
                out.push(ActiveTrap {
                    disc: Some((h.at, reach)),
                    vertices: Vec::new(),
                });
            }
        }
        out
    }

    /// The hazards' expected charge, then each part's.
    fn risk_charge(&self, graph: &Graph) -> Option<Vec<f64>> {
        let mut c = self.field.vertex_charge(graph);
        for part in &self.parts {
            if let Some(charge) = part.risk_charge(graph) {
                c.iter_mut().zip(charge).for_each(|(x, w)| *x += w);
            }
        }
        Some(c)
    }
}

impl Composite {
    /// One realisation and the fate of each robot in it: the traps in effect (as
    /// [`Model::sample_realisation`] draws them, same draws), then for each robot, lost if
    /// a trap in effect covers a vertex of its path, else lost to each present hazard with
    /// probability `ℓ` at its closest approach. Returns the traps and which robots arrive.
    pub fn sample_fates<R: Rng>(
        &self,
        graph: &Graph,
        paths: &[Vec<VertexId>],
        rng: &mut R,
    ) -> (Vec<ActiveTrap>, Vec<bool>) {
        let mut traps: Vec<ActiveTrap> = self
            .parts
            .iter()
            .flat_map(|m| m.model().sample_realisation(graph, rng))
            .collect();
        let mut alive: Vec<bool> = paths
            .iter()
            .map(|p| {
                !traps.iter().any(|t| {
                    p.iter().any(|v| t.vertices.contains(v))
                        || t.disc
                            .is_some_and(|(c, r)| p.iter().any(|&v| dist(graph.coord(v), c) <= r))
                })
            })
            .collect();
        let mut present = Vec::new();
        for (h, hz) in self.field.hazards.iter().enumerate() {
            if rng.random::<f64>() < hz.p {
                let reach = self.field.profiles[hz.profile as usize].reach();
                traps.push(ActiveTrap {
                    disc: Some((hz.at, reach)),
                    vertices: Vec::new(),
                });
                present.push(h as u32);
            }
        }
        for (i, p) in paths.iter().enumerate() {
            for &h in &present {
                let at = self.field.hazards[h as usize].at;
                let d = p
                    .iter()
                    .map(|&v| dist(graph.coord(v), at))
                    .fold(f64::INFINITY, f64::min);
                let l = self.field.lethality(h, d);
                if l > 0.0 && rng.random::<f64>() < l {
                    alive[i] = false;
                }
            }
        }
        (traps, alive)
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn valid_lethality(bits: u64) -> bool {
    let l = f64::from_bits(bits);
    l > 0.0 && l <= 1.0
}

/// A hazard of presence `p` and profile `profile` about every vertex (the `disc` model with
/// a `lethality`). The caller binds a `step` profile of peak 1 as the classic disc model.
pub fn hazard_disc(map: &Map, p: f64, profile: &Profile) -> TrapModel {
    let graph = &map.graph;
    let hazards = (0..graph.num_vertices() as VertexId)
        .map(|v| Hazard {
            at: graph.coord(v),
            p,
            profile: 0,
        })
        .collect();
    TrapModel::Composite(Box::new(Composite {
        parts: Vec::new(),
        field: HazardField::new(vec![profile.clone()], hazards),
    }))
}

/// Binds hazards at points: those of a `step` profile of peak 1 become fixed traps over the
/// vertices within their radius (in their order), the others one [`HazardField`]. Hazards
/// that are all hard (or none) give a plain fixed model.
///
/// Complexity: `O(h · m)` for `h` hazards and `m` vertices within the largest reach.
pub fn hazards(map: &Map, profiles: Vec<Profile>, hazards: Vec<Hazard>) -> Result<TrapModel> {
    let graph = &map.graph;
    let (hard, soft): (Vec<Hazard>, Vec<Hazard>) = hazards
        .into_iter()
        .partition(|h| profiles[h.profile as usize].is_hard());
    let mut parts = Vec::new();
    if !hard.is_empty() {
        let reach = hard
            .iter()
            .map(|h| profiles[h.profile as usize].reach())
            .fold(0.0, f64::max);
        let vhash = SpatialHash::new(graph.coords(), reach.max(1e-6));
        let traps = hard
            .iter()
            .map(|h| {
                let mut vs = Vec::new();
                let r = profiles[h.profile as usize].reach();
                vhash.for_each_within(graph.coords(), h.at, r, |v| vs.push(v));
                vs.sort_unstable();
                (vs, h.p)
            })
            .collect();
        parts.push(TrapModel::Fixed(FixedTraps::new(
            traps,
            graph.num_vertices(),
        )?));
    }
    if soft.is_empty() {
        // All hard: their fixed traps (none for an empty list, a model that kills no one).
        return match parts.pop() {
            Some(fixed) => Ok(fixed),
            None => Ok(TrapModel::Fixed(FixedTraps::new(
                Vec::new(),
                graph.num_vertices(),
            )?)),
        };
    }
    Ok(TrapModel::Composite(Box::new(Composite {
        parts,
        field: HazardField::new(profiles, soft),
    })))
}

/// Binds a list of independent models as one: composites are flattened (their parts kept,
/// their hazards merged into one field); a list of one classic model is that model.
pub fn list(models: Vec<TrapModel>) -> TrapModel {
    let mut parts = Vec::new();
    let mut profiles: Vec<Profile> = Vec::new();
    let mut hazards: Vec<Hazard> = Vec::new();
    for m in models {
        match m {
            TrapModel::Composite(c) => {
                let Composite { parts: ps, field } = *c;
                parts.extend(ps);
                let offset = profiles.len() as u32;
                hazards.extend(field.hazards.iter().map(|h| Hazard {
                    profile: h.profile + offset,
                    ..*h
                }));
                profiles.extend(field.profiles);
            }
            other => parts.push(other),
        }
    }
    if hazards.is_empty() && parts.len() == 1 {
        return parts.pop().expect("one part");
    }
    TrapModel::Composite(Box::new(Composite {
        parts,
        field: HazardField::new(profiles, hazards),
    }))
}
