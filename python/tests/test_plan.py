"""Planning: the Plan's figures and paths, equality with `ksurv plan`, pictures, options,
bad options, and the GIL."""

import json
import threading
import time

import numpy as np
import pytest

import ksurv
from conftest import DEMO, grid_problem_json, walled_grid, without_timings


def test_plan_figures_and_paths(small):
    plan = small.plan()
    assert isinstance(plan.survivability, float)
    assert 0 < plan.survivability <= 1
    assert len(plan.distribution) == small.n + 1
    assert sum(plan.distribution) == pytest.approx(1, abs=1e-12)
    assert plan.survivability == pytest.approx(sum(plan.distribution[small.k:]), abs=1e-15)
    assert (plan.k, plan.n, plan.optimal, plan.upper_bound) == (2, 3, False, None)
    assert plan.exact and plan.evaluator == "subset-transform"
    assert len(plan.paths) == 3 and len(plan.vertices) == 3
    for path, ids, length in zip(plan.paths, plan.vertices, plan.lengths):
        assert isinstance(path, np.ndarray)
        assert path.dtype == np.int64 and path.shape == (len(ids), 2)
        assert tuple(path[0]) == (0, 4) and tuple(path[-1]) == (11, 4)
        steps = np.abs(np.diff(path, axis=0)).sum(axis=1)
        assert (steps == 1).all()  # 4-neighbourhood moves
        assert not walled_grid()[path[:, 1], path[:, 0]].any()  # free cells, [y, x]
        assert length == len(ids) - 1
    assert small.path(plan.paths[0]) == plan.vertices[0]
    assert [len(c) for c in plan.coords] == [len(v) for v in plan.vertices]
    assert len(plan.survival) == 3 and all(0 < s <= 1 for s in plan.survival)
    assert [ph["name"] for ph in plan.phases][:1] == ["generation"]
    assert not plan.stopped_early
    assert "survivability" in repr(plan)


def test_plan_to_json_is_the_report(small):
    plan = small.plan(seed=3)
    report = json.loads(plan.to_json())
    assert plan.to_json().endswith("}\n")
    assert report["survivability"] == plan.survivability
    assert report["distribution"] == plan.distribution
    assert [p["vertices"] for p in report["paths"]] == plan.vertices
    assert report["method"]["seed"] == 3 and report["method"]["name"] == "heuristic"


def test_same_seed_same_plan(small):
    a, b = small.plan(seed=7), small.plan(seed=7)
    assert a.vertices == b.vertices and a.distribution == b.distribution
    assert without_timings(a.to_json()) == without_timings(b.to_json())


def test_plan_on_a_graph_gives_coordinates():
    vertices = [[0, 0], [1, 1], [1, -1], [2, 0]]
    edges = [(0, 1), (1, 3), (0, 2), (2, 3)]
    p = ksurv.Problem.graph(vertices, edges, start=0, goal=3, robots=2, k=1, radius=0.5, p=0.3)
    plan = p.plan()
    assert plan.paths[0].dtype == np.float64
    assert plan.paths[0].tolist()[0] == [0.0, 0.0]
    # Traps of radius 0.5 sit on single vertices: both robots pass the start and the goal
    # (0.7 each), and one takes each route: 0.7^2 (1 - 0.3^2).
    assert plan.survivability == pytest.approx(0.49 * 0.91)
    assert sorted(v[1] for v in plan.vertices) == [1, 2]


CLI_CASES = [
    # (k, seed, Python options, CLI flags)
    (1, 1, {}, []),
    (2, 1, {}, []),
    (1, 5, {}, []),
    (2, 2, dict(generate="random-tree", select="survivability"), ["--generate", "random-tree", "--select", "survivability"]),
    (1, 3, dict(generate="k-shortest", improve="paper", candidates=30), ["--generate", "k-shortest", "--improve", "paper", "--candidates", "30"]),
    (3, 4, dict(select="remote-edge", local_maxima=2, candidates=40, penalty_factor=1.5, window=10, max_routes=3),
     ["--select", "remote-edge", "--local-maxima", "2", "--candidates", "40", "--penalty-factor", "1.5", "--window", "10", "--max-routes", "3"]),
]


@pytest.mark.parametrize("k, seed, options, flags", CLI_CASES)
def test_plan_equals_the_cli_bit_for_bit(cli, demo, k, seed, options, flags):
    plan = demo.plan(k=k, seed=seed, **options)
    code, out, err = cli("plan", DEMO, "-k", k, "--seed", seed, *flags)
    assert code == 0, err
    theirs = json.loads(out)
    assert plan.vertices == [p["vertices"] for p in theirs["paths"]]
    assert plan.survivability == theirs["survivability"]  # exact float equality
    assert plan.distribution == theirs["distribution"]
    assert [p.tolist() for p in plan.paths] == [p["coords"] for p in theirs["paths"]]
    assert without_timings(plan.to_json()) == without_timings(theirs)


