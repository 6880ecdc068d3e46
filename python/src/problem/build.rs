//! The constructors of `ksurv.Problem` from a problem file, a numpy occupancy grid or an
//! explicit graph (`from_file`, `grid`, `graph`), and the trap, robot and `k` arguments they
//! share with the graph constructors of [`super::graphs`] ([`finish`]).

use super::Problem;
use crate::args::{self, OPTIONS};
use crate::inputs::{graph_spec, occupancy_rows, profile, risk_values, Hazards};
use crate::{py_err, value_error};
use ksurv::maps::MapSource;
use ksurv::problem::builder::DEFAULT_LABEL;
use ksurv::{Neighborhood, ProblemBuilder};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

/// The trap model of `grid` and `graph`.
fn traps(
    b: ProblemBuilder,
    model: &str,
    radius: f64,
    p: f64,
    label: &str,
) -> PyResult<ProblemBuilder> {
    let models = ["disc", "variable-disc"];
    Ok(
        match args::choice(model, label, "traps.model", "model", &models)? {
            0 => b.disc_traps(radius, p),
            _ => b.variable_disc_traps(radius, p),
        },
    )
}

/// Robots, traps and k, then the build (without the GIL).
#[allow(clippy::too_many_arguments)]
pub(super) fn finish(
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
    let given = args::given;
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
    let problem = crate::interrupt::run(py, move |_| b.build())?.map_err(py_err)?;
    Ok(Problem::bare(problem))
}

/// A problem file, as `ksurv defend` reads one: its `defence` block, if any, taken out and
/// parsed against the problem's map (the rest is the problem `ksurv plan` reads).
fn read_file(path: &Path) -> ksurv::Result<(ksurv::Problem, Option<ksurv::defend::Defence>)> {
    let label = path.display().to_string();
    let mut value = ksurv::problem::read_json(path)?;
    let block = ksurv::defend::take_defence(&mut value);
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let problem = ksurv::Problem::from_json(&value, &base, &label)?;
    let defence = block
        .map(|b| ksurv::defend::parse_defence(&b, &problem.map, &label))
        .transpose()?;
    Ok((problem, defence))
}

