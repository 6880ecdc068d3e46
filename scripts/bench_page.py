#!/usr/bin/env python3
"""Times the page of `ksurv serve` in headless Chromium (selenium, with the helpers of
crates/ksurv-serve/tests/browser/page.py). Each measurement is repeated (5 times by default) and
printed as min / median / max in ms, then all of them as one Markdown table:

  (a) first paint: navigation start → first-contentful-paint (the Paint Timing entry), → the
      first map drawn and → the first plan drawn (the page's performance marks
      'ksurv:scene-drawn' and 'ksurv:plan-drawn'), each on a fresh navigation;
  (b) a replan on the paper's environment (the demo problem): the goal dragged to another cell,
      the drop → the new plan drawn (window.ksurv.timings.replan_ms, with plan_ms, the request
      alone), and the Plan button → the plan drawn;
  (c) a random obstacle grid (20 % obstacles, made here, seeded; a free top row and right
      column join the corners) of 1000 × 1000 and 2048 × 2048 cells loaded with
      window.ksurv.load(problem, {plan: false}): scene_ms (POST /api/scene, sent → parsed),
      layers_ms (the grid decoded into an image), draw_ms (one full redraw, rasterisation
      included: the page's flushDraws is set) and load() → scene drawn.

It starts its own server from $KSURV_BIN (else target/release/ksurv; build it with
`cargo build --release -p ksurv-cli`) unless given --url of a running one, which must serve the
demo problem (`ksurv serve` with no problem).

    python3 scripts/bench_page.py [--url http://127.0.0.1:8080/] [--repeat 5] [--sizes 1000,2048]
"""

import argparse
import os
import platform
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.dont_write_bytecode = True  # no __pycache__ beside the tests
sys.path.insert(0, str(ROOT / "crates" / "ksurv-serve" / "tests" / "browser"))
import page  # noqa: E402

# The demo's goal moves between its corner and a free cell near [30, 44], as in the browser test.
GOALS = ([49, 49], [30, 44])


def random_grid(w, h, density=0.2, seed=1):
    """A problem on a w × h grid with `density` obstacles; the top row and the right column are
    free, so that the start (top left) reaches the goal (bottom right): a problem must be valid
    for its scene to be drawn."""
    rng = random.Random(seed)
    rows = ["." * w]
    for _ in range(h - 1):
        rows.append("".join("@" if rng.random() < density else "." for _ in range(w - 1)) + ".")
    return {"map": {"grid": rows}, "traps": {"model": "disc", "radius": 5, "p": 0.004},
            "robots": {"count": 5, "start": [0, 0], "goal": [w - 1, h - 1]}, "k": 1}


class Results:
    def __init__(self):
        self.rows = []

    def add(self, what, values):
        values = [float(v) for v in values]
        self.rows.append((what, values))
        print("  %-58s min %9.1f  median %9.1f  max %9.1f ms" % (
            what, min(values), statistics.median(values), max(values)), flush=True)

    def table(self, n):
        out = ["| measurement (ms, %d runs) | min | median | max |" % n, "|---|---:|---:|---:|"]
        for what, v in self.rows:
            out.append("| %s | %.1f | %.1f | %.1f |" % (what, min(v), statistics.median(v), max(v)))
        return "\n".join(out)


def first_paint(driver, url, repeat, res):
    fcp, scene, plan = [], [], []
    for _ in range(repeat):
        driver.get("about:blank")
        driver.get(url)
        page.wait_ready(driver)
        t = driver.execute_script("""
            const paint = performance.getEntriesByType('paint')
              .find((e) => e.name === 'first-contentful-paint');
            const mark = (n) => { const m = performance.getEntriesByName(n)[0]; return m ? m.startTime : null; };
            return [paint ? paint.startTime : null, mark('ksurv:scene-drawn'), mark('ksurv:plan-drawn')];""")
        if None in t:
            raise RuntimeError("missing paint entry or marks: %r" % (t,))
        fcp.append(t[0]); scene.append(t[1]); plan.append(t[2])
    res.add("(a) navigation → first contentful paint", fcp)
    res.add("(a) navigation → first map drawn", scene)
    res.add("(a) navigation → first plan drawn (status ready)", plan)