def test_numpy_grid_plan_equals_the_cli(cli, tmp_path):
    rng = np.random.default_rng(4)
    occ = rng.random((16, 24)) < 0.2
    occ[0, 0] = occ[15, 23] = False
    occ[0, :] = False  # keep the goal reachable
    occ[:, 23] = False
    args = dict(start=(0, 0), goal=(23, 15), robots=4, k=2, radius=2.0, p=0.03, neighborhood=8)
    problem = ksurv.Problem.grid(occ, **args)
    path = tmp_path / "grid.json"
    path.write_text(json.dumps(grid_problem_json(occ, **args)))
    for seed in (1, 9):
        plan = problem.plan(seed=seed)
        code, out, err = cli("plan", path, "--seed", seed)
        assert code == 0, err
        assert without_timings(plan.to_json()) == without_timings(out)
        assert plan.survivability == json.loads(out)["survivability"]


def test_exact_method_equals_the_cli(cli, tmp_path):
    occ = np.zeros((3, 6), dtype=bool)
    occ[1, 1:5] = True
    args = dict(start=(0, 1), goal=(5, 1), robots=3, k=2, radius=1.5, p=0.05)
    problem = ksurv.Problem.grid(occ, **args)
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(grid_problem_json(occ, **args)))
    plan = problem.plan(method="exact", candidates=20)
    assert plan.optimal and plan.upper_bound == plan.survivability
    assert json.loads(plan.to_json())["method"]["name"] == "exact"
    code, out, err = cli("plan", path, "--method", "exact", "--candidates", 20)
    assert code == 0, err
    assert without_timings(plan.to_json()) == without_timings(out)
    # Cut short by a node limit: a certified gap, still the CLI's figures.
    cut = problem.plan(method="exact", candidates=20, node_limit=3)
    assert not cut.optimal and cut.upper_bound >= cut.survivability
    code, out, err = cli("plan", path, "--method", "exact", "--candidates", 20, "--node-limit", 3)
    assert code == 0, err
    assert without_timings(cut.to_json()) == without_timings(out)
    # Under a time limit both give the incumbent heuristic a tenth of it (one code path in the
    # library), and both prove the same optimum.
    timed = problem.plan(method="exact", candidates=20, time_limit=2)
    code, out, err = cli("plan", path, "--method", "exact", "--candidates", 20, "--time-limit", 2)
    assert code == 0, err
    theirs = json.loads(out)
    for report in (json.loads(timed.to_json()), theirs):
        heuristic = next(p for p in report["phases"] if p["name"] == "heuristic")
        assert 150 <= heuristic["ms"] <= 1000, report["phases"]
        assert report["optimal"] and report["method"]["stopped_early"] is False
    assert timed.survivability == theirs["survivability"] == plan.survivability


