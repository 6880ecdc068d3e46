//! `ksurv.Problem`: a problem file, a numpy occupancy grid or an explicit graph, with its traps,
//! robots and `k`.

use crate::args::{self, OPTIONS};
use crate::inputs::{graph_spec, occupancy_rows, profile, risk_values, Hazards};
use crate::{py_err, value_error};
use ksurv::maps::{MapKind, MapSource};
use ksurv::problem::builder::DEFAULT_LABEL;
use ksurv::{Neighborhood, ProblemBuilder};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A kSP instance: map, trap model, robots and k (immutable).
#[pyclass(frozen, module = "ksurv")]
pub struct Problem {
    pub(crate) inner: Arc<ksurv::Problem>,
    /// How it was made, for pickling ([`crate::pickle`]).
    pub(crate) recipe: Option<Py<PyAny>>,
}

/// The trap model of `grid` and `graph`.
fn traps(
    b: ProblemBuilder,
    model: &str,
    radius: f64,
    p: f64,
    label: &str,
) -> PyResult<ProblemBuilder> {
    match model {
        "disc" => Ok(b.disc_traps(radius, p)),
        "variable-disc" => Ok(b.variable_disc_traps(radius, p)),
        _ => Err(value_error(
            label,
            "traps.model",
            format!(
                "unknown model `{}` (expected one of: disc, variable-disc)",
                ksurv::error::excerpt(model)
            ),
        )),
    }
}

/// Robots, traps and k, then the build (without the GIL).
#[allow(clippy::too_many_arguments)]
fn finish(
    py: Python<'_>,
    b: ProblemBuilder,
    cells: bool,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    robots: Option<&Bound<'_, PyAny>>,
    k: Option<&Bound<'_, PyAny>>,
    radius: Option<&Bound<'_, PyAny>>,
    p: Option<&Bound<'_, PyAny>>,
    model: &str,
    hazards: Hazards<'_, '_>,
    label: &str,
) -> PyResult<Problem> {
    // The defaults of `ksurv plan --map`: 5 robots, k = 1, 5-disc traps with p = 0.004.
    let start = args::vertex_ref(start, cells, label, "robots[0].start")?;
    let goal = args::vertex_ref(goal, cells, label, "robots[0].goal")?;
    let count = args::opt_usize(robots, label, "robots")?.unwrap_or(5);
    let k = args::opt_usize(k, label, "k")?.unwrap_or(1);
    let given = |x: Option<&Bound<'_, PyAny>>| x.is_some_and(|x| !x.is_none());
    let lethality = match hazards.lethality.filter(|l| !l.is_none()) {
        Some(l) => Some(profile(l, label)?),
        None => None,
    };
    let b = match (lethality, hazards.risk.filter(|r| !r.is_none())) {
        (lethality, Some(risk)) => {
            for (name, x) in [("radius", radius), ("p", p)] {
                if given(x) {
                    return Err(value_error(
                        label,
                        &format!("traps.{name}"),
                        "a risk map gives each cell's presence; leave radius and p out",
                    ));
                }
            }
            let lethality = lethality.ok_or_else(|| {
                value_error(
                    label,
                    "traps.lethality",
                    "a risk map needs a lethality profile, e.g. {\"profile\": \"linear\", \"radius\": 3}",
                )
            })?;
            let (presence, width) = risk_values(risk, label)?;
            b.risk_grid(presence, width, lethality)
        }
        (Some(lethality), None) => {
            if given(radius) {
                return Err(value_error(
                    label,
                    "traps.radius",
                    "give radius (a step of peak 1) or lethality, not both",
                ));
            }
            if model != "disc" {
                return Err(value_error(
                    label,
                    "traps.lethality",
                    format!(
                        "applies to the disc model, not `{}`",
                        ksurv::error::excerpt(model)
                    ),
                ));
            }
            let p = args::opt_float(p, label, "traps.p")?.unwrap_or(0.004);
            b.hazard_field(p, lethality)
        }
        (None, None) => {
            let radius = args::opt_float(radius, label, "traps.radius")?.unwrap_or(5.0);
            let p = args::opt_float(p, label, "traps.p")?.unwrap_or(0.004);
            traps(b, model, radius, p, label)?
        }
    };
    let b = b.robots(count, start, goal).k(k).label(label);
    let problem = py.detach(|| b.build()).map_err(py_err)?;
    Ok(Problem {
        inner: Arc::new(problem),
        recipe: None,
    })
}

