"""The installed package: its stubs, its marker and its names."""

import importlib.util
import pathlib

import ksurv


def test_names():
    for name in ("Problem", "Plan", "Evaluation", "evaluate", "__version__"):
        assert hasattr(ksurv, name), name
    assert ksurv.__version__ == "0.1.0"


def test_stubs_and_py_typed_are_installed():
    spec = importlib.util.find_spec("ksurv")
    package = pathlib.Path(spec.origin).parent
    assert (package / "py.typed").is_file()
    stubs = (package / "__init__.pyi").read_text()
    for name in ("class Problem", "class Plan", "class Evaluation", "def evaluate"):
        assert name in stubs, name


def test_stubs_name_every_public_method():
    stubs = (pathlib.Path(__file__).parents[1] / "ksurv.pyi").read_text()
    for cls in (ksurv.Problem, ksurv.Plan, ksurv.Evaluation):
        for name in dir(cls):
            if not name.startswith("_"):
                assert f"def {name}(" in stubs, f"{cls.__name__}.{name} is not in ksurv.pyi"


def test_the_extension_uses_the_stable_abi():
    # Built with PyO3's abi3-py39: one module (`ksurv.abi3.so`, a `cp39-abi3` wheel) for
    # CPython 3.9 and later, not one per Python version (`ksurv.cpython-311-....so`).
    origin = importlib.util.find_spec("ksurv.ksurv").origin
    name = pathlib.Path(origin).name
    assert name.endswith((".abi3.so", ".pyd")), name