#[pymethods]
impl Problem {
    /// Reads a problem file, as ``ksurv plan PROBLEM`` does.
    ///
    /// A problem file is JSON with ``map`` (an inline ``grid`` of rows, a MovingAI or ROS map
    /// file, an OSM extract or an explicit ``graph``), ``traps``, ``robots`` and ``k``, and
    /// optionally a ``defence`` block (as ``ksurv defend`` reads it: ``{"budget": B, "sites":
    /// "all" or [vertex, ...], "hazard": {"p": P, "lethality": {...}}}``), which
    /// :meth:`Problem.defend` uses. Loading runs on a worker thread; Ctrl-C
    /// (``KeyboardInterrupt``) is raised at once.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The problem file. Map files it names are read relative to its folder.
    /// k : int, optional
    ///     Overrides the file's ``k`` (``1 <= k <= n``).
    ///
    /// Returns
    /// -------
    /// Problem
    ///     The problem; it pickles as ``from_file`` of the file's absolute path.
    ///
    /// Raises
    /// ------
    /// FileNotFoundError
    ///     The file (or a map file it names) does not exist.
    /// OSError
    ///     It cannot be read.
    /// ValueError
    ///     The file is not a valid problem (``FILE: FIELD: what is wrong``, also for its
    ///     ``defence`` block), or ``k`` is out of range.
    ///
    /// Examples
    /// --------
    /// >>> import json, os, tempfile, ksurv
    /// >>> spec = {"map": {"grid": ["......", ".@@@@.", "......"]},
    /// ...         "traps": {"model": "disc", "radius": 1.5, "p": 0.05},
    /// ...         "robots": {"count": 3, "start": [0, 1], "goal": [5, 1]}, "k": 2}
    /// >>> path = os.path.join(tempfile.mkdtemp(), "tiny.json")
    /// >>> with open(path, "w") as f:
    /// ...     json.dump(spec, f)
    /// >>> problem = ksurv.Problem.from_file(path, k=1)
    /// >>> problem.n, problem.k, problem.grid_size
    /// (3, 1, (6, 3))
    #[staticmethod]
    #[pyo3(signature = (path, k=None), text_signature = "(path, k=None)")]
    fn from_file(py: Python<'_>, path: PathBuf, k: Option<&Bound<'_, PyAny>>) -> PyResult<Problem> {
        let k = args::opt_usize(k, OPTIONS, "k")?;
        let file = path.clone();
        let (mut problem, defence) =
            crate::interrupt::run(py, move |_| read_file(&file))?.map_err(py_err)?;
        if let Some(k) = k {
            args::check_k(k, problem.n())?;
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
            recipe: Some(recipe),
            defence,
            ..Problem::bare(problem)
        })
    }

    /// A grid map from a 2-D numpy array, with traps, robots and ``k``.
    ///
    /// The defaults are those of ``ksurv plan --map``: 5 robots, ``k = 1``, a disc trap of
    /// radius 5 cells about every free cell, each present with probability 0.004.
    ///
    /// Parameters
    /// ----------
    /// occupancy : array_like
    ///     A 2-D array indexed ``[y, x]``: bools (``True`` = blocked) or integers (non-zero =
    ///     blocked), so a 0/1 mask or a uint8 image works as it is. Free cells are the vertices,
    ///     numbered row by row.
    /// start, goal : int or (int, int)
    ///     Every robot's start and goal: a cell ``(x, y)`` or a vertex id.
    /// robots : int, default 5
    ///     Number of robots, all from ``start`` to ``goal``.
    /// k : int, default 1
    ///     Survive_k is the probability that at least ``k`` robots arrive (``1 <= k <= robots``).
    /// radius : float, optional
    ///     The trap radius in cells (default 5; the mean radius for ``model="variable-disc"``).
    ///     Leave it out with ``lethality`` or ``risk``.
    /// p : float, optional
    ///     Each trap's probability of being present (default 0.004). Leave it out with ``risk``.
    /// neighborhood : int, default 4
    ///     4 (moves along rows and columns) or 8 (diagonals too).
    /// model : str, default "disc"
    ///     ``"disc"`` (a disc of ``radius`` about every free cell) or ``"variable-disc"``
    ///     (discs of random radius, geometric with mean ``radius``).
    /// lethality : dict, optional
    ///     A soft-hazard profile: a hazard about every free cell, present with probability
    ///     ``p``, that kills a robot passing at distance ``d`` with probability
    ///     ``lethality(d)``. Profiles: ``{"profile": "step", "radius": r, "peak": q}``,
    ///     ``"linear"`` (``radius``, ``peak``), ``"exponential"`` (``scale``, ``radius``,
    ///     ``peak``) and ``"table"`` (``distances``, ``values``).
    /// risk : array_like, optional
    ///     A float array of the occupancy's shape: each cell's hazard presence probability
    ///     (cells of value 0 hold no hazard), with the ``lethality`` profile (required).
    /// label : str, optional
    ///     The problem's name in error messages (default ``"<code>"``).
    /// threshold : float, optional
    ///     With a threshold, the cells whose value is greater than it are blocked and the
    ///     others free, and ``occupancy`` may hold floats (occupancy probabilities, a
    ///     grey-level image, a cost map); NaN cells are refused. Without one, bools and
    ///     integers only, non-zero blocked.
    ///
    /// Returns
    /// -------
    /// Problem
    ///     The problem.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A bad argument, named as ``LABEL: FIELD: what is wrong``: an array that is not 2-D
    ///     bools or integers (or, with ``threshold``, floats without NaN), a blocked or outside start or goal, a goal not reachable, a
    ///     probability outside [0, 1], ``k`` outside ``1..robots``, conflicting hazard
    ///     arguments, an unknown model.
    /// TypeError
    ///     ``model`` or ``label`` is not a string.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=np.uint8)
    /// >>> occupancy[1:4, 4] = 255                  # a wall, as in a grey-level image
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> problem.grid_size, problem.num_vertices, problem.n, problem.k
    /// ((8, 5), 37, 2, 1)
    ///
    /// Soft hazards, linear in the distance:
    ///
    /// >>> soft = ksurv.Problem.grid(occupancy, (0, 2), (7, 2), robots=2, p=0.05,
    /// ...                           lethality={"profile": "linear", "radius": 2, "peak": 0.5})
    /// >>> 0 < soft.plan().survivability < 1
    /// True
    ///
    /// Occupancy probabilities, blocked above one half:
    ///
    /// >>> probabilities = np.full((5, 8), 0.1)
    /// >>> probabilities[1:4, 4] = 0.9
    /// >>> ksurv.Problem.grid(probabilities, (0, 2), (7, 2), threshold=0.5).num_vertices
    /// 37
    #[staticmethod]
    #[pyo3(
        signature = (occupancy, start, goal, robots=None, k=None, radius=None, p=None, neighborhood=None, *, model="disc", lethality=None, risk=None, label=None, threshold=None),
        text_signature = "(occupancy, start, goal, robots=5, k=1, radius=None, p=None, neighborhood=4, *, model='disc', lethality=None, risk=None, label=None, threshold=None)"
    )]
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
        threshold: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Problem> {
        let label = label.unwrap_or_else(|| DEFAULT_LABEL.to_string());
        let cutoff = args::opt_float(threshold, &label, "threshold")?;
        let rows = occupancy_rows(occupancy, &label, cutoff)?;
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
                ("threshold", threshold),
            ],
        )?;
        Ok(Problem {
            recipe: Some(recipe),
            ..made
        })
    }

    /// An explicit graph map from vertex coordinates and undirected edges.
    ///
    /// Traps are discs about every vertex, as on grids; a trap covers the vertices within
    /// ``radius`` of its centre (in the coordinates' units).
    ///
    /// Parameters
    /// ----------
    /// vertices : array_like
    ///     ``(N, 2)`` coordinates, row ``i`` being vertex ``i``.
    /// edges : array_like
    ///     ``(M, 2)`` vertex ids (each edge's length is the distance of its endpoints) or
    ///     ``(M, 3)`` rows ``(u, v, length)``; a list may mix the two forms.
    /// start, goal : int or (float, float)
    ///     Every robot's start and goal: a vertex id, or a point ``(x, y)`` (its nearest
    ///     vertex).
    /// robots : int, default 5
    ///     Number of robots.
    /// k : int, default 1
    ///     Survive_k is the probability that at least ``k`` robots arrive.
    /// radius : float, optional
    ///     The trap radius (default 5). Leave it out with ``lethality``.
    /// p : float, default 0.004
    ///     Each trap's probability of being present.
    /// model : str, default "disc"
    ///     ``"disc"`` or ``"variable-disc"`` (random radii of mean ``radius``).
    /// lethality : dict, optional
    ///     A soft-hazard profile, as for :meth:`Problem.grid`.
    /// label : str, optional
    ///     The problem's name in error messages (default ``"<code>"``).
    ///
    /// Returns
    /// -------
    /// Problem
    ///     The problem.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     Bad arrays (named ``map.graph.vertices`` or ``map.graph.edges``), an edge to a
    ///     vertex that does not exist, a goal not reachable, or another bad argument.
    /// TypeError
    ///     ``model`` or ``label`` is not a string.
    ///
    /// Examples
    /// --------
    /// >>> import ksurv
    /// >>> vertices = [[0, 0], [1, 1], [1, -1], [2, 0]]
    /// >>> edges = [(0, 1), (1, 3), (0, 2), (2, 3)]
    /// >>> problem = ksurv.Problem.graph(vertices, edges, start=0, goal=3, robots=2, radius=0.5, p=0.3)
    /// >>> problem.num_vertices, problem.num_edges
    /// (4, 4)
    /// >>> plan = problem.plan()
    /// >>> sorted(plan.vertices)
    /// [[0, 1, 3], [0, 2, 3]]
    /// >>> round(plan.survivability, 4)    # 0.7^2 (1 - 0.3^2)
    /// 0.4459
    #[staticmethod]
    #[pyo3(
        signature = (vertices, edges, start, goal, robots=None, k=None, radius=None, p=None, *, model="disc", lethality=None, label=None),
        text_signature = "(vertices, edges, start, goal, robots=5, k=1, radius=None, p=0.004, *, model='disc', lethality=None, label=None)"
    )]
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
}
