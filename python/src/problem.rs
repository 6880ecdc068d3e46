//! `ksurv.Problem`: a problem file, a numpy occupancy grid or an explicit graph, with its traps,
//! robots and `k`.

use crate::args::{self, OPTIONS};
use crate::inputs::{graph_spec, occupancy_rows, profile, risk_values, Hazards};
use crate::{py_err, value_error};
use ksurv::maps::{MapKind, MapSource};
use ksurv::problem::builder::DEFAULT_LABEL;
use ksurv::{Neighborhood, ProblemBuilder};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::path::PathBuf;
use std::sync::Arc;

/// A k-survivability problem: a map, its random traps, the robots and ``k`` (immutable).
///
/// Make one with :meth:`Problem.grid` (a numpy occupancy grid), :meth:`Problem.graph` (an
/// explicit graph) or :meth:`Problem.from_file` (a problem file, as ``ksurv plan`` reads);
/// the class has no public constructor. A problem is a value: it pickles (as the call that made
/// it) and copies.
///
/// Examples
/// --------
/// >>> import numpy as np, ksurv
/// >>> occupancy = np.zeros((5, 8), dtype=bool)
/// >>> occupancy[1:4, 4] = True
/// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
/// >>> problem
/// <ksurv.Problem <code>: 8x5 grid, 37 vertices, n = 2, k = 1>
/// >>> round(problem.plan().survivability, 4)
/// 0.5063
#[pyclass(frozen, module = "ksurv")]
pub struct Problem {
    pub(crate) inner: Arc<ksurv::Problem>,
    /// How it was made, for pickling ([`crate::pickle`]).
    pub(crate) recipe: Option<Py<PyAny>>,
    /// The node label of each vertex, for problems made from a networkx or rustworkx graph
    /// ([`crate::networks`]).
    pub(crate) labels: Option<Py<PyList>>,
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
        labels: None,
    })
}

#[pymethods]
impl Problem {
    /// Reads a problem file, as ``ksurv plan PROBLEM`` does.
    ///
    /// A problem file is JSON with ``map`` (an inline ``grid`` of rows, a MovingAI or ROS map
    /// file, an OSM extract or an explicit ``graph``), ``traps``, ``robots`` and ``k``.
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
    ///     The file is not a valid problem (``FILE: FIELD: what is wrong``), or ``k`` is out
    ///     of range.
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
            labels: None,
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

