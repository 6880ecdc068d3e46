"""ksurv from Python, notebook style: plan on a numpy occupancy grid, check the plan by Monte
Carlo, save a picture.

Run from the repository root after `pip install ./python`:

    python python/examples/quickstart.py [OUT.png]
"""

import sys

import numpy as np

import ksurv

# %% A 40 x 24 warehouse: True = blocked, indexed [y, x]. Three shelf rows with gaps, and a
# wall down the middle with two doors.
occupancy = np.zeros((24, 40), dtype=bool)
for y in (5, 11, 17):
    occupancy[y, 3:37] = True
    occupancy[y, [8, 9, 20, 30, 31]] = False  # gaps between the shelves
occupancy[:, 20] = True
occupancy[[2, 21], 20] = False  # the doors
print(f"grid: {occupancy.shape[1]} x {occupancy.shape[0]} cells, {occupancy.sum()} blocked")

# %% Six robots cross from the left edge to the right; each free cell hides a trap of radius 2
# with probability 0.01. We want at least three of them to arrive.
problem = ksurv.Problem.grid(
    occupancy, start=(0, 12), goal=(39, 12), robots=6, k=3, radius=2, p=0.01, neighborhood=8
)
print(problem)

# %% Plan (the paper's heuristic; the same seed gives the same plan as `ksurv plan`).
plan = problem.plan(seed=1)
print(f"Survive_3 = {plan.survivability:.4f}")
print("P(exactly j arrive):", np.round(plan.distribution, 4).tolist())
routes = {tuple(map(tuple, p)) for p in plan.paths}
print(f"{len(routes)} distinct routes; lengths {[round(l, 2) for l in plan.lengths]}")
print("robot 0 goes", plan.paths[0][:4].tolist(), "...", plan.paths[0][-2:].tolist())

# %% Check the exact figure by sampling trap realisations.
mc = ksurv.evaluate(problem, plan.paths, method="monte-carlo", samples=200_000, seed=7)
low, high = mc.confidence_interval
print(f"Monte Carlo: Survive_3 = {mc.survivability:.4f}, 95% CI [{low:.4f}, {high:.4f}]")
assert low <= plan.survivability <= high

# %% A hand-made alternative: every robot on robot 0's route. Sharing one route is all or
# nothing, so for k = 3 it is worse.
same = ksurv.evaluate(problem, [plan.paths[0]] * problem.n)
print(f"all six on robot 0's route: Survive_3 = {same.survivability:.4f}")

# %% The picture: map, one sampled realisation of the traps, the paths.
out = sys.argv[1] if len(sys.argv) > 1 else "quickstart.png"
plan.render_png(out)
print("wrote", out)
