"""Occupancy thresholds: `Problem.grid(..., threshold=t)` blocks the cells greater than t, and
takes floats then; without one, today's rule (bools, or integers with non-zero blocked)."""

import pickle

import numpy as np
import pytest

import ksurv
from conftest import walled_grid


def probabilities():
    """walled_grid as occupancy probabilities: 0.9 on the wall, 0.5 on one cell, noise elsewhere."""
    rng = np.random.default_rng(3)
    occ = rng.uniform(0, 0.3, size=walled_grid().shape)
    occ[walled_grid()] = 0.9
    occ[0, 3] = 0.5
    return occ


@pytest.mark.parametrize("threshold, blocked_at_half", [(0.5, False), (0.49, True), (0.65, False)])
def test_float_cells_above_the_threshold_are_blocked(threshold, blocked_at_half):
    occ = probabilities()
    p = ksurv.Problem.grid(occ, (0, 4), (11, 4), robots=2, radius=1, p=0.05, threshold=threshold)
    assert p.occupancy.tolist() == (occ > threshold).tolist()
    assert bool(p.occupancy[0, 3]) == blocked_at_half
    same = ksurv.Problem.grid(occ > threshold, (0, 4), (11, 4), robots=2, radius=1, p=0.05)
    assert p.plan().to_json() .count("\n") > 0
    assert p.plan().vertices == same.plan().vertices
    assert p.plan().survivability == same.plan().survivability


def test_integer_images_with_a_threshold():
    image = np.where(walled_grid(), 255, 0).astype(np.uint8)
    image[0, 3] = 100  # grey: free below 127, blocked under the rule without a threshold
    with_t = ksurv.Problem.grid(image, (0, 4), (11, 4), threshold=127)
    without = ksurv.Problem.grid(image, (0, 4), (11, 4))
    assert with_t.occupancy.tolist() == (image > 127).tolist()
    assert not with_t.occupancy[0, 3] and without.occupancy[0, 3]
    assert with_t.num_vertices == without.num_vertices + 1
    # Signed integers and bools compare too.
    signed = np.where(walled_grid(), 100, -1).astype(np.int16)  # ROS: -1 unknown, 100 occupied
    assert ksurv.Problem.grid(signed, (0, 4), (11, 4), threshold=50).occupancy.tolist() == walled_grid().tolist()
    assert ksurv.Problem.grid(walled_grid(), (0, 4), (11, 4), threshold=0.5).occupancy.tolist() == walled_grid().tolist()


def test_threshold_is_kept_by_pickles():
    occ = probabilities()
    p = ksurv.Problem.grid(occ, (0, 4), (11, 4), robots=2, radius=1, p=0.05, threshold=0.49)
    q = pickle.loads(pickle.dumps(p))
    assert q.occupancy.tolist() == p.occupancy.tolist()
    assert q.plan().survivability == p.plan().survivability


@pytest.mark.parametrize(
    "occupancy, threshold, message",
    [
        (np.zeros((3, 3)), None, "<code>: occupancy: must be a 2-D numpy array of bools or integers (True or non-zero = blocked, indexed [y, x]), got a float64 array of shape (3, 3); for floats give threshold= (cells above it are blocked)"),
        (np.zeros(9), 0.5, "<code>: occupancy: must be a 2-D numpy array of bools, integers or floats (blocked where greater than threshold, indexed [y, x]), got a float64 array of shape (9,)"),
        (np.array([[0.0, np.nan, 0.0]]), 0.5, "<code>: occupancy: cell [1, 0] is NaN; with a threshold every cell is a number"),
        (np.zeros((1, 3)), float("nan"), "<code>: threshold: NaN is not a number to compare the cells with"),
        (np.zeros((1, 3)), "high", "<code>: threshold: 'high' is not a number"),
        (np.zeros((1, 3)), True, "<code>: threshold: True is not a number"),
        (np.array([["a", "b", "c"]]), 0.5, "<code>: occupancy: must be a 2-D numpy array of bools, integers or floats (blocked where greater than threshold, indexed [y, x]), got a <U1 array of shape (1, 3)"),
    ],
)
def test_bad_thresholds_and_cells(occupancy, threshold, message):
    with pytest.raises(ValueError) as e:
        ksurv.Problem.grid(occupancy, (0, 0), (2, 0), threshold=threshold)
    assert str(e.value) == message
