"""Building problems: problem files, numpy grids, explicit graphs, and their bad inputs."""

import json

import numpy as np
import pytest

import ksurv
from conftest import DEMO, walled_grid


def test_from_file(demo):
    assert (demo.n, demo.k) == (5, 1)
    assert demo.grid_size == (50, 50)
    assert demo.label == str(DEMO)
    assert demo.robots[0] == demo.robots[4]
    assert "50x50 grid" in repr(demo)


def test_from_file_takes_path_objects_and_k():
    p = ksurv.Problem.from_file(DEMO, k=3)
    assert p.k == 3


def test_grid_is_indexed_y_x():
    occ = np.zeros((3, 5), dtype=bool)  # 3 rows (y), 5 columns (x)
    occ[2, 1] = True  # the cell x = 1, y = 2
    p = ksurv.Problem.grid(occ, start=(0, 0), goal=(4, 2), robots=2, k=1, radius=1, p=0.1)
    assert p.grid_size == (5, 3)
    assert p.num_vertices == 14
    assert (p.n, p.k) == (2, 1)
    with pytest.raises(ValueError) as e:
        ksurv.Problem.grid(occ, start=(1, 2), goal=(4, 2))
    assert str(e.value) == "<code>: robots[0].start: cell [1, 2] is blocked, not a free vertex"


def test_grid_defaults_are_the_cli_map_defaults():
    p = ksurv.Problem.grid(np.zeros((4, 4), dtype=bool), (0, 0), (3, 3))
    assert (p.n, p.k) == (5, 1)


def test_grid_neighborhood_and_numpy_scalars():
    occ = np.zeros((4, 4), dtype=bool)
    p4 = ksurv.Problem.grid(occ, start=(0, 0), goal=(3, 3), neighborhood=4)
    p8 = ksurv.Problem.grid(
        occ, start=(np.int64(0), np.int32(0)), goal=(3, 3), robots=np.uint8(2), neighborhood=8
    )
    assert (p4.num_edges, p8.num_edges) == (24, 42)
    assert p8.n == 2


def test_grid_takes_lists_and_fortran_arrays():
    occ = walled_grid()
    a = ksurv.Problem.grid(occ, (0, 4), (11, 4))
    b = ksurv.Problem.grid(np.asfortranarray(occ), (0, 4), (11, 4))
    c = ksurv.Problem.grid(occ.tolist(), (0, 4), (11, 4))
    assert a.plan(candidates=10).vertices == b.plan(candidates=10).vertices
    assert a.plan(candidates=10).vertices == c.plan(candidates=10).vertices


def test_grid_variable_disc():
    p = ksurv.Problem.grid(walled_grid(), (0, 4), (11, 4), robots=2, model="variable-disc")
    assert p.plan(candidates=5).survivability > 0


def test_graph():
    # Two routes from 0 to 3, through 1 (short) and 2 (long, given lengths).
    vertices = np.array([[0, 0], [1, 1], [1, -1], [2, 0]], dtype=float)
    edges = [(0, 1), (1, 3), (0, 2, 5.0), (2, 3, 5.0)]
    p = ksurv.Problem.graph(vertices, edges, start=0, goal=3, robots=2, k=1, radius=0.5, p=0.3)
    assert (p.num_vertices, p.num_edges, p.grid_size) == (4, 4, None)
    assert p.robots == [(0, 3), (0, 3)]
    # Points snap to their nearest vertex.
    q = ksurv.Problem.graph(vertices, np.array([[0, 1], [1, 3], [0, 2], [2, 3]]), (0.1, 0.0), (1.9, 0.1))
    assert q.robots[0] == (0, 3)


def test_missing_file_is_file_not_found_with_the_cli_message(tmp_path, cli):
    missing = tmp_path / "nope.json"
    with pytest.raises(FileNotFoundError) as e:
        ksurv.Problem.from_file(str(missing))
    code, _, err = cli("plan", missing)
    assert code == 2
    assert err.strip() == "error: " + str(e.value)