def replan(driver, url, repeat, res):
    driver.get("about:blank")
    driver.get(url)
    page.wait_ready(driver)
    goal = driver.execute_script("return window.ksurv.state.problem.robots.goal;")
    if goal != GOALS[0]:
        raise RuntimeError("the server's problem is not the demo (goal %r): start it with no problem" % goal)
    drag_replan, drag_plan, button_replan, button_plan = [], [], [], []
    at = 0
    for _ in range(repeat):
        n = page.plans_drawn(driver)
        src, dst = GOALS[at], GOALS[1 - at]
        page.drag(driver, [page.to_client(driver, src), page.to_client(driver, dst)])
        t = page.wait_plans_drawn(driver, n)
        got = driver.execute_script("return window.ksurv.state.problem.robots.goal;")
        if got != dst:
            raise RuntimeError("the goal did not move to %r (%r)" % (dst, got))
        at = 1 - at
        drag_replan.append(t["replan_ms"]); drag_plan.append(t["plan_ms"])
    for _ in range(repeat):
        n = page.plans_drawn(driver)
        page.testid(driver, "plan").click()
        t = page.wait_plans_drawn(driver, n)
        button_replan.append(t["replan_ms"]); button_plan.append(t["plan_ms"])
    res.add("(b) demo: goal dragged, drop → plan drawn (replan_ms)", drag_replan)
    res.add("(b) demo: goal dragged, the plan request alone (plan_ms)", drag_plan)
    res.add("(b) demo: Plan button → plan drawn (replan_ms)", button_replan)
    res.add("(b) demo: Plan button, the plan request alone (plan_ms)", button_plan)


def big_grids(driver, url, sizes, repeat, res):
    driver.get("about:blank")
    driver.get(url)
    page.wait_ready(driver)
    driver.execute_script("window.ksurv.flushDraws = true;")
    small = random_grid(8, 8)
    for w in sizes:
        t0 = time.time()
        problem = random_grid(w, w)
        print("  (%d × %d grid made in %.1f s)" % (w, w, time.time() - t0), flush=True)
        driver.execute_script("window.__bench_problem = arguments[0];", problem)
        scene, layers, draw, load = [], [], [], []
        for _ in range(repeat):
            page.load(driver, small, plan=False, name="small")  # so that the grid is decoded anew
            driver.set_script_timeout(300)
            t = driver.execute_async_script(
                "const done = arguments[arguments.length - 1], t0 = performance.now();"
                "window.ksurv.load(window.__bench_problem, {plan: false, name: 'random'})"
                ".then((t) => done(Object.assign({load_ms: performance.now() - t0}, t)),"
                "      (e) => done({error: String(e)}));")
            if "error" in t:
                raise RuntimeError("load() failed: %s" % t["error"])
            got = driver.execute_script("const g = window.ksurv.scene.grid; return [g.width, g.height];")
            if got != [w, w]:
                raise RuntimeError("the scene is %r, not %d × %d" % (got, w, w))
            scene.append(t["scene_ms"]); layers.append(t["layers_ms"])
            draw.append(t["draw_ms"]); load.append(t["load_ms"])
        label = "(c) %d × %d grid: " % (w, w)
        res.add(label + "scene_ms (POST /api/scene)", scene)
        res.add(label + "layers_ms (grid → image)", layers)
        res.add(label + "draw_ms (one full redraw)", draw)
        res.add(label + "load() → scene drawn", load)
        driver.execute_script("delete window.__bench_problem;")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", help="a running `ksurv serve` (of the demo problem); default: start one")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sizes", default="1000,2048", help="grid sides for (c), comma-separated")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s]

    server = None
    if args.url:
        url = args.url if args.url.endswith("/") else args.url + "/"
    else:
        server = page.Server()
        url = server.url
    driver = page.browser()
    res = Results()
    try:
        chromium = driver.capabilities.get("browserVersion", "?")
        binary = "(--url)" if args.url else page.ksurv_bin()
        version = subprocess.run([page.ksurv_bin(), "--version"], capture_output=True, text=True).stdout.strip() \
            if not args.url else ""
        print("ksurv serve at %s %s %s; Chromium %s (headless); %s, %d cores" % (
            url, binary, version, chromium, platform.machine(), os.cpu_count() or 0), flush=True)
        first_paint(driver, url, args.repeat, res)
        replan(driver, url, args.repeat, res)
        big_grids(driver, url, sizes, args.repeat, res)
        errors = page.console_errors(driver)
        if errors:
            print("console errors: %r" % errors, file=sys.stderr)
    finally:
        driver.quit()
        if server:
            server.__exit__(None, None, None)
    print()
    print(res.table(args.repeat))


if __name__ == "__main__":
    main()
