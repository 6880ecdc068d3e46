"""Evaluation: exact, inclusion-exclusion and Monte Carlo, equality with `ksurv eval`, and bad
paths."""

import json

import numpy as np
import pytest

import ksurv
from conftest import DEMO


@pytest.fixture(scope="module")
def demo_plan(demo):
    return demo.plan(k=2)


def test_exact_evaluation_equals_the_plan(demo, demo_plan):
    ev = ksurv.evaluate(demo, demo_plan.paths, k=2)
    assert ev.distribution == demo_plan.distribution
    assert ev.survivability == demo_plan.survivability
    assert ev.survival == demo_plan.survival
    assert ev.confidence_interval is None
    assert ev.exact and ev.evaluator == "subset-transform"
    assert (ev.k, ev.n) == (2, 5)
    assert ev.vertices == demo_plan.vertices
    assert [p.tolist() for p in ev.paths] == [p.tolist() for p in demo_plan.paths]


def test_vertex_ids_and_cells_give_the_same_figures(demo, demo_plan):
    by_ids = ksurv.evaluate(demo, demo_plan.vertices, k=2)
    by_lists = ksurv.evaluate(demo, [p.tolist() for p in demo_plan.paths], k=2)
    by_method = demo.evaluate(demo_plan.paths, k=2)
    again = demo_plan.evaluate()
    for ev in (by_ids, by_lists, by_method, again):
        assert ev.distribution == demo_plan.distribution


def test_k_defaults_to_the_problems(demo, demo_plan):
    ev = ksurv.evaluate(demo, demo_plan.paths)
    assert ev.k == 1 and ev.survivability == pytest.approx(1 - ev.distribution[0], abs=1e-15)


def test_inclusion_exclusion_agrees(demo, demo_plan):
    ev = ksurv.evaluate(demo, demo_plan.paths, k=2, method="inclusion-exclusion")
    assert ev.evaluator == "inclusion-exclusion"
    assert ev.distribution == pytest.approx(demo_plan.distribution, abs=1e-12)


def test_monte_carlo(demo, demo_plan):
    ev = ksurv.evaluate(demo, demo_plan.paths, k=2, method="monte-carlo", samples=50_000, seed=3)
    assert not ev.exact and ev.evaluator == "monte-carlo"
    low, high = ev.confidence_interval
    assert low <= ev.survivability <= high
    # The exact value within 2.5 half-widths of the 95 % interval (about 5 standard errors): a
    # fixed seed's interval misses it for one plan in twenty, this bound for one in a million.
    half = (high - low) / 2
    assert abs(ev.survivability - demo_plan.survivability) <= 2.5 * half
    assert sum(ev.distribution) == pytest.approx(1)
    assert ev.survival == demo_plan.survival  # exact for every method
    same = ksurv.evaluate(demo, demo_plan.paths, k=2, method="monte-carlo", samples=50_000, seed=3)
    other = ksurv.evaluate(demo, demo_plan.paths, k=2, method="monte-carlo", samples=50_000, seed=4)
    assert same.distribution == ev.distribution
    assert other.distribution != ev.distribution
    assert "95% CI" in repr(ev)


