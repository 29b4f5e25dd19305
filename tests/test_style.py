"""The code keeps the project's ruff settings (pyproject.toml), and its public functions say their types."""
import ast
import importlib
import shutil
import subprocess
import sys
import typing
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_ruff_finds_nothing():
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (requirements.txt pins it)")
    out = subprocess.run([ruff, "check", "rocket_sim", "tests"], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


MYPY_CLEAN = ("rocket_sim/aero", "rocket_sim/analysis", "rocket_sim/cli")
"""The packages mypy passes (pyproject.toml's settings); a change that breaks one fails here. The
kernels (core, flight, stochastic), io and ros are not there yet."""


def test_mypy_passes_on_the_packages_that_pass_it():
    mypy = shutil.which("mypy", path=str(Path(sys.executable).parent)) or shutil.which("mypy")
    if mypy is None:
        pytest.skip("mypy is not installed (requirements.txt pins it)")
    out = subprocess.run([mypy, *MYPY_CLEAN], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr


def _public_functions():
    """(module name, qualified name, def node) of every public function and public method of a public
    class that Python runs; the compiled kernels (numba's njit and overload) take no annotations."""
    for path in sorted((ROOT / "rocket_sim").rglob("*.py")):
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        tree = ast.parse(path.read_text())
        for node in tree.body:
            if isinstance(node, ast.FunctionDef):
                found = [(node.name, node)]
            elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                found = [(f"{node.name}.{n.name}", n) for n in node.body if isinstance(n, ast.FunctionDef)]
            else:
                continue
            for name, fn in found:
                compiled = any(tag in ast.unparse(d) for d in fn.decorator_list for tag in ("njit", "overload"))
                if not fn.name.startswith("_") and not compiled:
                    yield module, name, fn


def test_public_functions_have_type_hints_that_resolve():
    functions = list(_public_functions())
    assert len(functions) > 300  # the walk finds the package's functions
    missing, unresolved = [], []
    for module, name, fn in functions:
        args = [a for a in fn.args.posonlyargs + fn.args.args + fn.args.kwonlyargs if a.arg not in ("self", "cls")]
        if fn.returns is None or any(a.annotation is None for a in args):
            missing.append(f"{module}.{name}")
            continue
        try:
            target = importlib.import_module(module)
        except ImportError:  # a ROS node's module without rclpy
            continue
        for part in name.split("."):
            target = getattr(target, part)
        target = getattr(target, "fget", None) or getattr(target, "func", None) or target
        try:
            typing.get_type_hints(getattr(target, "__func__", target))
        except NameError as exc:
            unresolved.append(f"{module}.{name}: {exc}")
    assert not missing, f"public functions without type hints: {missing}"
    # pandas is optional: Columns.to_pandas names it for type checkers only.
    assert unresolved == ["rocket_sim.api.Columns.to_pandas: name 'pandas' is not defined"], unresolved
