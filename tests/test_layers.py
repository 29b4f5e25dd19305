"""The layers hold: each package imports only those below it, the physics has no I/O, the stochastic
layer draws no interface, and importing the library changes nothing."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "rocket_sim"
RANK = {"core": 0, "aero": 0, "flight": 1, "stochastic": 2, "io": 3, "analysis": 4, "api": 5, "cli": 6, "ros": 6}
"""Physics (core, aero) -> flight scenarios -> stochastic -> I/O -> analysis -> the API, the commands and
the ROS nodes."""
ROS_NODES = {"flight_sim", "weather", "montecarlo", "recorder", "avionics_replay", "landing_predictor", "ground_station",
             "avionics_example"}
FORBIDDEN = {
    "core": {"pathlib", "os", "io", "csv", "json", "yaml", "rclpy", "matplotlib", "tqdm", "sys", "warnings"},
    "aero": {"pathlib", "os", "io", "csv", "json", "yaml", "rclpy", "matplotlib", "tqdm", "sys"},
    "flight": {"pathlib", "os", "csv", "json", "yaml", "rclpy", "matplotlib", "tqdm", "sys"},
    "stochastic": {"pathlib", "csv", "yaml", "rclpy", "matplotlib", "tqdm", "sys"},
}
"""What a layer may not import: the physics no file I/O nor interface; the stochastic layer writes
through sinks and reports progress through callbacks."""


def _imports():
    """(layer, module file, line, imported module) of every import in the package, local ones too."""
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).parts
        layer = parts[0].removesuffix(".py")
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    yield layer, path, node.lineno, alias.name
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                yield layer, path, node.lineno, node.module


def test_the_walk_sees_the_package():
    assert sum(1 for _ in _imports()) > 500


def test_each_layer_imports_only_those_below_it():
    wrong = []
    for layer, path, line, module in _imports():
        parts = module.split(".")
        if parts[0] != "rocket_sim" or len(parts) < 2 or layer not in RANK:
            continue
        target = parts[1]
        where = f"{path.relative_to(PACKAGE)}:{line} imports {module}"
        if target in RANK and RANK[target] > RANK[layer]:
            wrong.append(where)
        elif {layer, target} == {"cli", "ros"} and (target == "cli" or parts[2:3] and parts[2] in ROS_NODES):
            wrong.append(where)  # the commands use the ROS bag writers, never a node; a node never a command
    assert not wrong, wrong


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_the_lower_layers_do_no_io_and_draw_no_interface(layer):
    found = [f"{path.relative_to(PACKAGE)}:{line} imports {module}" for lay, path, line, module in _imports()
             if lay == layer and module.split(".")[0] in FORBIDDEN[layer]]
    assert not found, found


def test_importing_the_library_changes_nothing(tmp_path):
    """No file written, numba's cache directory, matplotlib's backend and Python's warning display
    left as they were: the CLI and the nodes configure, the library does not."""
    code = (
        "import warnings, numba, matplotlib\n"
        "shown, backend, cache = warnings.showwarning, matplotlib.get_backend(), numba.config.CACHE_DIR\n"
        "import rocket_sim, rocket_sim.api, rocket_sim.io.plots, rocket_sim.io.errors, rocket_sim.analysis.compare\n"
        "assert warnings.showwarning is shown, 'warnings.showwarning replaced'\n"
        "assert matplotlib.get_backend() == backend, 'backend switched'\n"
        "assert numba.config.CACHE_DIR == cache, 'numba cache directory set'\n")
    home = tmp_path / "home"
    home.mkdir()
    # matplotlib keeps its own font cache: given its own directory, so that HOME shows only ours.
    env = {"HOME": str(home), "PATH": "/usr/bin:/bin", "MPLCONFIGDIR": str(tmp_path / "matplotlib"),
           "PYTHONPATH": str(PACKAGE.parent)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert not any(home.rglob("*")) and sorted(p.name for p in tmp_path.iterdir()) == ["home", "matplotlib"]


@pytest.mark.parametrize("program", ["rocket_sim.cli", "rocket_sim.ros"])
def test_the_cli_and_the_nodes_choose_the_kernel_cache_before_any_kernel(tmp_path, program):
    """numba fixes a kernel's cache when it is decorated: the program must choose it first, keyed by the
    sources (rocket_sim.kernel_cache), or an edited callee could run from a stale cache."""
    code = (f"import numba, sys, {program}\n"
            "from rocket_sim.kernel_cache import configure\n"
            "assert numba.config.CACHE_DIR == configure(), numba.config.CACHE_DIR\n"
            "import rocket_sim.core.rkf45 as k\n"
            "assert str(k.integrate._cache._cache_path).startswith(numba.config.CACHE_DIR), k.integrate._cache._cache_path\n")
    env = {"HOME": str(tmp_path), "PATH": "/usr/bin:/bin", "MPLCONFIGDIR": str(tmp_path / "mpl"),
           "PYTHONPATH": str(PACKAGE.parent)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path,
                         timeout=120)
    assert out.returncode == 0, out.stderr