def test_pictures_equal_the_cli(cli, tmp_path, demo):
    plan = demo.plan(k=2)
    plan.render_svg(tmp_path / "py.svg")
    plan.render_png(str(tmp_path / "py.png"))
    code, _, err = cli("plan", DEMO, "-k", 2, "--svg", tmp_path / "cli.svg", "--png", tmp_path / "cli.png")
    assert code == 0, err
    assert (tmp_path / "py.svg").read_bytes() == (tmp_path / "cli.svg").read_bytes()
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    assert (tmp_path / "py.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert plan.svg() == (tmp_path / "py.svg").read_text()
    assert plan.svg(traps_seed=2) != plan.svg()


def test_picture_into_a_missing_folder_is_an_os_error(small, tmp_path):
    with pytest.raises(FileNotFoundError):
        small.plan(candidates=5).render_png(tmp_path / "no" / "such" / "dir.png")


def test_time_limit(demo):
    plan = demo.plan(time_limit=30)
    assert not plan.stopped_early
    assert json.loads(plan.to_json())["method"]["time_limit"] == 30


@pytest.mark.parametrize(
    "options, message",
    [
        (dict(candidates=0), "<options>: candidates: must be at least 1"),
        (dict(local_maxima=0), "<options>: local_maxima: must be at least 1"),
        (dict(max_routes=25), "<options>: max_routes: 25 is outside 1..=24"),
        (dict(penalty_factor=1.0), "<options>: generate.factor: 1 must be a number greater than 1"),
        (dict(candidates=-3), "<options>: candidates: -3 is not a non-negative integer"),
        (dict(seed=-1), "<options>: seed: -1 is not a non-negative integer"),
        (dict(seed=1.5), "<options>: seed: 1.5 is not a non-negative integer"),
        (dict(k=0), "<options>: k: k = 0 is outside 1..3"),
        (dict(k=4), "<options>: k: k = 4 is outside 1..3"),
        (dict(generate="dfs"), "<options>: generate: unknown generator `dfs` (expected one of: random-tree, penalty, k-shortest)"),
        (dict(select="best"), "<options>: select: unknown selector `best` (expected one of: random, first-n, remote-clique, remote-edge, remote-pseudoforest, survivability)"),
        (dict(improve="more"), "<options>: improve: unknown local search `more` (expected one of: joint, paper)"),
        (dict(method="magic"), "<options>: method: unknown method `magic` (expected one of: heuristic, exact)"),
        (dict(time_limit=0), "<options>: time_limit: 0 must be a positive number of seconds"),
        (dict(time_limit=float("inf")), "<options>: time_limit: inf must be a positive number of seconds"),
        (dict(time_limit=2e9), "<options>: time_limit: 2000000000 is over the limit of 1e9 seconds"),
        (dict(time_limit=1e-300), "<options>: time_limit: 1e-300 is below the clock's resolution of 1e-9 seconds"),
    ],
)
def test_bad_options_raise_value_error(small, options, message):
    with pytest.raises(ValueError) as e:
        small.plan(**options)
    assert str(e.value) == message


def test_limits_raise_value_error_as_the_cli_names_them(cli):
    occ = np.zeros((3, 6), dtype=bool)
    problem = ksurv.Problem.grid(occ, (0, 0), (5, 2), robots=13, k=1, radius=1, p=0.1, label="big.json")
    with pytest.raises(ValueError) as e:
        problem.plan(method="exact")
    assert str(e.value) == (
        "big.json: robots: the exact search supports at most 12 robots, got n = 13; use the heuristic planner"
    )


def test_planning_releases_the_gil(demo):
    """While one thread plans, another keeps running Python code."""
    window = {}

    def work():
        window["start"] = time.perf_counter()
        demo.plan(candidates=300)
        window["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    during = [t for t in ticks if window["start"] < t < window["end"]]
    assert window["end"] - window["start"] > 0.01
    # Holding the GIL for the whole plan would leave this thread no tick inside it.
    assert len(during) > 100, (len(during), window)


def test_two_threads_plan_in_parallel_with_the_same_figures(demo):
    serial = [demo.plan(seed=s).vertices for s in (1, 2)]
    results = {}

    def work(seed):
        results[seed] = demo.plan(seed=seed).vertices

    threads = [threading.Thread(target=work, args=(s,)) for s in (1, 2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [results[1], results[2]] == serial


def test_a_string_option_of_another_type_is_a_type_error(small):
    with pytest.raises(TypeError):
        small.plan(generate=3)


def test_png_bytes_and_the_notebook_picture(demo):
    plan = demo.plan(candidates=10)
    png = plan.render_png()
    assert isinstance(png, bytes) and png[:8] == b"\x89PNG\r\n\x1a\n"
    assert plan._repr_svg_() == plan.svg()


def test_ctrl_c_interrupts_a_long_plan(demo):
    # Ctrl-C is a SIGINT; interrupt_main simulates one arriving 1 s into a plan that would run
    # for 30 s (the anytime heuristic, and the complete search with its incumbent). It must be
    # raised within 0.5 s of arriving. (Candidate generation checks between (start, goal) pairs
    # only: a pool of thousands of candidates on a big grid delays it by that pair's time.)
    import _thread
    import threading
    import time

    for options in (dict(time_limit=30), dict(method="exact", time_limit=30)):
        timer = threading.Timer(1.0, _thread.interrupt_main)
        start = time.monotonic()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            demo.plan(**options)
        elapsed = time.monotonic() - start
        timer.join()
        assert elapsed < 1.5, f"{options}: raised {elapsed - 1.0:.2f} s after the interrupt"
    # The package still works afterwards.
    assert demo.plan(candidates=5).survivability > 0.0


def test_values_compare_and_convert(demo):
    a, b = demo.plan(candidates=10), demo.plan(candidates=10)
    assert a == b and a != demo.plan(candidates=10, seed=2)
    assert a != "a plan"
    with pytest.raises(TypeError):
        hash(a)
    d = a.to_dict()
    assert d["survivability"] == a.survivability and d["k"] == 1
    ev = a.evaluate()
    assert ev == a.evaluate() and ev.to_dict()["distribution"] == ev.distribution
    # The map's vertices, coordinates and occupancy.
    width, height = demo.grid_size
    assert demo.vertices.shape == (demo.num_vertices, 2) and demo.vertices.dtype == np.int64
    assert demo.coords.shape == (demo.num_vertices, 2) and demo.coords.dtype == np.float64
    occ = demo.occupancy
    assert occ.shape == (height, width) and occ.dtype == bool
    assert not occ[tuple(demo.vertices[:, ::-1].T)].any()  # every vertex is a free cell
    assert occ.sum() == width * height - demo.num_vertices
    assert a.paths[0].tolist() == demo.vertices[a.vertices[0]].tolist()
