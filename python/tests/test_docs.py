"""The runtime documentation: a numpydoc docstring on every public function, method and class,
text signatures with the real defaults, no references to files a user does not have, examples
that run (doctest over the module's docstrings), and stubs that agree with the runtime
(mypy's stubtest, when mypy is installed)."""

import doctest
import importlib.util
import inspect
import os
import pathlib
import re
import subprocess
import sys

import pytest

import ksurv

HERE = pathlib.Path(__file__).resolve().parent
PACKAGE = HERE.parent
CLASSES = [ksurv.Problem, ksurv.Plan, ksurv.Evaluation, ksurv.Defence]

# Every public callable and its signature as `inspect.signature` shows it (from
# `__text_signature__`): the defaults are the real ones (a `None` default is one whose
# meaning depends on other arguments, documented in the docstring).
SIGNATURES = {
    "evaluate": "(problem, paths, k=None, method='exact', samples=None, seed=None, *, return_samples=False)",
    "Problem.from_file": "(path, k=None)",
    "Problem.grid": "(occupancy, start, goal, robots=5, k=1, radius=None, p=None, neighborhood=4, *, model='disc', lethality=None, risk=None, label=None, threshold=None)",
    "Problem.graph": "(vertices, edges, start, goal, robots=5, k=1, radius=None, p=0.004, *, model='disc', lethality=None, label=None)",
    "Problem.path": "(self, /, vertices)",
    "Problem.from_networkx": "(G, start, goal, *, pos='pos', weight='weight', robots=5, k=1, radius=None, p=0.004, model='disc', lethality=None, label=None)",
    "Problem.from_rustworkx": "(G, start, goal, *, pos='pos', weight='weight', robots=5, k=1, radius=None, p=0.004, model='disc', lethality=None, label=None)",
    "Problem.plan": "(self, /, k=None, seed=1, candidates=100, local_maxima=3, generate='penalty', select='first-n', improve='joint', method='heuristic', time_limit=None, *, penalty_factor=2.0, window=24, max_routes=12, node_limit=None)",
    "Problem.evaluate": "(self, /, paths, k=None, method='exact', samples=None, seed=None, *, return_samples=False)",
    "Problem.sample": "(self, /, paths, seed=1)",
    "Problem.defend": "(self, /, budget=None, sites=None, p=None, lethality=None, *, k=None, seed=1, time_limit=None, attacker_time_limit=None, node_limit=None, replan=4, search='auto')",
    "Plan.to_json": "(self, /)",
    "Plan.to_dict": "(self, /)",
    "Plan.svg": "(self, /, traps_seed=1)",
    "Plan.render_svg": "(self, /, path, traps_seed=1)",
    "Plan.render_png": "(self, /, path=None, traps_seed=1)",
    "Plan._repr_svg_": "(self, /)",
    "Plan.evaluate": "(self, /, k=None, method='exact', samples=None, seed=None, *, return_samples=False)",
    "Evaluation.to_json": "(self, /)",
    "Evaluation.to_dict": "(self, /)",
    "Defence.to_json": "(self, /)",
    "Defence.to_dict": "(self, /)",
}


def callables():
    """(name, object) of every public function and method, and `Plan._repr_svg_`."""
    yield "evaluate", ksurv.evaluate
    for cls in CLASSES:
        for name, raw in vars(cls).items():
            if name.startswith("__") or (name.startswith("_") and name != "_repr_svg_"):
                continue
            if inspect.isgetsetdescriptor(raw) or isinstance(raw, property):
                continue
            yield f"{cls.__name__}.{name}", getattr(cls, name)


def properties():
    for cls in CLASSES:
        for name, raw in vars(cls).items():
            if not name.startswith("_") and inspect.isgetsetdescriptor(raw):
                yield f"{cls.__name__}.{name}", raw


def docstrings():
    """(name, docstring) of the module, its classes, functions, methods and properties."""
    yield "ksurv", ksurv.__doc__
    for cls in CLASSES:
        yield cls.__name__, cls.__doc__
    yield from ((name, obj.__doc__) for name, obj in callables())
    yield from ((name, obj.__doc__) for name, obj in properties())


CALLABLES = dict(callables())
DOCS = dict(docstrings())


