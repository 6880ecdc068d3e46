"""Threads: every computation releases the GIL (a thread running Python keeps running while
another plans, evaluates, samples or draws), and a ThreadPoolExecutor gives the serial
figures."""

import concurrent.futures
import json
import sys
import threading
import time
import types

import numpy as np
import pytest

import ksurv

def free_calls(call, repeat=1, margin=0.001):
    """How many of `repeat` calls (run one after another on another thread) this thread ran
    Python during (ticked at least 3 times in the first half of the call, `margin` s after its
    start), and how many lasted long enough to tell.

    A call that holds the GIL lets no bytecode of this thread run until it returns: none of
    them (with a short switch interval the GIL changes hands at the calls' edges only; the
    second half is left out as the worker's end timestamp waits for the GIL after the call).
    One that releases it lets this thread run whenever the OS schedules it: most of them (a
    loaded machine may pause this thread for a whole call now and then)."""
    windows = []

    def work():
        for _ in range(repeat):
            start = time.perf_counter()
            call()
            windows.append((start, time.perf_counter()))

    ticks = []
    old = sys.getswitchinterval()
    sys.setswitchinterval(0.0001)
    try:
        worker = threading.Thread(target=work)
        worker.start()
        while worker.is_alive():
            ticks.append(time.perf_counter())
        worker.join()
    finally:
        sys.setswitchinterval(old)
    ticks = np.array(ticks)
    halves = [(s + margin, (s + e) / 2) for s, e in windows if e - s > 4 * margin]
    inside = [np.searchsorted(ticks, b) - np.searchsorted(ticks, a, side="right") for a, b in halves]
    return sum(n >= 3 for n in inside), len(halves)


def test_free_calls_tells_a_call_that_holds_the_gil():
    # A long sort holds the GIL throughout; sleeping releases it.
    xs = list(np.random.default_rng(1).random(300_000))
    assert free_calls(lambda: sorted(xs), 3) == (0, 3)
    assert free_calls(lambda: time.sleep(0.02), 3) == (3, 3)


@pytest.fixture(scope="module")
def big():
    """A 250 x 250 grid with random obstacles, and a plan on it (pictures of ~10-90 ms)."""
    rng = np.random.default_rng(1)
    occ = rng.random((250, 250)) < 0.2
    occ[:, 0] = occ[0, :] = occ[:, -1] = False
    problem = ksurv.Problem.grid(occ, (0, 0), (249, 249), robots=3, radius=2, p=0.001)
    return problem, problem.plan(candidates=5, local_maxima=1)


@pytest.fixture(scope="module")
def big_file(tmp_path_factory):
    """A problem file with an inline 400 x 400 grid (~20 ms to load)."""
    rows = ["." * 400] * 400
    path = tmp_path_factory.mktemp("big") / "big.json"
    spec = {"map": {"grid": rows}, "traps": {"model": "disc", "radius": 3, "p": 0.001},
            "robots": {"count": 2, "start": [0, 0], "goal": [399, 399]}, "k": 1}
    path.write_text(json.dumps(spec))
    return path


@pytest.fixture(scope="module")
def demo_plan(demo):
    return demo.plan()


@pytest.fixture(scope="module")
def many():
    """18 robots on distinct paths (an exact evaluation of ~0.1 s), and a grid of many traps
    with paths along its edge."""
    grid = ksurv.Problem.grid(np.zeros((30, 30), dtype=bool), (0, 0), (29, 29), robots=18,
                              radius=1.5, p=0.01)
    paths = [[(0, y) for y in range(i + 1)] + [(x, i) for x in range(1, 30)]
             + [(29, y) for y in range(i + 1, 30)] for i in range(18)]
    traps = ksurv.Problem.grid(np.zeros((250, 250), dtype=bool), (0, 0), (249, 249), robots=2,
                               radius=2, p=0.2)
    edge = [(x, 0) for x in range(250)] + [(249, y) for y in range(1, 250)]
    return grid, paths, traps, [edge, edge]


CALLS = {
    "plan": (lambda x: x.demo.plan(), 3),
    "evaluate exact": (lambda x: ksurv.evaluate(x.many[0], x.many[1]), 2),
    "evaluate monte-carlo": (lambda x: x.demo_plan.evaluate(method="monte-carlo", samples=400_000), 3),
    "svg": (lambda x: x.big[1].svg(), 6),
    "render_svg": (lambda x: x.big[1].render_svg(x.tmp / "plan.svg"), 6),
    "render_png": (lambda x: x.big[1].render_png(), 3),
    "render_png to a file": (lambda x: x.big[1].render_png(x.tmp / "plan.png"), 3),
    "_repr_svg_": (lambda x: x.big[1]._repr_svg_(), 6),
    "sample": (lambda x: x.many[2].sample(x.many[3], seed=3), 6),
    "from_file": (lambda x: ksurv.Problem.from_file(x.big_file), 6),
}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_computations_release_the_gil(name, demo, demo_plan, big, big_file, many, tmp_path):
    call, repeat = CALLS[name]
    x = types.SimpleNamespace(demo=demo, demo_plan=demo_plan, big=big, big_file=big_file,
                              many=many, tmp=tmp_path)
    free, long = free_calls(lambda: call(x), repeat)
    assert long >= repeat // 2, f"{name}: too quick to tell"
    assert free >= 1, f"{name}: this thread ran during none of {long} calls"


def test_a_thread_pool_plans_as_the_loop_does(demo):
    seeds = [1, 2, 3, 4]
    serial = [demo.plan(seed=s) for s in seeds]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        threaded = list(pool.map(lambda s: demo.plan(seed=s), seeds))
    assert threaded == serial
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        evs = list(pool.map(lambda p: p.evaluate(method="monte-carlo", samples=20_000), serial))
    assert evs == [p.evaluate(method="monte-carlo", samples=20_000) for p in serial]
