"""Soft hazards from Python: a lethality profile, a risk array, and problem files of every
hazard model, checked against the same problems written as JSON."""

import json

import numpy as np
import pytest

import ksurv


def occupancy():
    occ = np.zeros((6, 8), dtype=bool)
    occ[2, 3:5] = True
    return occ


def test_lethality_field_equals_the_problem_file(tmp_path):
    lethality = {"profile": "linear", "radius": 2.5, "peak": 0.8}
    a = ksurv.Problem.grid(occupancy(), (0, 0), (7, 5), robots=3, k=2, p=0.05, lethality=lethality)
    rows = ["".join("@" if b else "." for b in row) for row in occupancy()]
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"map": {"grid": rows}, "traps": {"model": "disc", "p": 0.05, "lethality": lethality},
                             "robots": {"count": 3, "start": [0, 0], "goal": [7, 5]}, "k": 2}))
    b = ksurv.Problem.from_file(str(f))
    plan = a.plan()
    assert plan.survivability == pytest.approx(b.evaluate(plan.paths).survivability, abs=1e-12)


def test_risk_array_equals_the_explicit_hazards(tmp_path):
    rng = np.random.default_rng(4)
    risk = np.where(rng.random((6, 8)) < 0.3, rng.random((6, 8)) * 0.5, 0.0)
    lethality = {"profile": "exponential", "scale": 1.0, "radius": 3}
    a = ksurv.Problem.grid(occupancy(), (0, 0), (7, 5), robots=2, k=1, lethality=lethality, risk=risk)
    hazards = [{"at": [int(x), int(y)], "p": float(risk[y, x]), "lethality": lethality}
               for y in range(6) for x in range(8) if risk[y, x] > 0]
    rows = ["".join("@" if b else "." for b in row) for row in occupancy()]
    f = tmp_path / "h.json"
    f.write_text(json.dumps({"map": {"grid": rows}, "traps": {"model": "hazards", "hazards": hazards},
                             "robots": {"count": 2, "start": [0, 0], "goal": [7, 5]}, "k": 1}))
    b = ksurv.Problem.from_file(str(f))
    plan = a.plan()
    assert plan.survivability == pytest.approx(b.evaluate(plan.paths).survivability, abs=1e-12)


@pytest.mark.parametrize("kwargs, field", [
    (dict(lethality={"profile": "cone", "radius": 2}), "traps.lethality.profile"),
    (dict(lethality={"profile": "linear", "radius": 0}), "traps.lethality.radius"),
    (dict(lethality={"profile": "linear", "radius": 2}, radius=3), "traps.radius"),
    (dict(lethality="linear"), "traps.lethality"),
    (dict(risk=np.zeros((6, 8))), "traps.lethality"),
    (dict(risk=np.zeros((5, 8)), lethality={"profile": "step", "radius": 1}), "traps.risk"),
    (dict(risk=np.full((6, 8), 1.5), lethality={"profile": "step", "radius": 1}), "traps.risk[0][0]"),
    (dict(risk=np.zeros((6, 8), dtype=bool), lethality={"profile": "step", "radius": 1}), "traps.risk"),
])
def test_bad_hazard_arguments_name_their_field(kwargs, field):
    with pytest.raises(ValueError) as e:
        ksurv.Problem.grid(occupancy(), (0, 0), (7, 5), **kwargs)
    assert f"<code>: {field}:" in str(e.value)
