"""The page of `ksurv serve` in headless Chromium: it loads and shows the CLI's value for the demo
plan, replans when the goal is dragged and when an obstacle is painted across the route, samples
a realisation, and logs no console errors. With KSURV_SCREENSHOTS=DIR it saves screenshots there
(the README's come from here)."""

import json
import os
import time
from pathlib import Path

import pytest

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


def test_page_loads_every_example_without_errors(session):
    server, driver = session
    driver.get(server.url)
    page.wait_ready(driver)
    names = driver.execute_script(
        "return fetch('/api/examples').then(r => r.json()).then(j => j.examples.map(e => e.name));")
    assert "den312d" in names
    errors = page.console_errors(driver)
    assert not errors, errors
