"""Threads: plans PLANS seeds of one problem with a ThreadPoolExecutor of 1 worker, then of 2
(or WORKERS), and prints each wall time (the best of ROUNDS), the speed-up, and the process's CPU
time over the wall time of each run (above 1 only when threads plan at the same time, which a held
GIL would prevent: a check that does not need a quiet machine). The plans release the GIL, so
threads plan in parallel; the figures are checked equal to the serial ones.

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
    """(best wall time in s, the highest CPU / wall ratio, the plans' figures) with `n_workers`
    threads."""
    best, ratio, figures = float("inf"), 0.0, None
    for _ in range(rounds):
        start, cpu = time.perf_counter(), time.process_time()
        with concurrent.futures.ThreadPoolExecutor(max_workers=n_workers) as pool:
            out = list(pool.map(lambda s: problem.plan(seed=s), seeds))
        wall = time.perf_counter() - start
        best, ratio = min(best, wall), max(ratio, (time.process_time() - cpu) / wall)
        figures = [(p.vertices, p.distribution) for p in out]
    return best, ratio, figures


one, one_ratio, serial = run(1)
many, many_ratio, parallel = run(workers)
assert parallel == serial, "threads changed a plan"
print(f"{problem!r}; {plans} plans (seeds {seeds[0]}..{seeds[-1]}), {os.cpu_count()} CPUs")
print(f"1 worker:  {one * 1e3:.0f} ms (CPU / wall up to {one_ratio:.2f})")
print(f"{workers} workers: {many * 1e3:.0f} ms (CPU / wall up to {many_ratio:.2f})")
print(f"speed-up:  {one / many:.2f}x")
print(f"load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