def sections(doc):
    """The numpydoc sections of a docstring: {title: body}."""
    lines = inspect.cleandoc(doc).splitlines()
    out, title = {}, None
    for i, line in enumerate(lines):
        if i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1]) and line.strip():
            title = line.strip()
            out[title] = []
        elif title and not re.fullmatch(r"-{3,}", line):
            out[title].append(line)
    return {t: "\n".join(body) for t, body in out.items()}


def test_every_callable_is_listed():
    assert sorted(CALLABLES) == sorted(SIGNATURES)


@pytest.mark.parametrize("name", sorted(SIGNATURES))
def test_text_signature_has_the_real_defaults(name):
    obj = CALLABLES[name]
    assert obj.__text_signature__, name
    assert str(inspect.signature(obj)) == SIGNATURES[name]


@pytest.mark.parametrize("name", sorted(SIGNATURES))
def test_numpydoc_sections(name):
    doc = CALLABLES[name].__doc__
    assert doc and not doc.startswith("\n"), f"{name} has no summary line"
    found = sections(doc)
    params = [
        p for p in inspect.signature(CALLABLES[name]).parameters.values() if p.name != "self"
    ]
    expected = (["Parameters"] if params else []) + ["Returns", "Raises", "Examples"]
    assert list(found) == expected, name
    if params:
        # Each parameter has its entry, `name : type` (or `a, b : type` for a pair).
        entries = set()
        for line in found["Parameters"].splitlines():
            m = re.match(r"^(\w+(?:, \w+)*) : \S", line)
            if m:
                entries.update(m.group(1).split(", "))
        assert entries == {p.name for p in params}, name
    assert ">>> " in found["Examples"], name


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_classes_have_a_summary_and_examples(cls):
    assert cls.__doc__.splitlines()[0].strip()
    assert list(sections(cls.__doc__)) == ["Examples"]


def test_module_docstring():
    assert ksurv.__doc__.startswith("ksurv: ")
    assert "Examples" in sections(ksurv.__doc__)


@pytest.mark.parametrize("name", sorted(n for n, _ in properties()))
def test_properties_say_their_type(name):
    # numpydoc's form for attributes: `type: summary`.
    doc = DOCS[name]
    assert re.match(r"^[\w. ()]+(?:, [\w. ()]+)*: \S", doc), f"{name}: {doc!r}"


@pytest.mark.parametrize("name", sorted(DOCS))
def test_no_references_to_files_a_user_lacks(name):
    doc = DOCS[name]
    for word in ("SPEC", "docs/", ".md", "crate::", "ksurv.pyi", "[`"):
        assert word not in doc, f"{name} mentions {word!r}"


EXAMPLES = sorted(n for n, d in DOCS.items() if ">>> " in d)


@pytest.mark.parametrize("name", EXAMPLES)
def test_examples_run(name, tmp_path, monkeypatch):
    for library in ("networkx", "rustworkx"):
        if f"import {library}" in DOCS[name]:
            pytest.importorskip(library)
    monkeypatch.chdir(tmp_path)
    test = doctest.DocTestParser().get_doctest(DOCS[name], {}, f"ksurv.{name}", None, 0)
    output = []
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    result = runner.run(test, out=output.append)
    assert result.failed == 0, "".join(output)
    assert result.attempted > 0


def test_every_function_method_and_class_has_examples():
    wanted = {"ksurv", *(c.__name__ for c in CLASSES), *SIGNATURES}
    assert wanted <= set(EXAMPLES)


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed")
def test_stubs_agree_with_the_runtime(tmp_path):
    # The stubs of this checkout (python/ksurv.pyi, which the wheel ships as
    # ksurv/__init__.pyi), found first on MYPYPATH, against the installed module.
    (tmp_path / "stubs" / "ksurv").mkdir(parents=True)
    (tmp_path / "stubs" / "ksurv" / "__init__.pyi").write_text((PACKAGE / "ksurv.pyi").read_text())
    (tmp_path / "mypy.ini").write_text("[mypy]\n")
    allowlist = PACKAGE / "stubtest-allowlist.txt"
    p = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "ksurv", "--allowlist", str(allowlist),
         "--mypy-config-file", str(tmp_path / "mypy.ini")],
        capture_output=True, text=True, cwd=tmp_path,
        env={**os.environ, "MYPYPATH": str(tmp_path / "stubs")},
    )
    assert p.returncode == 0, p.stdout + p.stderr
