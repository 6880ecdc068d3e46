"""The page of `ksurv serve` in headless Chromium: it loads and shows the CLI's value for the demo
plan, replans when the goal is dragged and when an obstacle is painted across the route, samples
a realisation, plans every example picked in the UI, shows a Monte Carlo estimate, exports the
current problem, plans at once on discrete edits and after a pause in typing, and logs no console
errors. With KSURV_SCREENSHOTS=DIR it saves screenshots there (the README's come from here)."""

import json
import os
import random
import re
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select

import page

DEMO = page.ROOT / "docs" / "demo-problem.json"


@pytest.fixture(scope="module")
def session():
    with page.Server() as server:
        driver = page.browser()
        try:
            yield server, driver
        finally:
            driver.quit()


# Examples that take long to plan (andorra-convoy: ~45 s on a debug build, ~10 s on a release
# one): picked in a second browser when the module starts, so that they plan while the other
# tests run; the picker test, last, waits for them.
SLOW_EXAMPLES = ("andorra-convoy",)


def pick_example(driver, name):
    select = page.wait("the example picker", lambda: (lambda el: el if any(
        o.get_attribute("value") == name for o in Select(el).options) else None)(
            driver.find_element(By.ID, "example")))
    Select(select).select_by_value(name)


@pytest.fixture(scope="module", autouse=True)
def slow_examples(session):
    server, _ = session
    browsers = {}
    try:
        for name in SLOW_EXAMPLES:
            d = browsers[name] = page.browser()
            d.get(server.url)
            page.wait_ready(d)
            pick_example(d, name)
        yield browsers
    finally:
        for d in browsers.values():
            d.quit()


def shot(driver, name):
    d = os.environ.get("KSURV_SCREENSHOTS")
    if d:
        Path(d).mkdir(parents=True, exist_ok=True)
        driver.save_screenshot(str(Path(d) / name))


def free(rows, x, y):
    return 0 <= y < len(rows) and 0 <= x < len(rows[0]) and rows[y][x] == "."