BAD_PROBLEMS = [
    {"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 1.5},
     "robots": {"count": 2, "start": [0, 0], "goal": [2, 1]}, "k": 1},
    {"map": {"grid": ["...", "..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
     "robots": {"count": 2, "start": [0, 0], "goal": [2, 1]}, "k": 3},
    {"map": {"grid": [".@.", ".@."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
     "robots": {"count": 1, "start": [0, 0], "goal": [2, 1]}, "k": 1},
    {"map": {"grid": ["...", "..."], "neighborhood": 6}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
     "robots": {"count": 1, "start": [0, 0], "goal": [2, 1]}, "k": 1},
    {"map": {"movingai": "missing.map"}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
     "robots": {"count": 1, "start": [0, 0], "goal": [2, 1]}, "k": 1},
    {"map": {"grid": ["..."]}, "traps": {"model": "disc", "radius": 1, "p": 0.1},
     "robots": {"count": 1, "start": [0, 0], "goal": [2, 0]}, "k": 1, "extra": 1},
]


@pytest.mark.parametrize("case", range(len(BAD_PROBLEMS)))
def test_bad_problem_files_raise_the_cli_message(tmp_path, cli, case):
    path = tmp_path / f"bad{case}.json"
    path.write_text(json.dumps(BAD_PROBLEMS[case]))
    with pytest.raises((ValueError, FileNotFoundError)) as e:
        ksurv.Problem.from_file(str(path))
    code, out, err = cli("plan", path)
    assert (code, out) == (2, "")
    assert err.strip() == "error: " + str(e.value)
    assert ":" in str(e.value)


def test_malformed_json_raises_value_error(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"map": ')
    with pytest.raises(ValueError, match=r"broken\.json: line 1 column \d+"):
        ksurv.Problem.from_file(path)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(occupancy=np.zeros((3, 3), dtype=float)), "<code>: occupancy: must be a 2-D numpy array of bools or integers (True or non-zero = blocked, indexed [y, x]), got a float64 array of shape (3, 3); for floats give threshold= (cells above it are blocked)"),
        (dict(occupancy=np.zeros(9, dtype=bool)), "<code>: occupancy: must be a 2-D numpy array of bools or integers (True or non-zero = blocked, indexed [y, x]), got a bool array of shape (9,)"),
        (dict(occupancy=np.zeros((0, 3), dtype=bool)), "<code>: occupancy: the grid is empty"),
        (dict(neighborhood=6), "<code>: map.neighborhood: 6 must be 4 or 8"),
        (dict(k=0), "<code>: k: k = 0 is outside 1..5 (n = 5)"),
        (dict(k=-1), "<code>: k: -1 is not a non-negative integer"),
        (dict(robots=0), "<code>: robots: there must be at least one robot"),
        (dict(robots=2.5), "<code>: robots: 2.5 is not a non-negative integer"),
        (dict(p=1.5), "<code>: traps.p: probability 1.5 is outside [0, 1]"),
        (dict(radius=float("nan")), "<code>: traps.radius: radius NaN must be a finite non-negative number"),
        (dict(radius="big"), "<code>: traps.radius: 'big' is not a number"),
        (dict(model="square"), "<code>: traps.model: unknown model `square` (expected one of: disc, variable-disc)"),
        (dict(start=(9, 0)), "<code>: robots[0].start: cell [9, 0] is outside the 3x3 grid"),
        (dict(start="a"), "<code>: robots[0].start: 'a' is neither a vertex id nor a pair (x, y)"),
        (dict(start=(0, 0, 0)), "<code>: robots[0].start: (0, 0, 0) is neither a vertex id nor a pair (x, y)"),
        (dict(goal=(1, 1), label="room.png"), "room.png: robots[0].goal: cell [1, 1] is blocked, not a free vertex"),
    ],
)
def test_bad_grids_raise_value_error(kwargs, message):
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 1] = True
    args = dict(occupancy=occ, start=(0, 0), goal=(2, 2))
    args.update(kwargs)
    with pytest.raises(ValueError) as e:
        ksurv.Problem.grid(**args)
    assert str(e.value) == message


def test_unreachable_goal():
    occ = np.zeros((3, 3), dtype=bool)
    occ[:, 1] = True
    with pytest.raises(ValueError, match="unreachable"):
        ksurv.Problem.grid(occ, (0, 0), (2, 0))


@pytest.mark.parametrize(
    "vertices, edges, message",
    [
        ([[0, 0], [1, 0]], [(0, 2)], "<code>: map.graph.edges[0]: vertex id 2 is out of range (the graph has 2 vertices)"),
        ([[0, 0], [1, 0]], [(0, -1)], "<code>: map.graph.edges[0]: vertex -1 is not a non-negative integer id"),
        ([[0, 0], [1, 0]], [(0, 1, -2.0)], "<code>: map.graph.edges[0]: length -2 must be a finite non-negative number"),
        ([0, 1], [(0, 1)], "<code>: map.graph.vertices: must be an (N, 2) array of coordinates, got a int64 array of shape (2,)"),
        ([[0, 0], [1, 0]], [(0, 1, 2, 3)], "<code>: map.graph.edges: must be an (M, 2) array of vertex ids, or (M, 3) with lengths, got a int64 array of shape (1, 4)"),
        ([[0, 0], [1, 0]], [(0, 1), (1,)], "<code>: map.graph.edges[1]: (1,) is not (u, v) or (u, v, length)"),
        ([[0, 0], [1, 0]], [(0, 1), ("a", 1, 2)], "<code>: map.graph.edges[1]: ('a', 1, 2) is not (u, v) or (u, v, length)"),
    ],
)
def test_bad_graphs_raise_value_error(vertices, edges, message):
    with pytest.raises(ValueError) as e:
        ksurv.Problem.graph(vertices, edges, start=0, goal=1)
    assert str(e.value) == message


def test_path_names_vertices():
    occ = np.zeros((2, 3), dtype=bool)
    occ[1, 1] = True
    p = ksurv.Problem.grid(occ, (0, 1), (2, 1), robots=1, radius=1, p=0.1)
    assert p.path([(0, 1), (0, 0), (1, 0), (2, 0), (2, 1)]) == [3, 0, 1, 2, 4]
    assert p.path(np.array([[0, 1], [0, 0]])) == [3, 0]
    assert p.path([3, 0, 1]) == [3, 0, 1]
    with pytest.raises(ValueError) as e:
        p.path([(1, 1)])
    assert str(e.value) == "<path>: path[0]: cell [1, 1] is blocked, not a free vertex"


def test_inputs_a_python_user_has():
    occ = np.zeros((12, 3), dtype=bool)
    occ[5, 1] = True
    want = ksurv.Problem.grid(occ, start=(0, 0), goal=(2, 11), robots=2, radius=1, p=0.1)
    # A numpy pair names a cell (numpy arrays have __index__ too; it once read as an integer).
    got = ksurv.Problem.grid(occ, start=np.array([0, 0]), goal=np.array([2, 11]), robots=2,
                             radius=1, p=0.1)

    def plan_of(problem):
        plan = problem.plan(candidates=5)
        return [p.tolist() for p in plan.paths], plan.distribution

    assert plan_of(got) == plan_of(want)
    # uint8 images and 0/1 integer masks: non-zero is blocked (256 too, not wrapped to 0).
    for image in (occ.astype(np.uint8) * 255, occ.astype(int), occ.astype(np.int64) * 256):
        same = ksurv.Problem.grid(image, start=(0, 0), goal=(2, 11), robots=2, radius=1, p=0.1)
        assert plan_of(same) == plan_of(want)
    # Float cells: integral ones are cells, others are refused rather than snapped.
    path = want.path(np.array([[0, 0], [0, 1]]))
    assert want.path(np.array([[0.0, 0.0], [0.0, 1.0]])) == path
    with pytest.raises(ValueError) as e:
        want.path(np.array([[0, 0], [0, 1]]) + 0.5)
    assert str(e.value) == "<path>: path[0]: [0.5, 0.5] is not a cell: grid paths are integer cells (x, y)"
    # A huge uint64 id is a ValueError, not an OverflowError.
    with pytest.raises(ValueError) as e:
        want.path(np.array([2**63 + 5], dtype=np.uint64))
    assert "path[0]" in str(e.value)


def test_from_file_k_out_of_range():
    with pytest.raises(ValueError) as e:
        ksurv.Problem.from_file(DEMO, k=6)
    assert str(e.value) == "<options>: k: k = 6 is outside 1..5"