#[pymethods]
impl Problem {
    /// Reads a problem file (SPEC section 3).
    #[staticmethod]
    #[pyo3(signature = (path, k=None))]
    fn from_file(py: Python<'_>, path: PathBuf, k: Option<&Bound<'_, PyAny>>) -> PyResult<Problem> {
        let k = args::opt_usize(k, OPTIONS, "k")?;
        let mut problem = py
            .detach(|| ksurv::Problem::from_file(&path))
            .map_err(py_err)?;
        if let Some(k) = k {
            check_k(k, problem.n())?;
            problem.k = k;
        }
        let absolute = std::path::absolute(&path).unwrap_or(path);
        let recipe = crate::pickle::recipe(
            py,
            "from_file",
            vec![absolute.into_pyobject(py)?.into_any()],
            &[(
                "k",
                k.map(|k| k.into_pyobject(py))
                    .transpose()?
                    .map(|x| x.into_any())
                    .as_ref(),
            )],
        )?;
        Ok(Problem {
            inner: Arc::new(problem),
            recipe: Some(recipe),
        })
    }

    /// A grid from a 2-D numpy bool array (`True` = blocked, indexed `[y, x]`).
    #[staticmethod]
    #[pyo3(signature = (occupancy, start, goal, robots=None, k=None, radius=None, p=None, neighborhood=None, *, model="disc", lethality=None, risk=None, label=None))]
    #[allow(clippy::too_many_arguments)]
    fn grid(
        py: Python<'_>,
        occupancy: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        robots: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        radius: Option<&Bound<'_, PyAny>>,
        p: Option<&Bound<'_, PyAny>>,
        neighborhood: Option<&Bound<'_, PyAny>>,
        model: &str,
        lethality: Option<&Bound<'_, PyAny>>,
        risk: Option<&Bound<'_, PyAny>>,
        label: Option<String>,
    ) -> PyResult<Problem> {
        let label = label.unwrap_or_else(|| DEFAULT_LABEL.to_string());
        let rows = occupancy_rows(occupancy, &label)?;
        let neighborhood_arg = neighborhood;
        let degree = match neighborhood {
            Some(n) if !n.is_none() => args::uint(n, &label, "map.neighborhood")?,
            _ => 4,
        };
        let neighborhood = u8::try_from(degree)
            .ok()
            .and_then(Neighborhood::from_degree)
            .ok_or_else(|| {
                value_error(
                    &label,
                    "map.neighborhood",
                    format!("{degree} must be 4 or 8"),
                )
            })?;
        let b = ksurv::Problem::builder().source(MapSource::Grid {
            rows,
            neighborhood: neighborhood.degree(),
        });
        let hazards = Hazards { lethality, risk };
        let made = finish(
            py, b, true, start, goal, robots, k, radius, p, model, hazards, &label,
        )?;
        let model = pyo3::types::PyString::new(py, model).into_any();
        let label = pyo3::types::PyString::new(py, &label).into_any();
        let recipe = crate::pickle::recipe(
            py,
            "grid",
            vec![occupancy.clone(), start.clone(), goal.clone()],
            &[
                ("robots", robots),
                ("k", k),
                ("radius", radius),
                ("p", p),
                ("neighborhood", neighborhood_arg),
                ("model", Some(&model)),
                ("lethality", lethality),
                ("risk", risk),
                ("label", Some(&label)),
            ],
        )?;
        Ok(Problem {
            recipe: Some(recipe),
            ..made
        })
    }

