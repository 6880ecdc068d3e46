"""Threads: plans PLANS seeds of one problem with a ThreadPoolExecutor of 1 worker, then of 2
(or WORKERS), and prints each wall time (the best of ROUNDS) and the speed-up. The plans release
the GIL, so threads plan in parallel; the figures are checked equal to the serial ones.

    python python/examples/thread_speedup.py [PROBLEM] [PLANS] [WORKERS] [ROUNDS]

Defaults: docs/demo-problem.json, 4 plans, 2 workers, 3 rounds. Build the package in release
mode (`pip install ./python` does) for meaningful figures.
"""

import concurrent.futures
import os
import sys
import time

import ksurv

path = sys.argv[1] if len(sys.argv) > 1 else "docs/demo-problem.json"
plans = int(sys.argv[2]) if len(sys.argv) > 2 else 4
workers = int(sys.argv[3]) if len(sys.argv) > 3 else 2
rounds = int(sys.argv[4]) if len(sys.argv) > 4 else 3
problem = ksurv.Problem.from_file(path)
seeds = list(range(1, plans + 1))


def run(n_workers):
    """(best wall time in s, the plans' figures) with `n_workers` threads."""
    best, figures = float("inf"), None
    for _ in range(rounds):
        start = time.perf_counter()
        with concurrent.futures.ThreadPoolExecutor(max_workers=n_workers) as pool:
            out = list(pool.map(lambda s: problem.plan(seed=s), seeds))
        best = min(best, time.perf_counter() - start)
        figures = [(p.vertices, p.distribution) for p in out]
    return best, figures


one, serial = run(1)
many, parallel = run(workers)
assert parallel == serial, "threads changed a plan"
print(f"{problem!r}; {plans} plans (seeds {seeds[0]}..{seeds[-1]}), {os.cpu_count()} CPUs")
print(f"1 worker:  {one * 1e3:.0f} ms")
print(f"{workers} workers: {many * 1e3:.0f} ms")
print(f"speed-up:  {one / many:.2f}x")
