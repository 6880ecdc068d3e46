"""The Python side of BENCHMARKS.md's "Python overhead": plans one problem file REPEAT times
through the package (`Problem.plan(k=K)`, default options) and prints the wall time of each
plan, as `plan_timing.rs` does with the Rust library.

    python python/examples/plan_timing.py PROBLEM K REPEAT
"""

import sys
import time

import ksurv

path = sys.argv[1] if len(sys.argv) > 1 else "docs/demo-problem.json"
k = int(sys.argv[2]) if len(sys.argv) > 2 else 1
repeat = int(sys.argv[3]) if len(sys.argv) > 3 else 20
problem = ksurv.Problem.from_file(path)
ms = []
for _ in range(repeat):
    t = time.perf_counter()
    plan = problem.plan(k=k)
    paths = plan.paths  # the numpy arrays too
    ms.append((time.perf_counter() - t) * 1e3)
print("survivability", plan.survivability)
print("ms", " ".join(f"{m:.3f}" for m in ms))
