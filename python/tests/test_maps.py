"""Real maps from problem files: ROS (world metres), OpenStreetMap ([lon, lat]) and MovingAI,
with the CLI's plans and the paths given back to `evaluate`."""

import json

import numpy as np
import pytest

import ksurv
from conftest import ROOT, without_timings

EXAMPLES = ROOT / "docs" / "examples"


@pytest.mark.parametrize("name", ["turtlebot3", "monaco", "den312d"])
def test_example_maps_plan_as_the_cli(cli, name):
    path = EXAMPLES / f"{name}.json"
    problem = ksurv.Problem.from_file(str(path))
    plan = problem.plan()
    code, out, err = cli("plan", path)
    assert code == 0, err
    assert without_timings(plan.to_json()) == without_timings(out)
    # What Plan.paths gives, evaluate takes back.
    again = ksurv.evaluate(problem, plan.paths)
    assert again.vertices == plan.vertices
    assert again.distribution == plan.distribution


def test_ros_paths_are_cells_and_coords_are_metres():
    problem = ksurv.Problem.from_file(EXAMPLES / "turtlebot3.json")
    plan = problem.plan(candidates=20)
    width, height = problem.grid_size
    for cells, coords in zip(plan.paths, plan.coords):
        assert cells.dtype == np.int64
        assert ((0 <= cells[:, 0]) & (cells[:, 0] < width)).all()
        assert ((0 <= cells[:, 1]) & (cells[:, 1] < height)).all()
        # World metres (y up) differ from cells (y down).
        assert np.asarray(coords).dtype == np.float64
        assert not np.array_equal(np.asarray(coords), cells.astype(float))
    # Points in world metres name their nearest cell.
    assert problem.path(np.asarray(plan.coords[0])) == plan.vertices[0]


def test_osm_paths_are_lon_lat():
    problem = ksurv.Problem.from_file(EXAMPLES / "monaco.json")
    assert problem.grid_size is None
    plan = problem.plan(candidates=20)
    lon, lat = plan.paths[0][0]
    assert plan.paths[0].dtype == np.float64
    assert 7.3 < lon < 7.5 and 43.7 < lat < 43.8  # Monaco
    assert json.loads(plan.to_json())["paths"][0]["coords"][0] == [lon, lat]
