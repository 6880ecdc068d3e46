"""`Problem.sample`: one realisation of the traps and each robot's fate, the one the picture of
the same seed draws."""

import json
import re

import numpy as np
import pytest

import ksurv
from conftest import walled_grid


def info(svg):
    """(trap count, robots lost) from the picture's info line."""
    text = re.search(r'<text id="info"[^>]*>([^<]*)</text>', svg).group(1)
    count = int(re.search(r"\): (\d+) traps?", text).group(1))
    lost = re.search(r"lost: ([\d, ]+)", text)
    return count, [int(x) for x in lost.group(1).split(", ")] if lost else []


@pytest.fixture(scope="module")
def demo_plan(demo):
    return demo.plan()


@pytest.mark.parametrize("seed", [1, 2, 3, 17, 123456789])
def test_sample_matches_the_picture(demo, demo_plan, seed):
    s = demo.sample(demo_plan, seed=seed)
    assert s["seed"] == seed
    assert len(s["arrived"]) == demo.n
    assert s["destroyed"] == [i for i, a in enumerate(s["arrived"]) if not a]
    assert s["survivors"] == demo.n - len(s["destroyed"])
    # The picture names the robots lost under soft hazards only; here its trap count, and
    # test_destroyed_robots_pass_within_a_trap checks the fates against the discs.
    count, _ = info(demo_plan.svg(traps_seed=seed))
    assert count == len(s["traps"])
    for t in s["traps"]:
        assert set(t) == {"at", "radius"}
        x, y = t["at"]
        assert 0 <= x < 50 and 0 <= y < 50 and t["radius"] == 5.0


def test_destroyed_robots_pass_within_a_trap(demo, demo_plan):
    # Over many seeds: a robot is lost exactly when some disc covers a cell of its path.
    lost_any = False
    for seed in range(1, 40):
        s = demo.sample(demo_plan, seed=seed)
        centres = np.array([t["at"] for t in s["traps"]]).reshape(-1, 2)
        for i, path in enumerate(demo_plan.paths):
            d = np.hypot(path[:, None, 0] - centres[None, :, 0], path[:, None, 1] - centres[None, :, 1])
            hit = bool((d <= 5.0 + 1e-9).any())
            assert hit == (not s["arrived"][i]), (seed, i)
            lost_any |= hit
    assert lost_any


def test_sample_takes_plans_evaluations_and_paths(demo, demo_plan):
    a = demo.sample(demo_plan, seed=4)
    assert demo.sample(demo_plan.evaluate(), seed=4) == a
    assert demo.sample(demo_plan.paths, seed=4) == a
    assert demo.sample(demo_plan.vertices, seed=4) == a
    assert demo.sample(demo_plan) == demo.sample(demo_plan, seed=1)
    assert demo.sample(demo_plan, seed=5) != a
    json.dumps(a)  # plain Python values


def test_the_sample_frequency_is_the_distribution():
    # Survivor counts of many realisations follow the exact distribution (a loose check).
    p = ksurv.Problem.grid(walled_grid(), (0, 4), (11, 4), robots=3, k=2, radius=1.5, p=0.05)
    plan = p.plan()
    counts = np.bincount([p.sample(plan, seed=s)["survivors"] for s in range(2000)], minlength=4)
    assert np.abs(counts / 2000 - plan.distribution).max() < 0.05


def test_sample_under_soft_hazards():
    occ = walled_grid()
    p = ksurv.Problem.grid(occ, (0, 4), (11, 4), robots=3, p=0.05,
                           lethality={"profile": "linear", "radius": 2, "peak": 0.7})
    plan = p.plan()
    seen = set()
    for seed in range(1, 30):
        s = p.sample(plan, seed=seed)
        count, lost = info(plan.svg(traps_seed=seed))
        assert (count, lost) == (len(s["traps"]), s["destroyed"])
        seen.add(s["survivors"])
        for t in s["traps"]:
            assert set(t) == {"at", "radius"}
    assert len(seen) > 1


def test_sample_on_a_graph_of_vertex_traps(tmp_path):
    # Traps of listed vertices (a problem file's `fixed` model) come as vertices and ids.
    problem = {
        "map": {"graph": {"vertices": [[0, 0], [1, 1], [1, -1], [2, 0]],
                          "edges": [[0, 1], [1, 3], [0, 2], [2, 3]]}},
        "traps": {"model": "fixed", "traps": [{"vertices": [1], "p": 0.5}, {"vertices": [2, 3], "p": 0.5}]},
        "robots": {"count": 2, "start": 0, "goal": 3},
        "k": 1,
    }
    path = tmp_path / "fixed.json"
    path.write_text(json.dumps(problem))
    p = ksurv.Problem.from_file(path)
    paths = [[0, 1, 3], [0, 2, 3]]
    kinds = set()
    for seed in range(1, 20):
        s = p.sample(paths, seed=seed)
        for t in s["traps"]:
            assert set(t) == {"vertices", "ids"}
            assert t["ids"] in ([1], [2, 3])
            assert t["vertices"] == [tuple(p.coords[v]) for v in t["ids"]]
            kinds.add(tuple(t["ids"]))
        covered = {v for t in s["traps"] for v in t["ids"]}
        assert s["arrived"] == [not (covered & set(q)) for q in paths]
    assert kinds == {(1,), (2, 3)}


@pytest.mark.parametrize(
    "paths, seed, message",
    [
        (lambda plan: plan.vertices[:1], 1, "<paths>: paths: has 1 paths, the problem has 5 robots"),
        (lambda plan: "x", 1, "<paths>: paths: must be a list of paths, one per robot"),
        (lambda plan: plan, -1, "<options>: seed: -1 is not a non-negative integer"),
        (lambda plan: [plan.vertices[0][::-1]] + plan.vertices[1:], 1, None),
    ],
)
def test_bad_samples(demo, demo_plan, paths, seed, message):
    with pytest.raises(ValueError) as e:
        demo.sample(paths(demo_plan), seed=seed)
    if message:
        assert str(e.value) == message
    else:
        assert str(e.value).startswith("<paths>: paths[0]: starts at vertex")