    /// An explicit graph: vertex coordinates `(N, 2)` and undirected edges `(M, 2)` (length:
    /// the distance of the endpoints) or `(M, 3)` (with lengths).
    #[staticmethod]
    #[pyo3(signature = (vertices, edges, start, goal, robots=None, k=None, radius=None, p=None, *, model="disc", lethality=None, label=None))]
    #[allow(clippy::too_many_arguments)]
    fn graph(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        edges: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        robots: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        radius: Option<&Bound<'_, PyAny>>,
        p: Option<&Bound<'_, PyAny>>,
        model: &str,
        lethality: Option<&Bound<'_, PyAny>>,
        label: Option<String>,
    ) -> PyResult<Problem> {
        let label = label.unwrap_or_else(|| DEFAULT_LABEL.to_string());
        let spec = graph_spec(vertices, edges, &label)?;
        let b = ksurv::Problem::builder().source(MapSource::Graph(spec));
        let hazards = Hazards {
            lethality,
            risk: None,
        };
        let made = finish(
            py, b, false, start, goal, robots, k, radius, p, model, hazards, &label,
        )?;
        let model = pyo3::types::PyString::new(py, model).into_any();
        let label = pyo3::types::PyString::new(py, &label).into_any();
        let recipe = crate::pickle::recipe(
            py,
            "graph",
            vec![vertices.clone(), edges.clone(), start.clone(), goal.clone()],
            &[
                ("robots", robots),
                ("k", k),
                ("radius", radius),
                ("p", p),
                ("model", Some(&model)),
                ("lethality", lethality),
                ("label", Some(&label)),
            ],
        )?;
        Ok(Problem {
            recipe: Some(recipe),
            ..made
        })
    }

    /// Number of robots.
    #[getter]
    fn n(&self) -> usize {
        self.inner.n()
    }

    /// The survivability parameter.
    #[getter]
    fn k(&self) -> usize {
        self.inner.k
    }

    /// Where the problem came from (the file, or `<code>`), as errors name it.
    #[getter]
    fn label(&self) -> &str {
        &self.inner.file
    }

    /// Number of vertices of the graph.
    #[getter]
    fn num_vertices(&self) -> usize {
        self.inner.map.graph.num_vertices()
    }

    /// Number of undirected edges of the graph.
    #[getter]
    fn num_edges(&self) -> usize {
        self.inner.map.graph.num_edges()
    }

    /// `(width, height)` of a grid map, `None` for other maps.
    #[getter]
    fn grid_size(&self) -> Option<(usize, usize)> {
        self.inner.map.grid().map(|g| (g.width, g.height))
    }

