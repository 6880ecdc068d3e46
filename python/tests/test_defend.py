"""Problem.defend: the reverse problem of `ksurv defend`, with the same JSON (timings aside), the
defended problem and the attacker's plan on it; bad defence fields and options as ValueErrors;
Ctrl-C during a long defence."""

import _thread
import copy
import json
import pickle
import threading
import time

import numpy as np
import pytest

import ksurv

from conftest import DEMO, grid_problem_json, without_timings

HAZARD = {"p": 0.5, "lethality": {"profile": "step", "radius": 1}}


def occupancy():
    """A 7 x 5 grid with a wall in column 3, open at the top and the bottom row."""
    occ = np.zeros((5, 7), dtype=bool)
    occ[1:4, 3] = True
    return occ


def defence_file(tmp_path, budget=2, sites="all", robots=2, k=1):
    """A small problem file with a defence block, for the CLI and `from_file`."""
    spec = grid_problem_json(occupancy(), (0, 2), (6, 2), robots, k, 1.0, 0.02)
    spec["defence"] = {"budget": budget, "sites": sites, "hazard": HAZARD}
    path = tmp_path / "defence.json"
    path.write_text(json.dumps(spec))
    return path


def without_ms(report):
    """A defence report without its wall-clock fields: its phases' and the attacker's `ms`."""
    report = json.loads(report) if isinstance(report, str) else report
    for phase in report["method"]["phases"]:
        phase.pop("ms")
    report["attacker"] = without_timings(report["attacker"])
    return report


CASES = [
    ([], {}),
    (["--budget", "1", "--seed", "3"], dict(budget=1, seed=3)),
    (["-k", "2", "--search", "greedy", "--replan", "2"], dict(k=2, search="greedy", replan=2)),
    (["--search", "double-oracle", "--node-limit", "500"], dict(search="double-oracle", node_limit=500)),
]


@pytest.mark.parametrize("flags, options", CASES, ids=lambda x: " ".join(x) if isinstance(x, list) else None)
def test_the_json_of_ksurv_defend(cli, tmp_path, flags, options):
    path = defence_file(tmp_path)
    out_problem = tmp_path / "defended.json"
    svg = tmp_path / "cli.svg"
    code, out, err = cli("defend", path, *flags, "--out-problem", out_problem, "--svg", svg)
    assert code == 0, err
    d = ksurv.Problem.from_file(path).defend(**options)
    assert without_ms(d.to_json()) == without_ms(out)
    # `ksurv defend --svg` draws the undefended plan beside the attacker's; the attacker's plan
    # alone draws as `ksurv render` draws it on the defended problem.
    assert svg.read_text().startswith("<svg")
    plan_file = tmp_path / "attacker.json"
    plan_file.write_text(d.plan.to_json())
    alone = tmp_path / "attacker.svg"
    code, _, err = cli("render", out_problem, plan_file, "--svg", alone)
    assert code == 0, err
    assert d.plan.svg() == alone.read_text()
    assert d.to_dict() == json.loads(d.to_json())
    # The defended problem is the one `--out-problem` writes, and the attacker's plan is
    # `ksurv plan` on it, bit for bit.
    assert ksurv.Problem.from_file(out_problem) == d.problem
    code, plan_out, err = cli("plan", out_problem, "--seed", str(options.get("seed", 1)))
    assert code == 0, err
    assert without_timings(d.plan.to_json()) == without_timings(plan_out)
    assert d.plan.problem == d.problem
    assert d.plan.survivability == d.attacker_survivability
    assert d.attacker_survivability <= d.undefended_survivability


def test_the_figures_and_the_defended_problem(tmp_path):
    d = ksurv.Problem.from_file(defence_file(tmp_path)).defend()
    report = json.loads(d.to_json())
    assert d.budget == report["budget"] == 2
    assert d.sites == report["sites"] and len(d.sites) == 2
    assert d.problem.vertices[d.vertices].tolist() == d.sites
    assert d.attacker_upper_bound == report["attacker_upper_bound"]
    assert d.undefended_survivability == report["undefended_survivability"]
    assert d.optimal == report["optimal"] and d.stopped_early is False
    assert d.baselines == report["baselines"]
    assert sorted(d.baselines) == ["plan-routes", "random", "shortest-path"]
    # On this tiny map the exhaustive search proves the optimum, and the attacker's plan is
    # no better than the baselines allow.
    assert d.optimal and d.attacker_upper_bound == pytest.approx(d.attacker_survivability)
    for b in d.baselines.values():
        assert d.attacker_survivability <= b["attacker_survivability"] + 1e-12
    # The defended problem evaluates the attacker's paths to the reported figures.
    assert d.problem.evaluate(d.plan).survivability == d.attacker_survivability
    assert "Defence budget = 2, 2 sites" in repr(d)


def test_a_problem_built_in_code_equals_its_file(tmp_path):
    path = defence_file(tmp_path, sites=[[1, 0], [2, 0], [4, 4], [5, 4]])
    from_file = ksurv.Problem.from_file(path).defend()
    code = ksurv.Problem.grid(occupancy(), (0, 2), (6, 2), robots=2, radius=1.0, p=0.02)
    sites = np.array([[1, 0], [2, 0], [4, 4], [5, 4]])
    in_code = code.defend(budget=2, sites=sites, **HAZARD)
    assert without_ms(in_code.to_json()) == without_ms(from_file.to_json())
    assert in_code.problem == from_file.problem
    # The call's fields take the place of the file's block.
    other = ksurv.Problem.from_file(path).defend(budget=1, sites="all", p=0.9)
    assert other.budget == 1 and len(other.sites) == 1
    assert json.loads(other.problem.plan().to_json()) != json.loads(from_file.plan.to_json())


