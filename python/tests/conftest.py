"""Shared fixtures: the repository's files, the ksurv CLI binary, small problems."""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import ksurv

ROOT = pathlib.Path(__file__).resolve().parents[2]
DEMO = ROOT / "docs" / "demo-problem.json"


def _cli():
    """The `ksurv` binary: $KSURV_BIN (an error when set and missing), else a built one."""
    env = os.environ.get("KSURV_BIN")
    if env:
        path = pathlib.Path(env)
        if not path.is_absolute():
            path = ROOT / path
        if not path.is_file():
            raise FileNotFoundError(f"KSURV_BIN={env} is not a file")
        return path
    for profile in ("release", "debug"):
        path = ROOT / "target" / profile / "ksurv"
        if path.is_file():
            return path
    found = shutil.which("ksurv")
    return pathlib.Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    """Runs `ksurv ARGS...` and returns (exit code, stdout, stderr)."""
    binary = _cli()
    if binary is None:
        pytest.skip("no ksurv binary: build it (cargo build -p ksurv-cli) or set KSURV_BIN")

    def run(*args, cwd=None):
        p = subprocess.run(
            [str(binary), *map(str, args)], capture_output=True, text=True, cwd=cwd
        )
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def demo():
    """The README's demo problem: the paper's 50 x 50 environment, 5 robots, k = 1."""
    return ksurv.Problem.from_file(str(DEMO))


def walled_grid():
    """A 12 x 8 grid with a wall in column 6, open at the top and the bottom row."""
    occ = np.zeros((8, 12), dtype=bool)
    occ[1:7, 6] = True
    return occ


@pytest.fixture
def small():
    """Three robots across `walled_grid`, k = 2."""
    return ksurv.Problem.grid(
        walled_grid(), start=(0, 4), goal=(11, 4), robots=3, k=2, radius=1.5, p=0.05
    )


def grid_problem_json(occ, start, goal, robots, k, radius, p, neighborhood=4):
    """The problem file of `Problem.grid(occ, ...)`, for the CLI."""
    rows = ["".join("@" if b else "." for b in row) for row in occ]
    return {
        "map": {"grid": rows, "neighborhood": neighborhood},
        "traps": {"model": "disc", "radius": radius, "p": p},
        "robots": {"count": robots, "start": list(start), "goal": list(goal)},
        "k": k,
    }


def without_timings(report):
    """A plan report without its wall-clock fields: the phases' `ms`, and the `load` phase that
    `ksurv plan` adds for its own reading of the files."""
    report = json.loads(report) if isinstance(report, str) else report
    if report.get("phases"):
        report["phases"] = [p for p in report["phases"] if p.get("name") != "load"]
    for phase in report.get("phases") or []:
        phase.pop("ms", None)
    return report
