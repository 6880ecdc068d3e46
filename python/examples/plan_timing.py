"""The Python side of BENCHMARKS.md's "Python overhead": plans one problem file REPEAT times
through the package (`Problem.plan(k=K)`, default options) and prints the wall time of each
plan, as `plan_timing.rs` does with the Rust library. With THREADS > 1, THREADS threads plan
REPEAT times each at once, and the total wall time is printed too (the GIL is released while
planning).

    python python/examples/plan_timing.py PROBLEM K REPEAT [THREADS]
"""

import sys
import threading
import time

import ksurv

path = sys.argv[1] if len(sys.argv) > 1 else "docs/demo-problem.json"
k = int(sys.argv[2]) if len(sys.argv) > 2 else 1
repeat = int(sys.argv[3]) if len(sys.argv) > 3 else 20
threads = int(sys.argv[4]) if len(sys.argv) > 4 else 1
problem = ksurv.Problem.from_file(path)
ms = []
results = []


def work():
    for _ in range(repeat):
        t = time.perf_counter()
        plan = problem.plan(k=k)
        plan.paths  # the numpy arrays too
        ms.append((time.perf_counter() - t) * 1e3)
        results.append(plan.survivability)


start = time.perf_counter()
workers = [threading.Thread(target=work) for _ in range(threads)]
for w in workers:
    w.start()
for w in workers:
    w.join()
wall = (time.perf_counter() - start) * 1e3
assert len(set(results)) == 1
print("survivability", results[0])
print("ms", " ".join(f"{m:.3f}" for m in ms))
print(f"wall_ms {wall:.1f} plans {len(ms)} threads {threads}")
