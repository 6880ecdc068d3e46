//! `Problem.sample`: one random realisation of the traps and which robots on given paths it
//! destroys, the realisation that the pictures of the same seed draw.

use crate::args;
use crate::evaluate::paths::{check_paths, paths_of};
use crate::problem::Problem;
use ksurv::maps::MapKind;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

#[pymethods]
impl Problem {
    /// One random realisation of the traps, and which robots on ``paths`` it destroys.
    ///
    /// The realisation is the one ``Plan.svg(traps_seed=seed)`` (and ``ksurv plan --svg``,
    /// ``ksurv render --traps-seed SEED``) draws: the same traps, the same robots lost. A robot
    /// is destroyed when a trap in effect covers a vertex of its path (a disc: any vertex
    /// within its radius), or under soft hazards by the draw of a hazard that reaches it.
    ///
    /// Parameters
    /// ----------
    /// paths : Plan, Evaluation or sequence of array_like
    ///     One path per robot: a plan or evaluation (its paths), or paths as
    ///     :func:`ksurv.evaluate` takes them.
    /// seed : int, default 1
    ///     The seed of the realisation.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``{"seed", "traps", "arrived", "destroyed", "survivors"}``: ``traps`` lists the
    ///     traps (or hazards) in effect, each ``{"at": (x, y), "radius": r}`` for discs (the
    ///     centre in the map's notation: cells, world metres, ``[lon, lat]`` on OSM maps; the
    ///     radius in the map's units, metres on OSM maps) or ``{"vertices": [(x, y), ...],
    ///     "ids": [...]}`` for traps of listed vertices; ``arrived[i]`` says whether robot
    ///     ``i`` arrives, ``destroyed`` lists the robots lost and ``survivors`` counts the
    ///     others.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     Bad paths (``<paths>: paths[i]: ...``) or a bad seed.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan()
    /// >>> s = problem.sample(plan, seed=3)
    /// >>> sorted(s)
    /// ['arrived', 'destroyed', 'seed', 'survivors', 'traps']
    /// >>> s["survivors"] == s["arrived"].count(True) == plan.n - len(s["destroyed"])
    /// True
    /// >>> f"{len(s['traps'])} traps" in plan.svg(traps_seed=3)
    /// True
    #[pyo3(signature = (paths, seed=None), text_signature = "($self, paths, seed=1)")]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        paths: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let seed = args::seed(seed, "seed")?;
        let ids = paths_of(&self.inner, paths)?;
        check_paths(&self.inner, &ids)?;
        let problem = self.inner.clone();
        let (active, arrived) = crate::interrupt::run(py, move |_| {
            ksurv_render::svg::sample_fates(&problem, &ids, seed)
        })?;
        let map = &self.inner.map;
        // As the server's /api/sample: disc centres in the map's notation.
        let notation = |xy: [f64; 2]| match &map.kind {
            MapKind::Geo(geo) => geo.unproject(xy),
            _ => xy,
        };
        let traps = PyList::empty(py);
        for t in &active {
            let d = PyDict::new(py);
            match t.disc {
                Some((c, r)) => {
                    let [x, y] = notation(c);
                    d.set_item("at", (x, y))?;
                    d.set_item("radius", r)?;
                }
                None => {
                    let xy: Vec<(f64, f64)> = t
                        .vertices
                        .iter()
                        .map(|&v| {
                            let [x, y] = map.vertex_notation(v);
                            (x, y)
                        })
                        .collect();
                    d.set_item("vertices", xy)?;
                    d.set_item("ids", t.vertices.clone())?;
                }
            }
            traps.append(d)?;
        }
        let destroyed: Vec<usize> = (0..arrived.len()).filter(|&i| !arrived[i]).collect();
        let out = PyDict::new(py);
        out.set_item("seed", seed)?;
        out.set_item("traps", traps)?;
        out.set_item("arrived", arrived.clone())?;
        out.set_item("destroyed", destroyed)?;
        out.set_item("survivors", arrived.iter().filter(|&&a| a).count())?;
        Ok(out)
    }
}
