"""Problems from networkx and rustworkx graphs: node labels as vertex ids in node order, start
and goal as nodes, positions and weights, paths back as nodes, pickling, and bad graphs. Each
library's tests run only when it is importable."""

import copy
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

import ksurv


def diamond_edges():
    return [(0, 1), (1, 3), (0, 2), (2, 3)]


# -- without either library ------------------------------------------------------------------


@pytest.mark.parametrize("method", ["from_networkx", "from_rustworkx"])
@pytest.mark.parametrize("graph", [[(0, 1)], {"a": "b"}, None, "G", np.zeros((2, 2))])
def test_not_a_graph_is_a_type_error(method, graph):
    with pytest.raises(TypeError, match=r"^G must be a (networkx|rustworkx) graph .*, got "):
        getattr(ksurv.Problem, method)(graph, 0, 1)


def test_neither_library_is_imported_to_refuse_a_non_graph():
    # In a fresh interpreter: refusing a list imports neither networkx nor rustworkx.
    code = (
        "import sys, ksurv\n"
        "for m in ('from_networkx', 'from_rustworkx'):\n"
        "    try:\n"
        "        getattr(ksurv.Problem, m)([1, 2], 0, 1)\n"
        "    except TypeError:\n"
        "        pass\n"
        "assert 'networkx' not in sys.modules and 'rustworkx' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_problems_of_other_maps_have_no_node_labels(small):
    assert small.node_labels is None
    plan = small.plan()
    assert plan.node_paths == plan.vertices
    assert plan.evaluate().node_paths == plan.vertices


# -- networkx --------------------------------------------------------------------------------


@pytest.fixture
def nx():
    return pytest.importorskip("networkx")


def labelled_diamond(nx):
    """The diamond of test_plan's graph with string nodes and a `pos` attribute."""
    G = nx.Graph()
    names = ["depot", "north", "south", "dock"]
    for name, xy in zip(names, [(0, 0), (1, 1), (1, -1), (2, 0)]):
        G.add_node(name, pos=xy)
    G.add_edges_from([(names[u], names[v]) for u, v in diamond_edges()])
    return G


def test_networkx_nodes_are_vertex_ids_in_node_order(nx):
    G = labelled_diamond(nx)
    p = ksurv.Problem.from_networkx(G, "depot", "dock", robots=2, k=1, radius=0.5, p=0.3)
    assert p.node_labels == ["depot", "north", "south", "dock"]
    assert p.robots == [(0, 3), (0, 3)]
    assert p.coords.tolist() == [[0, 0], [1, 1], [1, -1], [2, 0]]
    assert (p.num_vertices, p.num_edges) == (4, 4)
    plan = p.plan()
    # The same problem as Problem.graph of the same coordinates and edges.
    same = ksurv.Problem.graph(
        [[0, 0], [1, 1], [1, -1], [2, 0]], diamond_edges(), 0, 3, robots=2, k=1, radius=0.5, p=0.3
    ).plan()
    assert plan.survivability == same.survivability == pytest.approx(0.49 * 0.91)
    assert plan.vertices == same.vertices
    assert plan.node_paths == [[p.node_labels[v] for v in path] for path in plan.vertices]
    assert sorted(plan.node_paths) == [["depot", "north", "dock"], ["depot", "south", "dock"]]
    ev = p.evaluate(plan.vertices)
    assert ev.node_paths == plan.node_paths


def test_networkx_any_hashable_nodes(nx):
    G = nx.Graph()
    nodes = [("a", 1), 7, frozenset({1}), 2.5]
    for node, xy in zip(nodes, [(0, 0), (1, 0), (2, 0), (3, 0)]):
        G.add_node(node, pos=xy)
    G.add_edges_from(zip(nodes, nodes[1:]))
    p = ksurv.Problem.from_networkx(G, ("a", 1), 2.5, robots=1, radius=0.1, p=0.1)
    assert p.node_labels == nodes
    assert p.plan().node_paths == [nodes]


def test_networkx_pos_mapping_and_weights(nx):
    G = nx.path_graph(4)  # nodes 0..3 without attributes
    pos = {0: (0, 0), 1: (3, 4), 2: (3, 5), 3: (3, 6)}
    G.edges[1, 2]["weight"] = 10.0
    G.edges[2, 3]["length"] = 7.0
    by_weight = ksurv.Problem.from_networkx(G, 0, 3, pos=pos, robots=1, radius=0.1, p=0.1)
    assert by_weight.plan().lengths == [5.0 + 10.0 + 1.0]  # distance where no weight is set
    by_length = ksurv.Problem.from_networkx(G, 0, 3, pos=pos, weight="length", robots=1)
    assert by_length.plan().lengths == [5.0 + 1.0 + 7.0]
    by_distance = ksurv.Problem.from_networkx(G, 0, 3, pos=pos, weight=None, robots=1)
    assert by_distance.plan().lengths == [7.0]
    by_call = ksurv.Problem.from_networkx(
        G, 0, 3, pos=pos, weight=lambda u, v, d: 2.0 if u == 0 or v == 0 else None, robots=1
    )
    assert by_call.plan().lengths == [4.0]
    # A layout's numpy arrays work as positions.
    layout = {n: np.array(xy, dtype=float) for n, xy in pos.items()}
    assert ksurv.Problem.from_networkx(G, 0, 3, pos=layout, robots=1).coords.tolist()[1] == [3, 4]


def test_networkx_weights_choose_the_route(nx):
    G = labelled_diamond(nx)
    G.edges["depot", "north"]["weight"] = 100
    p = ksurv.Problem.from_networkx(G, "depot", "dock", robots=1, radius=0.1, p=0.0)
    assert p.plan(generate="k-shortest", candidates=1).node_paths == [["depot", "south", "dock"]]


def test_networkx_multigraph(nx):
    G = nx.MultiGraph(labelled_diamond(nx))
    G.add_edge("depot", "north", weight=0.5)  # a parallel edge
    p = ksurv.Problem.from_networkx(G, "depot", "dock", robots=2, radius=0.5, p=0.3)
    assert p.node_labels == ["depot", "north", "south", "dock"]
    assert p.plan().survivability == pytest.approx(0.49 * 0.91)


def test_networkx_traps_and_options_as_graph(nx):
    G = labelled_diamond(nx)
    soft = ksurv.Problem.from_networkx(
        G, "depot", "dock", robots=2, k=2, p=0.2, lethality={"profile": "step", "radius": 0.5, "peak": 0.5},
        label="warehouse",
    )
    assert (soft.n, soft.k, soft.label) == (2, 2, "warehouse")
    assert 0 < soft.plan().survivability < 1
    var = ksurv.Problem.from_networkx(G, "depot", "dock", model="variable-disc", radius=0.5, p=0.1)
    assert var.n == 5 and var.k == 1


def test_networkx_problems_pickle_with_their_labels(nx):
    G = labelled_diamond(nx)
    G.edges["depot", "north"]["weight"] = 100
    p = ksurv.Problem.from_networkx(G, "depot", "dock", weight=None, robots=2, radius=0.5, p=0.3)
    plan = p.plan()
    G.add_node("later", pos=(9, 9))  # the pickle holds a copy of G as it was
    q = pickle.loads(pickle.dumps(p))
    assert q.node_labels == p.node_labels
    assert q.plan().survivability == plan.survivability  # weight=None kept: 100 is not used
    back = pickle.loads(pickle.dumps(plan))
    assert back.node_paths == plan.node_paths
    assert copy.deepcopy(plan).node_paths == plan.node_paths
    assert pickle.loads(pickle.dumps(plan.evaluate())).node_paths == plan.node_paths


@pytest.mark.parametrize(
    "change, kwargs, message",
    [
        (lambda G: G.remove_node("north") or G.add_node("north"), {},
         "<code>: G.nodes['north']: has no 'pos' attribute: give each node its (x, y) there, or pass pos= a dict {node: (x, y)}"),
        (lambda G: None, dict(pos={"depot": (0, 0)}), "<code>: pos['north']: is missing: pos must give every node's (x, y)"),
        (lambda G: G.nodes["north"].update(pos="far"), {}, "<code>: pos['north']: 'far' is not a point (x, y)"),
        (lambda G: G.nodes["north"].update(pos=(1, 2, 3)), {}, "<code>: pos['north']: (1, 2, 3) is not a point (x, y)"),
        (lambda G: G.edges["depot", "north"].update(weight=-1), {}, "<code>: G.edges['depot', 'north']['weight']: length -1 must be a finite non-negative number"),
        (lambda G: G.edges["depot", "north"].update(weight="x"), {}, "<code>: G.edges['depot', 'north']['weight']: 'x' is not a number"),
        (lambda G: None, dict(start="nowhere"), "<code>: robots[0].start: 'nowhere' is not a node of G"),
        (lambda G: None, dict(goal=["unhashable"]), "<code>: robots[0].goal: ['unhashable'] is not a node of G (nodes are hashable)"),
        (lambda G: G.remove_edges_from([("north", "dock"), ("south", "dock")]), {},
         None),  # unreachable goal: the library's message
    ],
)
def test_networkx_bad_graphs(nx, change, kwargs, message):
    G = labelled_diamond(nx)
    change(G)
    args = dict(start="depot", goal="dock")
    args.update(kwargs)
    with pytest.raises(ValueError) as e:
        ksurv.Problem.from_networkx(G, args.pop("start"), args.pop("goal"), **args)
    if message is not None:
        assert str(e.value) == message
    else:
        assert str(e.value).startswith("<code>: ")


def test_networkx_directed_graphs_are_refused(nx):
    G = nx.DiGraph(labelled_diamond(nx))
    with pytest.raises(ValueError) as e:
        ksurv.Problem.from_networkx(G, "depot", "dock")
    assert str(e.value) == (
        "<code>: G: is a directed graph; ksurv's maps are undirected (pass G.to_undirected())"
    )
    assert ksurv.Problem.from_networkx(G.to_undirected(), "depot", "dock").num_edges == 4


# -- rustworkx -------------------------------------------------------------------------------


@pytest.fixture
def rx():
    return pytest.importorskip("rustworkx")


def rx_diamond(rx, holes=False):
    G = rx.PyGraph()
    first = G.add_node({"pos": (5, 5)}) if holes else None
    ids = G.add_nodes_from([{"pos": (0, 0)}, {"pos": (1, 1)}, {"pos": (1, -1)}, {"pos": (2, 0)}])
    if holes:  # node indices with a gap: the labels are the indices, not 0..V-1
        G.remove_node(first)
    G.add_edges_from([(ids[u], ids[v], {}) for u, v in diamond_edges()])
    return G, list(ids)


def test_rustworkx_node_indices_are_the_labels(rx):
    G, ids = rx_diamond(rx, holes=True)
    assert ids == [1, 2, 3, 4]
    p = ksurv.Problem.from_rustworkx(G, ids[0], ids[3], robots=2, radius=0.5, p=0.3)
    assert p.node_labels == ids
    plan = p.plan()
    assert plan.survivability == pytest.approx(0.49 * 0.91)
    assert sorted(plan.node_paths) == [[1, 2, 4], [1, 3, 4]]
    assert pickle.loads(pickle.dumps(plan)).node_paths == plan.node_paths


def test_rustworkx_pos_and_weight_forms(rx):
    G = rx.PyGraph()
    G.add_nodes_from(["a", "b", "c"])  # payloads that are not dicts
    G.add_edges_from([(0, 1, 4.0), (1, 2, {"weight": 2.0})])
    pos = {0: (0, 0), 1: (1, 0), 2: (2, 0)}
    p = ksurv.Problem.from_rustworkx(G, 0, 2, pos=pos, robots=1)
    assert p.plan().lengths == [1.0 + 2.0]  # a non-dict payload: the distance
    by_call = ksurv.Problem.from_rustworkx(
        G, 0, 2, pos=lambda payload: (ord(payload) - ord("a"), 0),
        weight=lambda w: w if isinstance(w, float) else None, robots=1,
    )
    assert by_call.plan().lengths == [4.0 + 1.0]
    layout = rx.spring_layout(G, seed=1)
    assert ksurv.Problem.from_rustworkx(G, 0, 2, pos=layout, weight=None, robots=1).num_vertices == 3


def test_rustworkx_bad_graphs(rx):
    G, ids = rx_diamond(rx)
    with pytest.raises(ValueError, match=r"^<code>: robots\[0\].goal: 9 is not a node of G$"):
        ksurv.Problem.from_rustworkx(G, 0, 9)
    G[1] = {"place": (1, 1)}
    with pytest.raises(ValueError, match=r"^<code>: G\[1\]: has no 'pos' key"):
        ksurv.Problem.from_rustworkx(G, 0, 3)
    D = rx.PyDiGraph()
    D.add_nodes_from([{"pos": (0, 0)}, {"pos": (1, 0)}])
    with pytest.raises(ValueError, match=r"directed graph"):
        ksurv.Problem.from_rustworkx(D, 0, 1)
    nx = pytest.importorskip("networkx")
    with pytest.raises(TypeError, match=r"^G must be a rustworkx graph .*, got networkx\.classes\.graph\.Graph$"):
        ksurv.Problem.from_rustworkx(nx.Graph(), 0, 1)
    with pytest.raises(TypeError, match=r"^G must be a networkx graph .*, got rustworkx\.PyGraph$"):
        ksurv.Problem.from_networkx(G, 0, 1)


def test_pos_and_weight_of_another_kind_are_type_errors(nx):
    G = labelled_diamond(nx)
    with pytest.raises(TypeError, match=r"^pos must be the name of the node attribute holding \(x, y\) or a mapping \{node: \(x, y\)\}, got int$"):
        ksurv.Problem.from_networkx(G, "depot", "dock", pos=5)
    with pytest.raises(TypeError, match=r"^pos must be .*, got function$"):
        ksurv.Problem.from_networkx(G, "depot", "dock", pos=lambda node: (0, 0))
    with pytest.raises(TypeError, match=r"^weight must be the name of the edge attribute holding the length, a callable or None, got float$"):
        ksurv.Problem.from_networkx(G, "depot", "dock", weight=2.0)


def test_rustworkx_pos_of_another_kind_is_a_type_error(rx):
    G, ids = rx_diamond(rx)
    with pytest.raises(TypeError, match=r"^pos must be the key of \(x, y\) in the node payloads, a mapping \{index: \(x, y\)\} or a callable, got int$"):
        ksurv.Problem.from_rustworkx(G, 0, 3, pos=5)
    with pytest.raises(TypeError, match=r"^weight must be .*, got int$"):
        ksurv.Problem.from_rustworkx(G, 0, 3, weight=1)
