"""Values, not handles: problems, plans and evaluations pickle, copy and travel to other
processes, and come back with the same figures, bit for bit."""

import copy
import json
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import ksurv

from conftest import DEMO


def without_timings(text):
    report = json.loads(text)
    for phase in report.get("phases", []):
        phase["ms"] = 0
    return report


def problems():
    occ = np.zeros((6, 9), dtype=bool)
    occ[2, 2:7] = True
    grid = ksurv.Problem.grid(occ, start=(0, 0), goal=(8, 5), robots=3, k=2, p=0.05,
                              lethality={"profile": "linear", "radius": 2})
    graph = ksurv.Problem.graph([[0, 0], [1, 1], [1, -1], [2, 0]], [[0, 1], [1, 3], [0, 2], [2, 3]],
                                start=0, goal=3, robots=2, radius=0.5, p=0.3)
    return [ksurv.Problem.from_file(DEMO, k=2), grid, graph]


@pytest.mark.parametrize("problem", problems(), ids=["file", "grid", "graph"])
def test_round_trips(problem):
    plan = problem.plan(candidates=10)
    for clone in (pickle.loads(pickle.dumps(problem)), copy.deepcopy(problem), copy.copy(problem)):
        assert repr(clone) == repr(problem)
        again = clone.plan(candidates=10)
        assert without_timings(again.to_json()) == without_timings(plan.to_json())
    back = pickle.loads(pickle.dumps(plan))
    assert back.to_json() == plan.to_json()
    assert [p.tolist() for p in back.paths] == [p.tolist() for p in plan.paths]
    assert back.evaluate().to_json() == plan.evaluate().to_json()  # evaluates the same
    ev = plan.evaluate(method="monte-carlo", samples=2000, seed=4)
    ev_back = pickle.loads(pickle.dumps(ev))
    assert ev_back.to_json() == ev.to_json() and ev_back.survivability == ev.survivability


def test_a_changed_array_or_dict_changes_no_pickle():
    occ = np.zeros((3, 4), dtype=bool)
    lethality = {"profile": "linear", "radius": 2}
    problem = ksurv.Problem.grid(occ, start=(0, 0), goal=(3, 2), robots=1, lethality=lethality)
    want = problem.plan(candidates=3).to_json()
    occ[1, :] = True  # would wall the goal off
    lethality["radius"] = 0  # would be refused
    back = pickle.loads(pickle.dumps(problem))
    assert without_timings(back.plan(candidates=3).to_json()) == without_timings(want)


def plan_with(args):
    problem, seed = args
    return problem.plan(candidates=10, seed=seed).to_json()


def test_a_process_pool_sweep_equals_the_loop():
    problem = ksurv.Problem.from_file(DEMO)
    seeds = [1, 2, 3, 4]
    loop = [without_timings(problem.plan(candidates=10, seed=s).to_json()) for s in seeds]
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = [without_timings(t) for t in pool.map(plan_with, [(problem, s) for s in seeds])]
    assert pooled == loop


@pytest.mark.parametrize("problem", problems(), ids=["file", "grid", "graph"])
def test_unpickled_values_equal_their_originals(problem):
    back = pickle.loads(pickle.dumps(problem))
    assert back == problem and hash(back) == hash(problem)
    assert copy.deepcopy(problem) is problem and copy.copy(problem) is problem
    plan = problem.plan(candidates=10)
    assert pickle.loads(pickle.dumps(plan)) == plan
    assert copy.deepcopy(plan) == plan
    ev = plan.evaluate()
    assert pickle.loads(pickle.dumps(ev)) == ev
    # A plan of the unpickled problem equals the original's plan.
    assert back.plan(candidates=10) == plan
    assert pickle.loads(pickle.dumps(plan)).problem == problem


def test_problems_compare_by_value():
    occ = np.zeros((4, 6), dtype=bool)
    occ[1:3, 3] = True
    make = lambda **kw: ksurv.Problem.grid(occ, (0, 0), (5, 3), **{"robots": 2, "p": 0.1, **kw})
    a = make()
    # The same instance built again (other arrays, another label, numpy scalars): equal.
    assert a == make(label="another") == ksurv.Problem.grid(
        occ.astype(np.uint8), np.array([0, 0]), (np.int64(5), 3), robots=np.int64(2), p=0.1)
    assert len({a, make(), make(label="x")}) == 1
    # Anything that changes the instance: not equal.
    for other in (make(p=0.2), make(k=2), make(robots=3), make(radius=4), make(neighborhood=8),
                  make(model="variable-disc"), make(lethality={"profile": "linear", "radius": 2}),
                  ksurv.Problem.grid(occ, (0, 0), (5, 0), robots=2, p=0.1),
                  ksurv.Problem.grid(np.zeros((4, 6), bool), (0, 0), (5, 3), robots=2, p=0.1)):
        assert a != other
    assert a != "a problem" and a != None  # noqa: E711
    # From a file and from code: the same map, traps, robots and k.
    demo = ksurv.Problem.from_file(DEMO)
    assert demo == ksurv.Problem.from_file(DEMO) and demo != ksurv.Problem.from_file(DEMO, k=2)
    # Plans and evaluations of equal problems compare equal.
    assert a.plan() == make(label="again").plan()
    # Graphs: the same vertices and edges, and networkx node labels.
    g = lambda p: ksurv.Problem.graph([[0, 0], [1, 1], [1, -1], [2, 0]],
                                       [[0, 1], [1, 3], [0, 2], [2, 3]], 0, 3, robots=2, radius=0.5, p=p)
    assert g(0.3) == g(0.3) and g(0.3) != g(0.4) and g(0.3) != a


def monte_carlo_with(args):
    plan, seed = args
    return plan.evaluate(method="monte-carlo", samples=20_000, seed=seed).to_json()


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="no fork on this platform")
def test_forked_workers_run_parallel_loops():
    # Monte Carlo runs in parallel (rayon). After the parent has run one, forked workers (the
    # default of multiprocessing on Linux) run theirs too, with the same figures; a child of
    # the parent's thread pool would wait for threads it does not have.
    import multiprocessing

    plan = ksurv.Problem.from_file(DEMO).plan(candidates=10)
    seeds = [1, 2, 3]
    loop = [monte_carlo_with((plan, s)) for s in seeds]
    pool = multiprocessing.get_context("fork").Pool(2)
    try:
        forked = pool.map_async(monte_carlo_with, [(plan, s) for s in seeds]).get(timeout=120)
    finally:
        pool.terminate()
        pool.join()
    assert forked == loop
