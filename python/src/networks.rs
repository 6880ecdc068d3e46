//! `Problem.from_networkx` and `Problem.from_rustworkx`: graphs of those libraries as explicit
//! graph maps. Vertex `i` is the graph's `i`-th node (networkx: in `G.nodes` order; rustworkx:
//! in `G.node_indices()` order), and `Problem.node_labels[i]` is its node.
//!
//! Neither library is imported here: a graph of a library that has not been imported cannot
//! exist, so `G` is checked against the classes of `sys.modules` and anything else is a
//! `TypeError`.

use crate::args;
use crate::value_error;
use ksurv::maps::explicit::GraphSpec;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList, PyString};

/// A graph read from Python: its nodes (by vertex id), their ids, and the map.
pub struct Network<'py> {
    /// Each vertex's node label.
    pub labels: Bound<'py, PyList>,
    /// Node label to vertex id.
    pub index: Bound<'py, PyDict>,
    /// The vertices' coordinates and the edges.
    pub spec: GraphSpec,
}

/// The class `module.name` if `module` has been imported.
fn class<'py>(py: Python<'py>, module: &str, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    let m = py
        .import("sys")?
        .getattr("modules")?
        .call_method1("get", (module,))?;
    if m.is_none() {
        return Ok(None);
    }
    Ok(m.getattr(name).ok())
}

fn is_instance(g: &Bound<'_, PyAny>, module: &str, name: &str) -> PyResult<bool> {
    match class(g.py(), module, name)? {
        Some(c) => g.is_instance(&c),
        None => Ok(false),
    }
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    let t = obj.get_type();
    let module = t
        .module()
        .map(|m| m.to_string())
        .unwrap_or_else(|_| "?".into());
    let name = t
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    if module == "builtins" {
        name
    } else {
        format!("{module}.{name}")
    }
}

/// A point `(x, y)` given for `what`.
fn point(obj: &Bound<'_, PyAny>, label: &str, field: &str) -> PyResult<[f64; 2]> {
    let bad = || {
        value_error(
            label,
            field,
            format!("{} is not a point (x, y)", args::repr(obj)),
        )
    };
    if obj.is_instance_of::<PyString>() {
        return Err(bad());
    }
    let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
        Ok(it) => it.collect::<PyResult<_>>().map_err(|_| bad())?,
        Err(_) => return Err(bad()),
    };
    let [x, y] = items.as_slice() else {
        return Err(bad());
    };
    Ok([args::float(x, label, field)?, args::float(y, label, field)?])
}

/// An edge length given for `field`: a finite non-negative number.
fn length(obj: &Bound<'_, PyAny>, label: &str, field: &str) -> PyResult<f64> {
    let w = args::float(obj, label, field)?;
    if !(w.is_finite() && w >= 0.0) {
        return Err(value_error(
            label,
            field,
            format!("length {w} must be a finite non-negative number"),
        ));
    }
    Ok(w)
}

/// Refuses `pos` and `weight` of another kind than the documented ones: a `TypeError`.
fn check_kinds(
    pos: &Bound<'_, PyAny>,
    weight: &Bound<'_, PyAny>,
    pos_callable: bool,
    pos_what: &str,
) -> PyResult<()> {
    let mapping = pos.hasattr("__getitem__")? && !pos.is_instance_of::<PyString>();
    if !(pos.is_instance_of::<PyString>() || mapping || (pos_callable && pos.is_callable())) {
        return Err(PyTypeError::new_err(format!(
            "pos must be {pos_what}, got {}",
            type_name(pos)
        )));
    }
    if !(weight.is_none() || weight.is_instance_of::<PyString>() || weight.is_callable()) {
        return Err(PyTypeError::new_err(format!(
            "weight must be the name of the edge attribute holding the length, a callable or None, got {}",
            type_name(weight)
        )));
    }
    Ok(())
}

/// The node labels and their index.
fn nodes<'py>(py: Python<'py>, labels: Bound<'py, PyList>) -> PyResult<Network<'py>> {
    let index = PyDict::new(py);
    for (i, node) in labels.iter().enumerate() {
        index.set_item(node, i)?;
    }
    Ok(Network {
        labels,
        index,
        spec: GraphSpec::default(),
    })
}