def test_a_defence_is_a_value(tmp_path):
    d = ksurv.Problem.from_file(defence_file(tmp_path)).defend()
    back = pickle.loads(pickle.dumps(d))
    assert back == d and back.to_json() == d.to_json()
    assert back.problem == d.problem and back.plan == d.plan
    assert pickle.loads(pickle.dumps(d.problem)) == d.problem
    assert pickle.loads(pickle.dumps(d.plan)) == d.plan
    assert copy.deepcopy(d) == d
    # The defended problem plans as the attacker did, after a round trip too.
    again = pickle.loads(pickle.dumps(d.problem)).plan()
    assert without_timings(again.to_json()) == without_timings(d.plan.to_json())
    assert d != ksurv.Problem.from_file(defence_file(tmp_path, budget=1)).defend()


GRID = ksurv.Problem.grid(occupancy(), (0, 2), (6, 2), robots=2, radius=1.0, p=0.02)
GOOD = dict(budget=1, **HAZARD)

BAD = [
    (dict(HAZARD), "<options>: budget: missing: the problem has no defence block, so give budget=B"),
    (dict(budget=2, lethality=HAZARD["lethality"]), "<options>: p: missing: the problem has no defence block, so give p=P"),
    (dict(budget=2, p=0.5), '<options>: lethality: missing: the problem has no defence block, so give lethality={"profile": "step", "radius": R}'),
    (dict(GOOD, budget=0), "<options>: budget: must be at least 1"),
    (dict(GOOD, budget=-1), "<options>: budget: -1 is not a non-negative integer"),
    (dict(GOOD, budget=1.5), "<options>: budget: 1.5 is not a non-negative integer"),
    (dict(GOOD, sites="some"), '<options>: sites: must be "all" or a list of vertices, got `some`'),
    (dict(GOOD, sites=[]), '<options>: sites: must name at least one site (or be "all")'),
    (dict(GOOD, sites=[(1, 0), (2, 0), (1, 0)]), "<options>: sites[2]: vertex 1 is already site [0]"),
    (dict(GOOD, sites=[(3, 2)]), "<options>: sites[0]: "),
    (dict(GOOD, sites=[(70, 0)]), "<options>: sites[0]: "),
    (dict(GOOD, p=1.5), "<options>: p: probability 1.5 is outside [0, 1]"),
    (dict(GOOD, p="x"), "<options>: p: 'x' is not a number"),
    (dict(GOOD, lethality={"profile": "nope"}), "<options>: lethality"),
    (dict(GOOD, lethality=3), "<options>: lethality: must be a JSON object"),
    (dict(GOOD, k=3), "<options>: k: k = 3 is outside 1..2"),
    (dict(GOOD, seed=-1), "<options>: seed: -1 is not a non-negative integer"),
    (dict(GOOD, time_limit=-1), "<options>: time_limit: "),
    (dict(GOOD, attacker_time_limit="soon"), "<options>: attacker_time_limit: 'soon' is not a number"),
    (dict(GOOD, node_limit=-5), "<options>: node_limit: -5 is not a non-negative integer"),
    (dict(GOOD, replan=0), "<options>: replan: must be at least 1"),
    (dict(GOOD, search="best"), "<options>: search: unknown search `best` (expected one of: auto, greedy, double-oracle, exhaustive)"),
]


@pytest.mark.parametrize("options, message", BAD, ids=[m.split(": ")[1] for _, m in BAD])
def test_bad_defence_fields_and_options(options, message):
    with pytest.raises(ValueError) as e:
        GRID.defend(**options)
    assert str(e.value).startswith(message), str(e.value)
    assert "--" not in str(e.value)


def test_a_string_option_of_another_type_is_a_type_error():
    with pytest.raises(TypeError):
        GRID.defend(search=3, **GOOD)


def test_a_bad_defence_block_names_the_file(tmp_path):
    path = defence_file(tmp_path, budget=0)
    with pytest.raises(ValueError) as e:
        ksurv.Problem.from_file(path)
    assert str(e.value) == f"{path}: defence.budget: must be at least 1"
    with pytest.raises(ValueError) as e:
        ksurv.Problem.from_file(defence_file(tmp_path, sites=[[3, 2]]))
    assert str(e.value).startswith(f"{path}: defence.sites[0]: ")


def test_a_search_beyond_its_limit_names_the_problem():
    # Every placement of 3 of the demo's ~2400 sites: far past the exhaustive search's limit.
    problem = ksurv.Problem.from_file(DEMO)
    with pytest.raises(ValueError) as e:
        problem.defend(budget=3, search="exhaustive", **HAZARD)
    assert str(e.value).startswith(f"{DEMO}: defence: the exhaustive search would visit ")


def test_ctrl_c_interrupts_a_long_defence():
    # A SIGINT 1 s into a defence that would run for 60 s raises KeyboardInterrupt within
    # 0.5 s, and the defence itself stops: its search at once, and each plan it still reports
    # at its first progress report, so the process is idle again within seconds (about 1.3 s
    # on a busy 2-core machine).
    problem = ksurv.Problem.from_file(DEMO)
    lethality = {"profile": "step", "radius": 3}
    timer = threading.Timer(1.0, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        problem.defend(budget=6, p=0.5, lethality=lethality, time_limit=60)
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < 1.5, f"raised {elapsed - 1.0:.2f} s after the interrupt"
    interrupted = time.monotonic()
    while True:
        cpu = time.process_time()
        time.sleep(0.2)
        if time.process_time() - cpu < 0.04:
            break
        assert time.monotonic() - interrupted < 15, "the defence went on after the interrupt"
    # The package still works afterwards.
    assert problem.plan(candidates=5).survivability > 0.0
