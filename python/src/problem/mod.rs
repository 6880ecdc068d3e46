//! `ksurv.Problem`: a problem file, a numpy occupancy grid or an explicit graph, with its traps,
//! robots and `k`. The class and what it tells about itself live here (its accessors, value
//! equality, pickling); its constructors in [`build`] and [`graphs`], and the calls on it in
//! [`crate::plan`], [`crate::evaluate`], [`crate::sample`] and [`crate::defend`].

mod build;
mod graphs;

use ksurv::maps::{Map, MapKind};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// A k-survivability problem: a map, its random traps, the robots and ``k`` (immutable).
///
/// Make one with :meth:`Problem.grid` (a numpy occupancy grid), :meth:`Problem.graph` (an
/// explicit graph) or :meth:`Problem.from_file` (a problem file, as ``ksurv plan`` reads);
/// the class has no public constructor. A problem is a value: it pickles (as the call that made
/// it) and copies, and two problems are equal (``==``, with equal hashes) when their maps,
/// traps, robots, ``k``, defence blocks and node labels are, whatever their labels.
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
/// >>> problem == ksurv.Problem.grid(occupancy, (0, 2), (7, 2), robots=2, radius=1, p=0.05, label="again")
/// True
#[pyclass(frozen, module = "ksurv")]
pub struct Problem {
    pub(crate) inner: Arc<ksurv::Problem>,
    /// How it was made, for pickling ([`crate::pickle`]).
    pub(crate) recipe: Option<Py<PyAny>>,
    /// The node label of each vertex, for problems made from a networkx or rustworkx graph
    /// ([`crate::networks`]).
    pub(crate) labels: Option<Py<PyList>>,
    /// The problem file's `defence` block, for [`crate::defend`].
    pub(crate) defence: Option<ksurv::defend::Defence>,
}

impl Problem {
    /// A problem without a recipe, node labels or defence block (the constructors add theirs).
    pub(crate) fn bare(inner: ksurv::Problem) -> Problem {
        Problem {
            inner: Arc::new(inner),
            recipe: None,
            labels: None,
            defence: None,
        }
    }

    /// Is `self` the same problem as `other` (see the class doc)? Node labels compare with
    /// Python's `==`.
    pub(crate) fn same(&self, py: Python<'_>, other: &Problem) -> PyResult<bool> {
        let labels = match (&self.labels, &other.labels) {
            (None, None) => true,
            (Some(a), Some(b)) => a.bind(py).eq(b.bind(py))?,
            _ => false,
        };
        Ok(labels
            && self.defence == other.defence
            && (Arc::ptr_eq(&self.inner, &other.inner) || same_problem(&self.inner, &other.inner)))
    }
}

/// Are two library problems the same instance: the same map (graph, coordinates, lengths and
/// notation), trap model as written, robots, `k` and snapping? Their labels (`file`) aside.
fn same_problem(a: &ksurv::Problem, b: &ksurv::Problem) -> bool {
    a.k == b.k
        && a.robots == b.robots
        && a.trap_spec == b.trap_spec
        && a.snaps == b.snaps
        && a.snap_tolerance == b.snap_tolerance
        && same_map(&a.map, &b.map)
}

/// Are two maps the same: graph (coordinates, neighbours and arc lengths, bit for bit) and
/// notation (grid layout and frame, or projection)?
fn same_map(a: &Map, b: &Map) -> bool {
    let (ga, gb) = (&a.graph, &b.graph);
    let bits = |x: &[f64], y: &[f64]| {
        x.len() == y.len() && x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits())
    };
    let kinds = match (&a.kind, &b.kind) {
        (MapKind::Grid(x), MapKind::Grid(y)) => {
            (x.width, x.height, x.neighborhood, x.frame)
                == (y.width, y.height, y.neighborhood, y.frame)
                && x.vertex_of_cell == y.vertex_of_cell
                && x.cell_of_vertex == y.cell_of_vertex
        }
        (MapKind::Geo(x), MapKind::Geo(y)) => x == y,
        (MapKind::Explicit, MapKind::Explicit) => true,
        _ => false,
    };
    kinds
        && ga.num_vertices() == gb.num_vertices()
        && ga.num_arcs() == gb.num_arcs()
        && bits(ga.coords().as_flattened(), gb.coords().as_flattened())
        && bits(ga.arc_lengths(), gb.arc_lengths())
        && (0..ga.num_vertices() as u32).all(|v| ga.neighbors(v) == gb.neighbors(v))
}

#[pymethods]
impl Problem {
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
        crate::evaluate::paths::paths_arrays(py, &self.inner, &[all])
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
        crate::evaluate::paths::one_path(&self.inner, vertices, "<path>", "path")
    }

    /// Pickles as the call that made the problem, with copies of its arguments.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::pickle::reduce_problem(py, self)
    }

    /// A problem is immutable: its copy is itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// A problem is immutable: its deep copy is itself.
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    /// Problems are equal when they are the same instance (see the class doc).
    fn __eq__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        match other.cast::<Problem>() {
            Ok(o) => self.same(py, o.get()),
            Err(_) => Ok(false),
        }
    }

    /// A hash of what equality compares that is cheap to compute: the sizes, robots and `k`.
    fn __hash__(&self) -> u64 {
        let p = &self.inner;
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (
            p.k,
            &p.robots,
            p.map.graph.num_vertices(),
            p.map.graph.num_arcs(),
        )
            .hash(&mut h);
        self.defence.as_ref().map(|d| d.budget).hash(&mut h);
        h.finish()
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
