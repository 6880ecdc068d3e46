//! The constructors of `ksurv.Problem` from a networkx or a rustworkx graph
//! (`from_networkx`, `from_rustworkx`): the graph read by [`crate::networks`], the rest of the
//! arguments as `Problem.graph` takes them.

use super::Problem;
use crate::inputs::Hazards;
use ksurv::maps::MapSource;
use ksurv::problem::builder::DEFAULT_LABEL;
use pyo3::prelude::*;

#[pymethods]
impl Problem {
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
    let made = super::build::finish(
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