/// The vertex id of node `node`, named `field` in errors (`robots[0].start`).
pub fn vertex_of(
    net: &Network<'_>,
    node: &Bound<'_, PyAny>,
    label: &str,
    field: &str,
) -> PyResult<u64> {
    let found = net.index.get_item(node).map_err(|_| {
        value_error(
            label,
            field,
            format!(
                "{} is not a node of G (nodes are hashable)",
                args::repr(node)
            ),
        )
    })?;
    match found {
        Some(i) => i.extract(),
        None => Err(value_error(
            label,
            field,
            format!("{} is not a node of G", args::repr(node)),
        )),
    }
}

/// Refuses a directed graph: ksurv's maps are undirected.
fn undirected(g: &Bound<'_, PyAny>, label: &str, hint: &str) -> PyResult<()> {
    if g.call_method0("is_directed")?.is_truthy()? {
        return Err(value_error(
            label,
            "G",
            format!("is a directed graph; ksurv's maps are undirected (pass {hint})"),
        ));
    }
    Ok(())
}

/// A networkx graph: `pos` names the node attribute holding `(x, y)` or is a mapping
/// `{node: (x, y)}` (such as `networkx.spring_layout(G)`); `weight` names the edge attribute of
/// the length (an edge without it: the distance of its endpoints), is a callable
/// `weight(u, v, data)`, or `None` (every length the distance).
pub fn networkx<'py>(
    g: &Bound<'py, PyAny>,
    pos: &Bound<'py, PyAny>,
    weight: &Bound<'py, PyAny>,
    label: &str,
) -> PyResult<Network<'py>> {
    let py = g.py();
    if !is_instance(g, "networkx", "Graph")? {
        return Err(PyTypeError::new_err(format!(
            "G must be a networkx graph (networkx.Graph, MultiGraph or a subclass), got {}",
            type_name(g)
        )));
    }
    undirected(g, label, "G.to_undirected()")?;
    check_kinds(
        pos,
        weight,
        false,
        "the name of the node attribute holding (x, y) or a mapping {node: (x, y)}",
    )?;
    let labels = PyList::new(
        py,
        g.getattr("nodes")?
            .try_iter()?
            .collect::<PyResult<Vec<_>>>()?,
    )?;
    let mut net = nodes(py, labels)?;
    let node_data = g.getattr("nodes")?;
    let by_key = pos.is_instance_of::<PyString>();
    let mut vertices = Vec::with_capacity(net.labels.len());
    for node in net.labels.iter() {
        let field = format!("pos[{}]", args::repr(&node));
        let xy = if by_key {
            let data = node_data.get_item(&node)?;
            match data.call_method1("get", (pos,))? {
                x if x.is_none() => {
                    return Err(value_error(
                        label,
                        &format!("G.nodes[{}]", args::repr(&node)),
                        format!(
                            "has no {} attribute: give each node its (x, y) there, or pass pos= a dict {{node: (x, y)}}",
                            args::repr(pos)
                        ),
                    ))
                }
                x => x,
            }
        } else {
            pos.get_item(&node).map_err(|_| {
                value_error(
                    label,
                    &field,
                    "is missing: pos must give every node's (x, y)",
                )
            })?
        };
        vertices.push(point(&xy, label, &field)?);
    }
    let callable = weight.is_callable() && !weight.is_none();
    let mut edges = Vec::new();
    for e in g
        .call_method("edges", (), Some(&[("data", true)].into_py_dict(py)?))?
        .try_iter()?
    {
        let e = e?;
        let (u, v, data): (Bound<'_, PyAny>, Bound<'_, PyAny>, Bound<'_, PyAny>) = e.extract()?;
        let field = format!("G.edges[{}, {}]", args::repr(&u), args::repr(&v));
        let w = if weight.is_none() {
            None
        } else if callable {
            let w = weight.call1((&u, &v, &data))?;
            if w.is_none() {
                None
            } else {
                Some(length(&w, label, &field)?)
            }
        } else {
            match data.call_method1("get", (weight,))? {
                w if w.is_none() => None,
                w => Some(length(
                    &w,
                    label,
                    &format!("{field}[{}]", args::repr(weight)),
                )?),
            }
        };
        let a = vertex_of(&net, &u, label, &field)?;
        let b = vertex_of(&net, &v, label, &field)?;
        edges.push((a, b, w));
    }
    net.spec = GraphSpec { vertices, edges };
    Ok(net)
}