def test_page_shows_the_demo_plan_drags_paints_and_samples(session):
    server, driver = session
    driver.get(server.url)
    first = page.wait_ready(driver)
    want = page.cli_plan(DEMO)["survivability"]
    shown = page.testid(driver, "survivability").text.strip()
    assert shown == "%.4f" % want, (shown, want)
    shot(driver, "serve-demo.png")

    # Drag the goal from [49, 49] to a free cell near [30, 44]: a new plan ends there.
    rows = json.loads(DEMO.read_text())["map"]["grid"]
    target = next((x, y) for y in range(44, 50) for x in range(30, 40) if free(rows, x, y))
    start = page.to_client(driver, [49, 49])
    end = page.to_client(driver, list(target))
    mid = ((start[0] + end[0]) // 2, (start[1] + end[1]) // 2)
    page.drag(driver, [start, mid, end])
    moved_raw = page.wait_ready(driver, first)
    moved = json.loads(moved_raw)
    assert all(p[-1] == list(target) for p in moved["paths"]), moved["paths"][0][-3:]
    assert page.testid(driver, "survivability").text.strip() == "%.4f" % moved["s"]
    assert moved["s"] != json.loads(first)["s"]

    # Paint an obstacle across robot 0's route: the new routes avoid the painted cells.
    page.testid(driver, "tool-paint").click()
    route = moved["paths"][0]
    m = len(route) // 2
    cells = [tuple(c) for c in route[m - 2:m + 3]]
    page.drag(driver, [page.to_client(driver, c) for c in cells])
    painted = json.loads(page.wait_ready(driver, moved_raw))
    problem = driver.execute_script("return JSON.stringify(window.ksurv.state.problem);")
    grid = json.loads(problem)["map"]["grid"]
    for (x, y) in cells:
        assert grid[y][x] != ".", "cell %s was not painted" % ((x, y),)
    for p in painted["paths"]:
        assert not set(map(tuple, p)) & set(cells), "a route still crosses the painted cells"
    shot(driver, "serve-painted.png")

    # Sample one realisation.
    page.testid(driver, "tool-move").click()
    page.testid(driver, "sample").click()
    text = page.wait("a sample", lambda: page.testid(driver, "sample-result").text.strip())
    assert " of 5 " in text + " ", text
    shot(driver, "serve-sample.png")

    errors = page.console_errors(driver)
    assert not errors, errors


def test_monte_carlo_shows_an_estimate_beside_the_exact_value(session):
    server, driver = session
    driver.get(server.url)
    page.wait_ready(driver)
    exact = page.testid(driver, "survivability").text.strip()
    page.testid(driver, "monte-carlo").click()
    text = page.wait("a Monte Carlo result", lambda: (
        lambda t: t if t.startswith("MC: ") and "running" not in t else None)(
            page.testid(driver, "mc-result").text.strip()), timeout=120)
    m = re.fullmatch(r"MC: ([\d.]+) \[([\d.]+), ([\d.]+)\] \(exact: ([\d.]+)\)", text)
    assert m, text
    est, lo, hi = (float(m.group(i)) for i in (1, 2, 3))
    assert lo <= est <= hi, text
    assert m.group(4) == exact, (text, exact)
    assert abs(est - float(exact)) < 0.02, (est, exact)
    assert not page.console_errors(driver)


def test_exported_problem_is_the_current_problem(session):
    server, driver = session
    driver.get(server.url)
    first = page.wait_ready(driver)
    # Move the goal first: the export is the edited problem, not the one the page opened with.
    rows = json.loads(DEMO.read_text())["map"]["grid"]
    target = next((x, y) for y in range(40, 46) for x in range(20, 30) if free(rows, x, y))
    page.drag(driver, [page.to_client(driver, [49, 49]), page.to_client(driver, list(target))])
    shown = json.loads(page.wait_ready(driver, first))
    driver.find_element("id", "export-menu").find_element("css selector", "summary").click()
    page.testid(driver, "export-problem").click()
    exported = json.loads(page.read_download(driver, "*-problem.json"))
    current = json.loads(driver.execute_script("return JSON.stringify(window.ksurv.state.problem);"))
    assert exported == current
    assert exported["robots"]["goal"] == list(target)
    # It is a problem the command line reads, and plans as the page did.
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(exported, f)
    try:
        assert page.cli_plan(f.name)["survivability"] == pytest.approx(shown["s"], abs=1e-12)
    finally:
        os.unlink(f.name)
    assert not page.console_errors(driver)


# Records the page's requests and the user's edits; a request made while the edit's event is
# still being dispatched (before a zero-delay timer set by the event can run) is `at_once`.
RECORDER = """
window.__requests = []; window.__edits = []; window.__inEdit = false;
const realFetch = window.fetch;
window.fetch = (url, init) => {
  window.__requests.push({url: String(url), t: performance.now(), at_once: window.__inEdit});
  return realFetch(url, init);
};
for (const kind of ['input', 'change', 'pointerup'])
  document.addEventListener(kind, (e) => {
    window.__edits.push({kind, id: e.target.id, t: performance.now()});
    window.__inEdit = true;
    setTimeout(() => { window.__inEdit = false; }, 0);
  }, true);
"""


def plan_requests(driver):
    return driver.execute_script(
        "return window.__requests.filter(r => r.url.startsWith('/api/plan'));")


def test_discrete_edits_plan_at_once_and_typing_waits_for_a_pause(session):
    server, driver = session
    driver.get(server.url)
    page.wait_ready(driver)
    driver.execute_script(RECORDER)

    # A select: the plan request leaves while the change event is handled.
    n = page.plans_drawn(driver)
    Select(page.testid(driver, "generate")).select_by_value("random-tree")
    page.wait_plans_drawn(driver, n)
    sent = plan_requests(driver)
    assert len(sent) == 1 and sent[0]["at_once"], sent

    # Typing "12" in the seed field: one request, 250 ms after the last keystroke.
    n = page.plans_drawn(driver)
    seed = page.testid(driver, "seed")
    driver.execute_script("arguments[0].value = '';"
                          "window.__requests.length = 0; window.__edits.length = 0;", seed)
    seed.send_keys("12")
    page.wait_plans_drawn(driver, n)
    inputs = driver.execute_script("return window.__edits.filter(e => e.kind === 'input').map(e => e.t);")
    sent = plan_requests(driver)
    assert len(inputs) == 2 and len(sent) == 1 and not sent[0]["at_once"], (inputs, sent)
    assert sent[0]["t"] - inputs[-1] >= 240, (sent, inputs)
    assert driver.execute_script("return window.ksurv.state.options.seed;") == 12

    # A marker dropped: at once, and replan_ms covers the drop to the plan drawn.
    n = page.plans_drawn(driver)
    driver.execute_script("window.__requests.length = 0;")
    page.drag(driver, [page.to_client(driver, [49, 49]), page.to_client(driver, [45, 49])])
    t = page.wait_plans_drawn(driver, n)
    sent = plan_requests(driver)
    assert len(sent) == 1 and sent[0]["at_once"], sent
    assert 0 < t["plan_ms"] <= t["replan_ms"] < 60000, t

    # The Plan button: a new plan of the same problem.
    n = page.plans_drawn(driver)
    page.testid(driver, "plan").click()
    assert page.wait_plans_drawn(driver, n)["plans_drawn"] == n + 1
    assert not page.console_errors(driver)


def random_grid(w, h, density, seed):
    """A w × h grid of random obstacles; a free top row and right column join the corners."""
    rng = random.Random(seed)
    rows = ["." * w] + ["".join("@" if rng.random() < density else "." for _ in range(w - 1)) + "."
                        for _ in range(h - 1)]
    return {"map": {"grid": rows}, "traps": {"model": "disc", "radius": 3, "p": 0.004},
            "robots": {"count": 3, "start": [0, 0], "goal": [w - 1, h - 1]}, "k": 1}


def test_load_hook_draws_the_scene_and_reports_timings(session):
    server, driver = session
    driver.get(server.url)
    page.wait_ready(driver)
    # Without a plan: the scene is drawn, the status is idle.
    t = page.load(driver, random_grid(300, 200, 0.2, 1), plan=False, name="random")
    for key in ("scene_ms", "layers_ms", "draw_ms", "load_ms"):
        assert isinstance(t[key], (int, float)) and t[key] >= 0, (key, t)
    assert t["scene_ms"] <= t["load_ms"]
    assert driver.execute_script(
        "const g = window.ksurv.scene.grid; return [g.width, g.height];") == [300, 200]
    assert page.testid(driver, "status").text.strip() == "idle"
    assert driver.execute_script("return window.ksurv.plan;") is None
    shot(driver, "load-random.png")
    # With a plan (the default): the scene first, then the plan, timed.
    n = page.plans_drawn(driver)
    page.load(driver, json.loads(DEMO.read_text()), name="demo")
    t = page.wait_plans_drawn(driver, n)
    assert 0 < t["plan_ms"] <= t["replan_ms"], t
    assert driver.execute_script("return performance.getEntriesByName('ksurv:plan-drawn').length;") >= 2
    assert not page.console_errors(driver)


def test_assets_are_served_with_their_types(session):
    server, _ = session
    def get(path):
        with urllib.request.urlopen(server.url + path.lstrip("/")) as r:
            return r.headers.get("Content-Type"), r.read().decode()
    kind, html = get("/")
    assert kind.startswith("text/html") and 'type="module" src="/assets/main.js"' in html
    for name in ("main.js", "core.js", "api.js", "scene.js", "view.js", "panel.js", "plan.js",
                 "urlstate.js", "controls.js", "edit.js"):
        kind, text = get("/assets/" + name)
        assert kind.startswith("text/javascript"), (name, kind)
        assert text.startswith("/* ksurv serve — %s:" % name), name
        assert len(text.splitlines()) <= 500, name
    assert get("/assets/app.css")[0].startswith("text/css")
    for missing in ("app.js", "nope.js", "..%2Fassets.rs"):
        with pytest.raises(urllib.error.HTTPError) as e:
            get("/assets/" + missing)
        assert e.value.code == 404, missing


def test_every_example_plans_from_the_picker(session, slow_examples):
    server, driver = session
    driver.get(server.url)
    page.wait_ready(driver)
    names = page.wait("the example picker", lambda: [
        o.get_attribute("value") for o in Select(driver.find_element(By.ID, "example")).options
        if o.get_attribute("value")])
    assert {"den312d", "minefield", "turtlebot3", "monaco", "andorra", "andorra-convoy"} <= set(names)
    page.console_errors(driver)  # drains the log
    for name in names:
        if name in slow_examples:
            continue
        t0 = time.time()
        pick_example(driver, name)
        check_example(driver, name, t0)
    for name, d in slow_examples.items():  # picked when the module started
        check_example(d, name, time.time())


def check_example(driver, name, t0):
    page.wait_example(driver, name, timeout=180)
    s = float(page.testid(driver, "survivability").text)
    assert 0 <= s <= 1, (name, s)
    assert driver.find_element(By.ID, "routes").find_elements(By.CSS_SELECTOR, "tbody tr"), name
    shot(driver, "example-%s.png" % name)
    errors = page.console_errors(driver)
    assert not errors, (name, errors)
    print("%s: planned (%.1f s waited)" % (name, time.time() - t0))