@pytest.mark.parametrize(
    "method, flags",
    [("exact", []), ("inclusion-exclusion", ["--method", "inclusion-exclusion"]),
     ("monte-carlo", ["--method", "monte-carlo", "--samples", "20000", "--seed", "5"])],
)
def test_evaluation_equals_the_cli(cli, tmp_path, demo, demo_plan, method, flags):
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(demo_plan.to_json())
    mc = dict(samples=20_000, seed=5) if method == "monte-carlo" else {}
    ev = ksurv.evaluate(demo, demo_plan.paths, k=2, method=method, **mc)
    code, out, err = cli("eval", DEMO, plan_file, "-k", 2, *flags)
    assert code == 0, err
    assert ev.to_json() == out
    assert ev.survivability == json.loads(out)["survivability"]


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda ps: ps[:4], "<paths>: paths: has 4 paths, the problem has 5 robots"),
        (lambda ps: [ps[0][::-1]] + ps[1:], "<paths>: paths[0]: starts at vertex {goal}, robot 0 starts at vertex 0"),
        (lambda ps: [ps[0][:-1]] + ps[1:], "<paths>: paths[0]: ends at vertex {last}, robot 0's goal is vertex {goal}"),
        (lambda ps: [np.delete(ps[0], 1, axis=0)] + ps[1:], "<paths>: paths[0]: vertices 0 and {second} (positions 0 and 1) are not adjacent"),
        (lambda ps: [np.zeros((0, 2), dtype=int)] + ps[1:], "<paths>: paths[0]: the path is empty"),
        (lambda ps: [[[60, 0]]] + ps[1:], "<paths>: paths[0][0]: cell [60, 0] is outside the 50x50 grid"),
        (lambda ps: [[[-1, 0]]] + ps[1:], "<paths>: paths[0][0]: cell [-1, 0] is outside the grid"),
        (lambda ps: [[0, 99999]] + ps[1:], "<paths>: paths[0][1]: vertex id 99999 is out of range (the map has {nv} vertices)"),
        (lambda ps: [[0, -2]] + ps[1:], "<paths>: paths[0][1]: vertex -2 is not a non-negative integer id"),
        (lambda ps: [np.zeros((2, 3))] + ps[1:], "<paths>: paths[0]: must be a list of vertex ids or an (L, 2) array of coordinates, got a float64 array of shape (2, 3)"),
        (lambda ps: "paths", "<paths>: paths: must be a list of paths, one per robot"),
        (lambda ps: 7, "<paths>: paths: must be a list of paths, one per robot"),
    ],
)
def test_bad_paths_raise_value_error(demo, demo_plan, change, message):
    paths = demo_plan.paths
    ids = demo_plan.vertices[0]
    message = message.format(goal=ids[-1], last=ids[-2], second=ids[2], nv=demo.num_vertices)
    with pytest.raises(ValueError) as e:
        ksurv.evaluate(demo, change(paths))
    assert str(e.value) == message


@pytest.mark.parametrize(
    "options, message",
    [
        (dict(method="guess"), "<options>: method: unknown method `guess` (expected one of: exact, inclusion-exclusion, monte-carlo)"),
        (dict(k=6), "<options>: k: k = 6 is outside 1..5"),
        (dict(method="monte-carlo", samples=0), "<options>: samples: must be at least 1"),
        (dict(method="monte-carlo", samples=-5), "<options>: samples: -5 is not a non-negative integer"),
        (dict(method="monte-carlo", seed="x"), "<options>: seed: 'x' is not a non-negative integer"),
        # Monte Carlo's settings with another method are refused, as by `ksurv eval`.
        (dict(samples=5), '<options>: samples: applies to method="monte-carlo" only'),
        (dict(method="inclusion-exclusion", seed=5), '<options>: seed: applies to method="monte-carlo" only'),
    ],
)
def test_bad_evaluation_options_raise_value_error(demo, demo_plan, options, message):
    with pytest.raises(ValueError) as e:
        ksurv.evaluate(demo, demo_plan.paths, **options)
    assert str(e.value) == message


def test_inclusion_exclusion_refuses_many_paths():
    occ = np.zeros((2, 3), dtype=bool)
    problem = ksurv.Problem.grid(occ, (0, 0), (2, 0), robots=30, radius=1, p=0.1)
    paths = [[0, 1, 2]] * 30
    with pytest.raises(ValueError, match=r"^<paths>: paths: "):
        ksurv.evaluate(problem, paths, method="inclusion-exclusion")


def test_ctrl_c_interrupts_a_long_exact_evaluation():
    # 22 distinct paths across an open 50 x 50 grid: the exact window sweep runs for seconds
    # (about 10 s on a busy 2-core machine). A SIGINT 1 s into it raises KeyboardInterrupt
    # within 0.5 s. (The exact evaluators have no stop check: the evaluation finishes on its
    # worker thread in the background, its result dropped.)
    import _thread
    import threading
    import time

    width = 50
    occ = np.zeros((width, width), dtype=bool)

    def path(row):
        return ([(0, y) for y in range(row + 1)] + [(x, row) for x in range(1, width)]
                + [(width - 1, y) for y in range(row + 1, width)])

    problem = ksurv.Problem.grid(occ, (0, 0), (width - 1, width - 1), robots=22, radius=2, p=0.01)
    paths = [path(2 * i) for i in range(22)]
    timer = threading.Timer(1.0, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        problem.evaluate(paths)
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < 1.5, f"raised {elapsed - 1.0:.2f} s after the interrupt"
    # Let the evaluation end in the background before the next tests (which measure the
    # process's CPU time after their own interrupts).
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        cpu = time.process_time()
        time.sleep(0.5)
        if time.process_time() - cpu < 0.1:
            break
