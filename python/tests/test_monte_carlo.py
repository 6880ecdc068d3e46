"""Monte Carlo evaluation: per-sample survivor counts (`return_samples=True`), their memory cap,
and Ctrl-C during a long estimate."""

import _thread
import threading
import time

import numpy as np
import pytest

import ksurv
from conftest import walled_grid


@pytest.fixture(scope="module")
def demo_plan(demo):
    return demo.plan(k=2)


@pytest.mark.parametrize("samples, seed", [(1, 1), (50_000, 3), (3 * 16384 + 5, 8)])
def test_return_samples_are_the_estimates_samples(demo, demo_plan, samples, seed):
    mc = dict(method="monte-carlo", samples=samples, seed=seed)
    ev, counts = ksurv.evaluate(demo, demo_plan.paths, k=2, return_samples=True, **mc)
    assert isinstance(counts, np.ndarray) and counts.dtype == np.uint8 and counts.shape == (samples,)
    assert counts.max() <= demo.n
    # Their histogram is the distribution times the sample count, exactly.
    assert np.bincount(counts, minlength=demo.n + 1).tolist() == [
        round(d * samples) for d in ev.distribution
    ]
    assert (np.bincount(counts, minlength=demo.n + 1) / samples).tolist() == ev.distribution
    # The figures are those without return_samples, and of ksurv eval (test_evaluate).
    plain = ksurv.evaluate(demo, demo_plan.paths, k=2, **mc)
    assert ev == plain and ev.to_json() == plain.to_json()
    assert ev.survivability == pytest.approx(np.mean(counts >= 2), abs=1e-12)


def test_the_first_samples_are_a_shorter_runs(demo, demo_plan):
    _, long = demo_plan.evaluate(method="monte-carlo", samples=40_000, seed=5, return_samples=True)
    _, short = demo.evaluate(demo_plan.paths, method="monte-carlo", samples=20_000, seed=5,
                             return_samples=True)
    assert (long[:20_000] == short).all()
    _, other = demo_plan.evaluate(method="monte-carlo", samples=20_000, seed=6, return_samples=True)
    assert (other != short).any()


def test_return_samples_widen_with_the_robots():
    occ = np.zeros((2, 3), dtype=bool)
    for robots, dtype in [(255, np.uint8), (256, np.uint16)]:
        p = ksurv.Problem.grid(occ, (0, 0), (2, 0), robots=robots, radius=1, p=0.1)
        paths = [[0, 1, 2]] * (robots - 1) + [[0, 3, 4, 5, 2]]
        ev, counts = p.evaluate(paths, method="monte-carlo", samples=2000, return_samples=True)
        assert counts.dtype == dtype
        assert np.bincount(counts, minlength=robots + 1).tolist() == [
            round(d * 2000) for d in ev.distribution
        ]


def test_return_samples_with_soft_hazards():
    p = ksurv.Problem.grid(walled_grid(), (0, 4), (11, 4), robots=3, p=0.05,
                           lethality={"profile": "linear", "radius": 2, "peak": 0.7})
    plan = p.plan()
    ev, counts = plan.evaluate(method="monte-carlo", samples=30_000, seed=2, return_samples=True)
    assert (np.bincount(counts, minlength=4) / 30_000).tolist() == ev.distribution
    assert abs(ev.survivability - plan.survivability) < 0.02


@pytest.mark.parametrize(
    "options, message",
    [
        (dict(return_samples=True), '<options>: return_samples: applies to method="monte-carlo" only'),
        (dict(method="inclusion-exclusion", return_samples=True), '<options>: return_samples: applies to method="monte-carlo" only'),
        (dict(method="monte-carlo", samples=100_000_001, return_samples=True),
         "<options>: samples: 100000001 is over the limit of 100000000 with return_samples=True (one count is kept per sample)"),
        (dict(method="monte-carlo", samples=0, return_samples=True), "<options>: samples: must be at least 1"),
    ],
)
def test_bad_return_samples(demo, demo_plan, options, message):
    with pytest.raises(ValueError) as e:
        ksurv.evaluate(demo, demo_plan.paths, **options)
    assert str(e.value) == message


def test_without_return_samples_an_evaluation_alone(demo, demo_plan):
    ev = demo_plan.evaluate(method="monte-carlo", samples=1000, return_samples=False)
    assert isinstance(ev, ksurv.Evaluation)


def test_ctrl_c_interrupts_a_long_monte_carlo_evaluation(demo, demo_plan):
    # A SIGINT 1 s into an estimate that would take minutes raises KeyboardInterrupt within
    # 0.5 s, and the estimate itself stops (the process is idle afterwards).
    calls = [
        lambda: ksurv.evaluate(demo, demo_plan.paths, method="monte-carlo", samples=10**9),
        lambda: demo_plan.evaluate(method="monte-carlo", samples=10**8, return_samples=True),
    ]
    for call in calls:
        timer = threading.Timer(1.0, _thread.interrupt_main)
        start = time.monotonic()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            call()
        elapsed = time.monotonic() - start
        timer.join()
        assert elapsed < 1.5, f"raised {elapsed - 1.0:.2f} s after the interrupt"
        time.sleep(0.3)
        cpu = time.process_time()
        time.sleep(0.5)
        assert time.process_time() - cpu < 0.2, "the estimate went on after the interrupt"
    # The package still works afterwards.
    assert demo_plan.evaluate(method="monte-carlo", samples=1000).n == 5
