"""Driving `ksurv serve`'s page in headless Chromium through WebDriver (selenium), shared by the
browser tests (test_page.py) and the page benchmark (scripts/bench_page.py).

Needs Debian's `chromium` and `chromium-driver` (/usr/bin/chromium, /usr/bin/chromedriver) and
the `ksurv` binary: $KSURV_BIN, else target/release/ksurv, else target/debug/ksurv.
"""

import json
import os
import re
import subprocess
import tempfile
import time
from pathlib import Path

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.actions.action_builder import ActionBuilder
from selenium.webdriver.common.by import By

ROOT = Path(__file__).resolve().parents[4]


def ksurv_bin():
    if os.environ.get("KSURV_BIN"):
        return os.environ["KSURV_BIN"]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("release", "debug"):
        b = target / profile / "ksurv"
        if b.exists():
            return str(b)
    raise RuntimeError("no ksurv binary: build it or set KSURV_BIN")


class Server:
    """`ksurv serve` on an ephemeral port, stopped on exit."""

    def __init__(self, *args):
        self.proc = subprocess.Popen(
            [ksurv_bin(), "serve", "--bind", "127.0.0.1:0", *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        m = re.search(r"http://[^/\s]+/", line)
        if not m:
            self.proc.kill()
            raise RuntimeError("ksurv serve did not start: %r %s" % (line, self.proc.stderr.read()))
        self.url = m.group(0)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.proc.kill()
        self.proc.wait()


def browser(width=1400, height=900):
    """Headless Chromium with the flags this machine's closed network needs."""
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
              "--no-first-run", "--disable-background-networking",
              "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
              "--window-size=%d,%d" % (width, height),
              "--user-data-dir=" + tempfile.mkdtemp(prefix="ksurv-chromium-")]:
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    downloads = tempfile.mkdtemp(prefix="ksurv-downloads-")
    opts.add_experimental_option("prefs", {
        "download.default_directory": downloads, "download.prompt_for_download": False})
    os.environ.setdefault("SE_OFFLINE", "true")  # selenium must not look for drivers online
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    try:  # headless Chromium saves downloads only when told where
        driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                               {"behavior": "allow", "downloadPath": downloads})
    except Exception:  # noqa: BLE001 - an older driver: the preference above is all there is
        pass
    driver.download_dir = downloads
    return driver


def testid(driver, name):
    return driver.find_element(By.CSS_SELECTOR, '[data-testid="%s"]' % name)


def wait(what, cond, timeout=60.0, every=0.05):
    t0 = time.time()
    while True:
        v = cond()
        if v:
            return v
        if time.time() - t0 > timeout:
            raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))
        time.sleep(every)


def plan_json(driver):
    """The page's current plan (its paths' coords, survivability), or None."""
    return driver.execute_script(
        "const p = window.ksurv && window.ksurv.plan;"
        "return p ? JSON.stringify({s: p.survivability, paths: p.paths.map(q => q.coords)}) : null;")


def wait_ready(driver, previous=None, timeout=60.0):
    """Waits for status `ready` with a plan other than `previous` (a plan_json string)."""
    def done():
        status = testid(driver, "status").text.strip()
        if status == "error":
            raise AssertionError("the page shows an error: " + testid(driver, "error").text)
        p = plan_json(driver)
        return p if status == "ready" and p and p != previous else None
    return wait("a plan", done, timeout)


def wait_example(driver, name, timeout=60.0):
    """Waits for the plan of the problem `name` (an example's name, as the page shows it)."""
    def done():
        status = testid(driver, "status").text.strip()
        if status == "error":
            raise AssertionError("%s: the page shows an error: %s" % (name, testid(driver, "error").text))
        return status == "ready" and driver.execute_script(
            "const s = window.ksurv.state; return s.name === arguments[0] && s.planProblem !== null"
            " && window.ksurv.plan !== null;", name)
    return wait("the plan of %s" % name, done, timeout)


def timings(driver):
    """window.ksurv.timings: scene_ms, layers_ms, draw_ms, plan_ms, replan_ms, plans_drawn."""
    return driver.execute_script("return Object.assign({}, window.ksurv.timings);")


def plans_drawn(driver):
    return driver.execute_script("return window.ksurv.timings.plans_drawn;")


def wait_plans_drawn(driver, more_than, timeout=60.0):
    """Waits for the page to have drawn more than `more_than` plans; returns the timings."""
    def done():
        if testid(driver, "status").text.strip() == "error":
            raise AssertionError("the page shows an error: " + testid(driver, "error").text)
        t = timings(driver)
        return t if t["plans_drawn"] > more_than else None
    return wait("a plan drawn", done, timeout)


def load(driver, problem, plan=True, name="loaded", timeout=120):
    """window.ksurv.load(problem): resolves when its scene is drawn; returns the timings then
    and the time (ms, performance.now()) from the call to the scene drawn as `load_ms`."""
    driver.set_script_timeout(timeout)
    r = driver.execute_async_script(
        "const done = arguments[arguments.length - 1], t0 = performance.now();"
        "window.ksurv.load(arguments[0], {plan: arguments[1], name: arguments[2]})"
        ".then((t) => done(Object.assign({load_ms: performance.now() - t0}, t)),"
        "      (e) => done({error: String(e)}));", problem, plan, name)
    if "error" in r:
        raise AssertionError("load() failed: " + r["error"])
    return r


def read_download(driver, name_glob, timeout=20.0):
    """The text of the file the page downloaded whose name matches `name_glob`."""
    d = Path(driver.download_dir)
    f = wait("a download " + name_glob, lambda: next(
        (p for p in d.glob(name_glob) if not p.name.endswith(".crdownload")), None), timeout)
    return f.read_text()


def to_client(driver, xy):
    """Client coordinates of a point in the map's notation."""
    x, y = driver.execute_script("return window.ksurv.toCanvas(arguments[0]);", list(xy))
    return int(round(x)), int(round(y))


def drag(driver, points):
    """Presses the mouse at the first client point, moves through the rest, releases."""
    ab = ActionBuilder(driver)
    p = ab.pointer_action
    p.move_to_location(*points[0])
    p.pointer_down()
    for q in points[1:]:
        p.move_to_location(*q)
    p.pointer_up()
    ab.perform()


def console_errors(driver):
    return [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]


def cli_plan(problem_file, *flags):
    out = subprocess.run([ksurv_bin(), "plan", str(problem_file), *flags],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)