    /// An explicit graph map from a networkx graph, with traps, robots and ``k``.
    ///
    /// Vertex ``i`` is the ``i``-th node of ``G.nodes`` (networkx keeps the order nodes were
    /// added in); :attr:`node_labels` lists the nodes by vertex id, and
    /// :attr:`Plan.node_paths` gives a plan's paths as nodes. Nodes may be any hashable
    /// objects. networkx is not imported here: anything that is not a networkx graph is a
    /// ``TypeError``.
    ///
    /// Parameters
    /// ----------
    /// G : networkx.Graph
    ///     An undirected graph (``Graph`` or ``MultiGraph``; directed graphs are refused: pass
    ///     ``G.to_undirected()``).
    /// start, goal : hashable
    ///     Every robot's start and goal nodes.
    /// pos : str or mapping, default "pos"
    ///     Each node's coordinates ``(x, y)``: the name of the node attribute that holds them,
    ///     or a mapping ``{node: (x, y)}`` such as ``networkx.spring_layout(G)``. Traps are
    ///     discs in these coordinates.
    /// weight : str, callable or None, default "weight"
    ///     Each edge's length: the name of the edge attribute that holds it (an edge without
    ///     it has the distance of its endpoints), a callable ``weight(u, v, data)`` (``None``
    ///     for the distance), or ``None`` (every edge the distance of its endpoints).
    /// robots : int, default 5
    ///     Number of robots.
    /// k : int, default 1
    ///     Survive_k is the probability that at least ``k`` robots arrive.
    /// radius : float, optional
    ///     The trap radius (default 5). Leave it out with ``lethality``.
    /// p : float, default 0.004
    ///     Each trap's probability of being present.
    /// model : str, default "disc"
    ///     ``"disc"`` or ``"variable-disc"``, as for :meth:`Problem.graph`.
    /// lethality : dict, optional
    ///     A soft-hazard profile, as for :meth:`Problem.grid`.
    /// label : str, optional
    ///     The problem's name in error messages (default ``"<code>"``).
    ///
    /// Returns
    /// -------
    /// Problem
    ///     The problem; it pickles as this call with a copy of ``G``.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     ``G`` is not a networkx graph.
    /// ValueError
    ///     A directed graph, a node without coordinates, a negative or non-numeric length, a
    ///     start or goal that is not a node, or another bad argument (as :meth:`Problem.graph`).
    ///
    /// Examples
    /// --------
    /// >>> import networkx as nx, ksurv
    /// >>> G = nx.Graph()
    /// >>> G.add_nodes_from([("depot", {"pos": (0, 0)}), ("north", {"pos": (1, 1)}),
    /// ...                   ("south", {"pos": (1, -1)}), ("dock", {"pos": (2, 0)})])
    /// >>> G.add_edges_from([("depot", "north"), ("north", "dock"), ("depot", "south"),
    /// ...                   ("south", "dock", {"weight": 1.5})])
    /// >>> problem = ksurv.Problem.from_networkx(G, "depot", "dock", robots=2, radius=0.5, p=0.3)
    /// >>> problem.node_labels
    /// ['depot', 'north', 'south', 'dock']
    /// >>> sorted(problem.plan().node_paths)
    /// [['depot', 'north', 'dock'], ['depot', 'south', 'dock']]
    #[staticmethod]
    #[pyo3(
        signature = (G, start, goal, *, pos=crate::networks::default_name("pos"), weight=crate::networks::default_name("weight"), robots=None, k=None, radius=None, p=None, model="disc", lethality=None, label=None),
        text_signature = "(G, start, goal, *, pos='pos', weight='weight', robots=5, k=1, radius=None, p=0.004, model='disc', lethality=None, label=None)"
    )]
    #[allow(clippy::too_many_arguments, non_snake_case)]
    fn from_networkx(
        py: Python<'_>,
        G: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        pos: Py<PyAny>,
        weight: Py<PyAny>,
        robots: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        radius: Option<&Bound<'_, PyAny>>,
        p: Option<&Bound<'_, PyAny>>,
        model: &str,
        lethality: Option<&Bound<'_, PyAny>>,
        label: Option<String>,
    ) -> PyResult<Problem> {
        let label = label.unwrap_or_else(|| DEFAULT_LABEL.to_string());
        let (pos, weight) = (pos.bind(py), weight.bind(py));
        let net = crate::networks::networkx(G, pos, weight, &label)?;
        let args = NetworkArgs {
            G,
            start,
            goal,
            pos,
            weight,
            robots,
            k,
            radius,
            p,
            model,
            lethality,
        };
        from_network(py, "from_networkx", net, args, &label)
    }

    /// An explicit graph map from a rustworkx graph, with traps, robots and ``k``.
    ///
    /// Vertex ``i`` is the ``i``-th node of ``G.node_indices()``; :attr:`node_labels` lists
    /// those node indices by vertex id, and :attr:`Plan.node_paths` gives a plan's paths as
    /// node indices. rustworkx is not imported here: anything that is not a rustworkx graph is
    /// a ``TypeError``.
    ///
    /// Parameters
    /// ----------
    /// G : rustworkx.PyGraph
    ///     An undirected graph (a ``PyDiGraph`` is refused: pass ``G.to_undirected()``).
    /// start, goal : int
    ///     Every robot's start and goal node indices.
    /// pos : str, mapping or callable, default "pos"
    ///     Each node's coordinates ``(x, y)``: the key holding them in each node's payload (a
    ///     dict), a mapping ``{index: (x, y)}`` such as ``rustworkx.spring_layout(G)``, or a
    ///     callable ``pos(payload)``.
    /// weight : str, callable or None, default "weight"
    ///     Each edge's length: the key holding it in each edge's payload (a dict; an edge
    ///     without it has the distance of its endpoints), a callable ``weight(payload)``
    ///     (``None`` for the distance), or ``None`` (every edge the distance).
    /// robots : int, default 5
    ///     Number of robots.
    /// k : int, default 1
    ///     Survive_k is the probability that at least ``k`` robots arrive.
    /// radius : float, optional
    ///     The trap radius (default 5). Leave it out with ``lethality``.
    /// p : float, default 0.004
    ///     Each trap's probability of being present.
    /// model : str, default "disc"
    ///     ``"disc"`` or ``"variable-disc"``.
    /// lethality : dict, optional
    ///     A soft-hazard profile, as for :meth:`Problem.grid`.
    /// label : str, optional
    ///     The problem's name in error messages (default ``"<code>"``).
    ///
    /// Returns
    /// -------
    /// Problem
    ///     The problem; it pickles as this call with a copy of ``G``.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     ``G`` is not a rustworkx ``PyGraph``.
    /// ValueError
    ///     A directed graph, a node without coordinates, a bad length, a start or goal that
    ///     is not a node index, or another bad argument.
    ///
    /// Examples
    /// --------
    /// >>> import rustworkx as rx, ksurv
    /// >>> G = rx.PyGraph()
    /// >>> a, b, c, d = G.add_nodes_from([{"pos": (0, 0)}, {"pos": (1, 1)}, {"pos": (1, -1)}, {"pos": (2, 0)}])
    /// >>> _ = G.add_edges_from([(a, b, {}), (b, d, {}), (a, c, {}), (c, d, {"weight": 1.5})])
    /// >>> problem = ksurv.Problem.from_rustworkx(G, a, d, robots=2, radius=0.5, p=0.3)
    /// >>> sorted(problem.plan().node_paths)
    /// [[0, 1, 3], [0, 2, 3]]
    #[staticmethod]
    #[pyo3(
        signature = (G, start, goal, *, pos=crate::networks::default_name("pos"), weight=crate::networks::default_name("weight"), robots=None, k=None, radius=None, p=None, model="disc", lethality=None, label=None),
        text_signature = "(G, start, goal, *, pos='pos', weight='weight', robots=5, k=1, radius=None, p=0.004, model='disc', lethality=None, label=None)"
    )]
    #[allow(clippy::too_many_arguments, non_snake_case)]
    fn from_rustworkx(
        py: Python<'_>,
        G: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        pos: Py<PyAny>,
        weight: Py<PyAny>,
        robots: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        radius: Option<&Bound<'_, PyAny>>,
        p: Option<&Bound<'_, PyAny>>,
        model: &str,
        lethality: Option<&Bound<'_, PyAny>>,
        label: Option<String>,
    ) -> PyResult<Problem> {
        let label = label.unwrap_or_else(|| DEFAULT_LABEL.to_string());
        let (pos, weight) = (pos.bind(py), weight.bind(py));
        let net = crate::networks::rustworkx(G, pos, weight, &label)?;
        let args = NetworkArgs {
            G,
            start,
            goal,
            pos,
            weight,
            robots,
            k,
            radius,
            p,
            model,
            lethality,
        };
        from_network(py, "from_rustworkx", net, args, &label)
    }

    /// int: Number of robots.
    #[getter]
    fn n(&self) -> usize {
        self.inner.n()
    }

    /// int: The survivability parameter: Survive_k counts the outcomes where at least ``k``
    /// robots arrive.
    #[getter]
    fn k(&self) -> usize {
        self.inner.k
    }

    /// str: Where the problem came from, as its error messages name it: the file, or
    /// ``"<code>"`` (or the ``label`` given).
    #[getter]
    fn label(&self) -> &str {
        &self.inner.file
    }

    /// int: Number of vertices of the map's graph (free cells on grids).
    #[getter]
    fn num_vertices(&self) -> usize {
        self.inner.map.graph.num_vertices()
    }

    /// int: Number of undirected edges of the map's graph.
    #[getter]
    fn num_edges(&self) -> usize {
        self.inner.map.graph.num_edges()
    }

    /// tuple of int or None: ``(width, height)`` of a grid map; ``None`` for other maps.
    #[getter]
    fn grid_size(&self) -> Option<(usize, usize)> {
        self.inner.map.grid().map(|g| (g.width, g.height))
    }

    /// numpy.ndarray: Every vertex in the map's notation, ``(V, 2)`` by vertex id.
    ///
    /// Cells ``(x, y)`` (int64) on grid maps, coordinates (float64) elsewhere (world metres on
    /// ROS maps, ``[lon, lat]`` on OSM maps), as :attr:`Plan.paths` gives them.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let all: Vec<u32> = (0..self.inner.map.graph.num_vertices() as u32).collect();
        crate::evaluate::paths_arrays(py, &self.inner, &[all])
            .pop()
            .expect("one array")
    }

    /// numpy.ndarray: Every vertex's coordinates, float64 ``(V, 2)`` by vertex id.
    ///
    /// World metres on ROS grids, ``[lon, lat]`` on OSM maps, cells on other grids.
    #[getter]
    fn coords<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let map = &self.inner.map;
        let flat: Vec<f64> = (0..map.graph.num_vertices() as u32)
            .flat_map(|v| map.vertex_notation(v))
            .collect();
        let a = numpy::ndarray::Array2::from_shape_vec((flat.len() / 2, 2), flat).expect("V x 2");
        numpy::PyArray2::from_owned_array(py, a).into_any()
    }

    /// numpy.ndarray or None: The grid's occupancy, bool ``[y, x]`` with ``True`` = blocked
    /// (as :meth:`Problem.grid` takes it); ``None`` for maps that are not grids.
    #[getter]
    fn occupancy<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        let g = self.inner.map.grid()?;
        let cells: Vec<bool> = g.vertex_of_cell.iter().map(|&v| v == u32::MAX).collect();
        let a = numpy::ndarray::Array2::from_shape_vec((g.height, g.width), cells).expect("H x W");
        Some(numpy::PyArray2::from_owned_array(py, a).into_any())
    }

    /// list or None: The node of each vertex id, for problems made by
    /// :meth:`Problem.from_networkx` (networkx nodes) or :meth:`Problem.from_rustworkx` (node
    /// indices); ``None`` for other problems. ``{node: i for i, node in
    /// enumerate(problem.node_labels)}`` maps nodes back to vertex ids.
    #[getter]
    fn node_labels<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyList>>> {
        self.labels
            .as_ref()
            .map(|l| PyList::new(py, l.bind(py).iter()))
            .transpose()
    }

    /// list of (int, int): Each robot's ``(start, goal)`` vertex ids.
    #[getter]
    fn robots(&self) -> Vec<(u32, u32)> {
        self.inner
            .robots
            .iter()
            .map(|r| (r.start, r.goal))
            .collect()
    }

    /// A path named vertex by vertex, as vertex ids.
    ///
    /// Parameters
    /// ----------
    /// vertices : array_like
    ///     Vertex ids (a 1-D integer sequence), or an ``(L, 2)`` array: cells ``(x, y)`` on
    ///     grid maps, points (their nearest vertex) on graphs, ``[lon, lat]`` on OSM maps.
    ///
    /// Returns
    /// -------
    /// list of int
    ///     The vertex ids. Consecutive vertices need not be adjacent here (``evaluate``
    ///     checks that).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A cell outside the grid or blocked, an id out of range, or an array of another
    ///     shape.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> problem.path([(0, 2), (0, 1), (0, 0)])
    /// [15, 8, 0]
    #[pyo3(signature = (vertices), text_signature = "($self, vertices)")]
    fn path(&self, vertices: &Bound<'_, PyAny>) -> PyResult<Vec<u32>> {
        crate::evaluate::one_path(&self.inner, vertices, "<path>", "path")
    }

    /// Plans one path per robot maximising Survive_k, as ``ksurv plan`` does.
    ///
    /// The same problem, options and seed give the same plan, bit for bit, as the CLI's.
    /// The plan runs on a worker thread without the GIL; Ctrl-C (``KeyboardInterrupt``) stops
    /// it within about 50 ms.
    ///
    /// Parameters
    /// ----------
    /// k : int, optional
    ///     Overrides the problem's ``k``.
    /// seed : int, default 1
    ///     The seed of the randomised steps.
    /// candidates : int, default 100
    ///     Number ``w`` of candidate paths generated.
    /// local_maxima : int, default 3
    ///     Number ``T`` of local maxima the replacement step climbs to.
    /// generate : str, default "penalty"
    ///     Candidate generator: ``"penalty"`` (the iterative penalty method),
    ///     ``"random-tree"`` (uniform random spanning trees) or ``"k-shortest"`` (Yen's k
    ///     shortest loopless paths).
    /// select : str, default "first-n"
    ///     Initial selection: ``"first-n"`` (the first n generated), ``"random"``,
    ///     ``"remote-clique"``, ``"remote-edge"``, ``"remote-pseudoforest"`` (Frechet
    ///     distance diversity) or ``"survivability"``.
    /// improve : str, default "joint"
    ///     Local search: ``"joint"`` (joint moves of coinciding paths) or ``"paper"`` (the
    ///     paper's Algorithm 1).
    /// method : str, default "heuristic"
    ///     ``"heuristic"``, or ``"exact"``: the complete search seeded with the heuristic plan
    ///     (at most 12 robots), which proves the plan optimal unless stopped.
    /// time_limit : float, optional
    ///     Seconds; past them the best plan so far is returned (``stopped_early``).
    /// penalty_factor : float, default 2.0
    ///     The ``"penalty"`` generator's factor on reused edges.
    /// window : int, default 24
    ///     Longest subpath (in vertices) that shortening replaces in one move.
    /// max_routes : int, default 12
    ///     Most distinct routes the plan uses (1 to 24); past it robots share routes.
    /// node_limit : int, optional
    ///     ``method="exact"``: stop after this many search nodes, with a proven
    ///     ``upper_bound``.
    ///
    /// Returns
    /// -------
    /// Plan
    ///     The paths, their exact survivor distribution and the planner's report.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A bad option (``<options>: NAME: what is wrong``), or a problem beyond a limit
    ///     (``method="exact"`` with more than 12 robots).
    /// TypeError
    ///     A string option that is not a string.
    /// KeyboardInterrupt
    ///     Ctrl-C during the plan.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan(seed=1)
    /// >>> round(plan.survivability, 4), [len(p) for p in plan.paths]
    /// (0.5063, [12, 12])
    /// >>> best = problem.plan(method="exact")
    /// >>> best.optimal, round(best.survivability, 4)
    /// (True, 0.5063)
    #[pyo3(
        signature = (k=None, seed=None, candidates=None, local_maxima=None, generate="penalty", select="first-n", improve="joint", method="heuristic", time_limit=None, *, penalty_factor=None, window=None, max_routes=None, node_limit=None),
        text_signature = "($self, k=None, seed=1, candidates=100, local_maxima=3, generate='penalty', select='first-n', improve='joint', method='heuristic', time_limit=None, *, penalty_factor=2.0, window=24, max_routes=12, node_limit=None)"
    )]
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
        plan.labels = self.labels.as_ref().map(|l| l.clone_ref(py));
        Ok(plan)
    }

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
        use pyo3::types::PyDict;
        let seed = match seed {
            Some(s) if !s.is_none() => args::uint(s, OPTIONS, "seed")?,
            _ => 1,
        };
        let ids = crate::evaluate::paths_of(&self.inner, paths)?;
        crate::evaluate::check_paths(&self.inner, &ids)?;
        let problem = self.inner.clone();
        let (active, arrived) = py.detach(|| ksurv_render::svg::sample_fates(&problem, &ids, seed));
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

    /// Pickles as the call that made the problem, with copies of its arguments.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::pickle::reduce_problem(py, self)
    }

    /// The survivor distribution of one path per robot: ``ksurv.evaluate(self, paths, ...)``.
    ///
    /// Parameters
    /// ----------
    /// paths : sequence of array_like
    ///     One path per robot, as :attr:`Plan.paths` or :attr:`Plan.vertices` give them.
    /// k : int, optional
    ///     Overrides the problem's ``k``.
    /// method : str, default "exact"
    ///     ``"exact"``, ``"inclusion-exclusion"`` or ``"monte-carlo"``; see
    ///     :func:`ksurv.evaluate`.
    /// samples : int, optional
    ///     ``method="monte-carlo"``: number of samples (default 100000).
    /// seed : int, optional
    ///     ``method="monte-carlo"``: the seed of the samples (default 1).
    /// return_samples : bool, default False
    ///     ``method="monte-carlo"``: also return each sample's survivor count, as
    ///     :func:`ksurv.evaluate` does.
    ///
    /// Returns
    /// -------
    /// Evaluation or (Evaluation, numpy.ndarray)
    ///     The survivor distribution and figures (and with ``return_samples=True`` the
    ///     per-sample survivor counts).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     Bad paths (``<paths>: paths[i]: ...``) or options (``<options>: NAME: ...``).
    /// KeyboardInterrupt
    ///     Ctrl-C during the evaluation.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> paths = [[(0, 2), (0, 1), (0, 0), (1, 0), (2, 0), (3, 0), (4, 0), (5, 0), (6, 0),
    /// ...           (7, 0), (7, 1), (7, 2)]] * 2
    /// >>> ev = problem.evaluate(paths)
    /// >>> round(ev.survivability, 4), ev.evaluator
    /// (0.3406, 'subset-transform')
    #[pyo3(
        signature = (paths, k=None, method="exact", samples=None, seed=None, *, return_samples=false),
        text_signature = "($self, paths, k=None, method='exact', samples=None, seed=None, *, return_samples=False)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        py: Python<'_>,
        paths: &Bound<'_, PyAny>,
        k: Option<&Bound<'_, PyAny>>,
        method: &str,
        samples: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        return_samples: bool,
    ) -> PyResult<Py<PyAny>> {
        let (mut ev, counts) = crate::evaluate::run(
            py,
            &self.inner,
            paths,
            k,
            method,
            samples,
            seed,
            return_samples,
        )?;
        ev.recipe = self.recipe.as_ref().map(|r| r.clone_ref(py));
        ev.labels = self.labels.as_ref().map(|l| l.clone_ref(py));
        crate::evaluate::wrap(py, ev, counts)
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

/// The arguments of `from_networkx` and `from_rustworkx` beside the graph's map.
#[allow(non_snake_case)]
struct NetworkArgs<'a, 'py> {
    G: &'a Bound<'py, PyAny>,
    start: &'a Bound<'py, PyAny>,
    goal: &'a Bound<'py, PyAny>,
    pos: &'a Bound<'py, PyAny>,
    weight: &'a Bound<'py, PyAny>,
    robots: Option<&'a Bound<'py, PyAny>>,
    k: Option<&'a Bound<'py, PyAny>>,
    radius: Option<&'a Bound<'py, PyAny>>,
    p: Option<&'a Bound<'py, PyAny>>,
    model: &'a str,
    lethality: Option<&'a Bound<'py, PyAny>>,
}

/// A problem on a networkx or rustworkx graph read by [`crate::networks`], made by `name`.
fn from_network(
    py: Python<'_>,
    name: &str,
    net: crate::networks::Network<'_>,
    a: NetworkArgs<'_, '_>,
    label: &str,
) -> PyResult<Problem> {
    let start = crate::networks::vertex_of(&net, a.start, label, "robots[0].start")?;
    let goal = crate::networks::vertex_of(&net, a.goal, label, "robots[0].goal")?;
    let (start_id, goal_id) = (start.into_pyobject(py)?, goal.into_pyobject(py)?);
    let b = ksurv::Problem::builder().source(MapSource::Graph(net.spec));
    let hazards = Hazards {
        lethality: a.lethality,
        risk: None,
    };
    let made = finish(
        py,
        b,
        false,
        start_id.as_any(),
        goal_id.as_any(),
        a.robots,
        a.k,
        a.radius,
        a.p,
        a.model,
        hazards,
        label,
    )?;
    let model = pyo3::types::PyString::new(py, a.model).into_any();
    let label = pyo3::types::PyString::new(py, label).into_any();
    let recipe = crate::pickle::recipe(
        py,
        name,
        vec![a.G.clone(), a.start.clone(), a.goal.clone()],
        &[
            ("pos", Some(a.pos)),
            ("weight", Some(a.weight)),
            ("robots", a.robots),
            ("k", a.k),
            ("radius", a.radius),
            ("p", a.p),
            ("model", Some(&model)),
            ("lethality", a.lethality),
            ("label", Some(&label)),
        ],
    )?;
    Ok(Problem {
        recipe: Some(recipe),
        labels: Some(net.labels.unbind()),
        ..made
    })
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
