"""The generated stubs (.pyi) are valid Python, declare exactly the module's public names (and
each class's members), and the copies in python/mobimo/ are the generated ones (they are what
editors read from a source checkout; regenerate with python/generate_stubs.py)."""
import ast
import importlib
import inspect
import pathlib

import pytest

import mobimo
from conftest import SOURCE

SUBMODULES = ("core", "collision", "scene", "world", "plan", "imitation", "motor", "reach", "assist",
              "control", "nav", "manip", "bci")
BUILT = pathlib.Path(mobimo.__file__).parent


def declared(tree):
    names = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = None
        elif isinstance(node, ast.AnnAssign):
            names[node.target.id] = None
    return names


@pytest.mark.parametrize("name", SUBMODULES)
def test_stub_declares_the_module_names(name):
    module = getattr(mobimo, name)
    tree = ast.parse((BUILT / f"{name}.pyi").read_text())
    stub = declared(tree)
    public = {k for k in vars(module) if not k.startswith("_")}
    assert set(stub) == public
    for key in public:
        value = getattr(module, key)
        if inspect.isclass(value):
            members = {k for k in value.__dict__ if not k.startswith("_")}
            members -= set(getattr(value, "__members__", {}))
            assert members <= stub[key], (key, members - stub[key])
            # constructors are declared with their arguments
            if "__init__" in value.__dict__:
                assert "__init__" in stub[key], key


@pytest.mark.parametrize("name", SUBMODULES)
def test_checked_in_stubs_are_the_generated_ones(name):
    checked_in = SOURCE / "python" / "mobimo" / f"{name}.pyi"
    assert checked_in.read_text() == (BUILT / f"{name}.pyi").read_text(), (
        f"python/mobimo/{name}.pyi is stale: copy it from the build (python/generate_stubs.py)")


def test_stubs_carry_signatures_and_docstrings():
    text = (BUILT / "core.pyi").read_text()
    assert "def frame_pose(self, q: numpy.ndarray, frame: str) -> numpy.ndarray:" in text
    assert "World pose (4x4) of a frame at configuration q" in text
    assert "def nq(self) -> int:" in text


def test_submodules_import_by_name():
    for name in SUBMODULES:
        assert importlib.import_module(f"mobimo.{name}") is getattr(mobimo, name)
    from mobimo.core import Model  # noqa: F401