/// A rustworkx `PyGraph`: `pos` names the key of each node payload (a dict) holding `(x, y)`,
/// is a mapping `{index: (x, y)}` (such as `rustworkx.spring_layout(G)`), or a callable
/// `pos(payload)`; `weight` names the key of each edge payload (a dict) holding the length
/// (an edge without it: the distance), is a callable `weight(payload)`, or `None`.
pub fn rustworkx<'py>(
    g: &Bound<'py, PyAny>,
    pos: &Bound<'py, PyAny>,
    weight: &Bound<'py, PyAny>,
    label: &str,
) -> PyResult<Network<'py>> {
    let py = g.py();
    if is_instance(g, "rustworkx", "PyDiGraph")? {
        return Err(value_error(
            label,
            "G",
            "is a directed graph; ksurv's maps are undirected (pass G.to_undirected())",
        ));
    }
    if !is_instance(g, "rustworkx", "PyGraph")? {
        return Err(PyTypeError::new_err(format!(
            "G must be a rustworkx graph (rustworkx.PyGraph), got {}",
            type_name(g)
        )));
    }
    check_kinds(
        pos,
        weight,
        true,
        "the key of (x, y) in the node payloads, a mapping {index: (x, y)} or a callable",
    )?;
    let ids: Vec<Bound<'_, PyAny>> = g
        .call_method0("node_indices")?
        .try_iter()?
        .collect::<PyResult<_>>()?;
    let labels = PyList::new(py, ids)?;
    let mut net = nodes(py, labels)?;
    let by_key = pos.is_instance_of::<PyString>();
    let mut vertices = Vec::with_capacity(net.labels.len());
    for node in net.labels.iter() {
        let field = format!("pos[{}]", args::repr(&node));
        let payload = g.get_item(&node)?;
        let xy = if by_key {
            let missing = || {
                value_error(
                    label,
                    &format!("G[{}]", args::repr(&node)),
                    format!(
                        "has no {} key: give each node a dict payload with its (x, y) there, or pass pos= a mapping {{index: (x, y)}} or a callable",
                        args::repr(pos)
                    ),
                )
            };
            if !payload.is_instance_of::<PyDict>() {
                return Err(missing());
            }
            match payload.call_method1("get", (pos,))? {
                x if x.is_none() => return Err(missing()),
                x => x,
            }
        } else if pos.is_callable() {
            pos.call1((&payload,))?
        } else {
            pos.get_item(&node).map_err(|_| {
                value_error(
                    label,
                    &field,
                    "is missing: pos must give every node's (x, y)",
                )
            })?
        };
        vertices.push(point(&xy, label, &field)?);
    }
    let mut edges = Vec::new();
    for e in g.call_method0("weighted_edge_list")?.try_iter()? {
        let (u, v, payload): (Bound<'_, PyAny>, Bound<'_, PyAny>, Bound<'_, PyAny>) =
            e?.extract()?;
        let field = format!("G.edges[{}, {}]", args::repr(&u), args::repr(&v));
        let w = if weight.is_none() {
            None
        } else if weight.is_callable() {
            let w = weight.call1((&payload,))?;
            if w.is_none() {
                None
            } else {
                Some(length(&w, label, &field)?)
            }
        } else if payload.is_instance_of::<PyDict>() {
            match payload.call_method1("get", (weight,))? {
                w if w.is_none() => None,
                w => Some(length(
                    &w,
                    label,
                    &format!("{field}[{}]", args::repr(weight)),
                )?),
            }
        } else {
            None
        };
        let a = vertex_of(&net, &u, label, &field)?;
        let b = vertex_of(&net, &v, label, &field)?;
        edges.push((a, b, w));
    }
    net.spec = GraphSpec { vertices, edges };
    Ok(net)
}

/// Paths of vertex ids as node labels (the ids themselves without labels).
pub fn node_paths<'py>(
    py: Python<'py>,
    labels: &Option<Py<PyList>>,
    paths: &[Vec<u32>],
) -> PyResult<Vec<Vec<Bound<'py, PyAny>>>> {
    paths
        .iter()
        .map(|p| {
            p.iter()
                .map(|&v| match labels {
                    Some(l) => l.bind(py).get_item(v as usize),
                    None => Ok(v.into_pyobject(py)?.into_any()),
                })
                .collect()
        })
        .collect()
}

/// A string argument's default (`pos="pos"`, `weight="weight"`), as an object: `None` is a
/// value of these arguments, not their absence.
pub fn default_name(name: &str) -> Py<PyAny> {
    Python::attach(|py| PyString::new(py, name).into_any().unbind())
}