    /// Every vertex in the map's notation, a `(V, 2)` array indexed by vertex id: cells
    /// `(x, y)` (int64) on grid maps, coordinates (float64) elsewhere (world metres, or
    /// `[lon, lat]` on OSM maps), as `Plan.paths` and `Plan.coords` give them.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let all: Vec<u32> = (0..self.inner.map.graph.num_vertices() as u32).collect();
        crate::evaluate::paths_arrays(py, &self.inner, &[all])
            .pop()
            .expect("one array")
    }

    /// Every vertex's coordinates (float64 `(V, 2)`, indexed by vertex id): world metres on ROS
    /// grids, `[lon, lat]` on OSM maps, cells on other grids.
    #[getter]
    fn coords<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let map = &self.inner.map;
        let flat: Vec<f64> = (0..map.graph.num_vertices() as u32)
            .flat_map(|v| map.vertex_notation(v))
            .collect();
        let a = numpy::ndarray::Array2::from_shape_vec((flat.len() / 2, 2), flat).expect("V x 2");
        numpy::PyArray2::from_owned_array(py, a).into_any()
    }

    /// The grid's occupancy, a bool array indexed `[y, x]` (`True` = blocked) as
    /// `Problem.grid` takes it; `None` for maps that are not grids.
    #[getter]
    fn occupancy<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        let g = self.inner.map.grid()?;
        let cells: Vec<bool> = g.vertex_of_cell.iter().map(|&v| v == u32::MAX).collect();
        let a = numpy::ndarray::Array2::from_shape_vec((g.height, g.width), cells).expect("H x W");
        Some(numpy::PyArray2::from_owned_array(py, a).into_any())
    }

    /// Each robot's `(start, goal)` vertex ids.
    #[getter]
    fn robots(&self) -> Vec<(u32, u32)> {
        self.inner
            .robots
            .iter()
            .map(|r| (r.start, r.goal))
            .collect()
    }

    /// A path named vertex by vertex (ids, cells on grids, points otherwise) as vertex ids.
    fn path(&self, vertices: &Bound<'_, PyAny>) -> PyResult<Vec<u32>> {
        crate::evaluate::one_path(&self.inner, vertices, "<path>", "path")
    }

    /// Plans paths maximising Survive_k; see the stubs (`ksurv.pyi`) for the options.
    #[pyo3(signature = (k=None, seed=None, candidates=None, local_maxima=None, generate="penalty", select="first-n", improve="joint", method="heuristic", time_limit=None, *, penalty_factor=None, window=None, max_routes=None, node_limit=None))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        py: Python<'_>,
        k: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        candidates: Option<&Bound<'_, PyAny>>,
        local_maxima: Option<&Bound<'_, PyAny>>,
        generate: &str,
        select: &str,
        improve: &str,
        method: &str,
        time_limit: Option<&Bound<'_, PyAny>>,
        penalty_factor: Option<&Bound<'_, PyAny>>,
        window: Option<&Bound<'_, PyAny>>,
        max_routes: Option<&Bound<'_, PyAny>>,
        node_limit: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::plan::Plan> {
        let request = crate::plan::Request::parse(
            &self.inner,
            crate::plan::RawOptions {
                k,
                seed,
                candidates,
                local_maxima,
                generate,
                select,
                improve,
                method,
                time_limit,
                penalty_factor,
                window,
                max_routes,
                node_limit,
            },
        )?;
        let mut plan = crate::plan::run(py, &self.inner, request)?;
        plan.recipe = self.recipe.as_ref().map(|r| r.clone_ref(py));
        Ok(plan)
    }

    /// Pickles as the call that made the problem ([`crate::pickle`]).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::pickle::reduce_problem(py, self)
    }

    /// Evaluates one path per robot; see `ksurv.evaluate`.
    #[pyo3(signature = (paths, k=None, method="exact", samples=None, seed=None))]
    fn evaluate(
        &self,
        py: Python<'_>,
        paths: &Bound<'_, PyAny>,
        k: Option<&Bound<'_, PyAny>>,
        method: &str,
        samples: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::evaluate::Evaluation> {
        let mut ev = crate::evaluate::run(py, &self.inner, paths, k, method, samples, seed)?;
        ev.recipe = self.recipe.as_ref().map(|r| r.clone_ref(py));
        Ok(ev)
    }

    fn __repr__(&self) -> String {
        let p = &self.inner;
        let map = match &p.map.kind {
            MapKind::Grid(g) => format!("{}x{} grid", g.width, g.height),
            MapKind::Geo(_) => "OSM map".to_string(),
            MapKind::Explicit => "graph".to_string(),
        };
        format!(
            "<ksurv.Problem {}: {map}, {} vertices, n = {}, k = {}>",
            p.file,
            p.map.graph.num_vertices(),
            p.n(),
            p.k
        )
    }
}

/// `k` within `1..=n`, as an option of `from_file`, `plan` or `evaluate`.
pub fn check_k(k: usize, n: usize) -> PyResult<()> {
    if k < 1 || k > n {
        return Err(value_error(
            OPTIONS,
            "k",
            format!("k = {k} is outside 1..{n}"),
        ));
    }
    Ok(())
}
