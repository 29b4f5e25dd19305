"""The package manifests say what the code needs: every ROS package rocket_sim imports is declared in
package.xml (so colcon builds rocket_sim_msgs first and rosdep installs the rest), every library has
its rosdep key, and setup.py installs the libraries pip can."""
import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Import name -> (rosdep key, pip requirement name or None for ROS-provided).
LIBRARIES = {
    "numpy": ("python3-numpy", "numpy"), "scipy": ("python3-scipy", "scipy"), "yaml": ("python3-yaml", "pyyaml"),
    "matplotlib": ("python3-matplotlib", "matplotlib"), "pymap3d": ("python3-pymap3d", "pymap3d"),
    "tqdm": ("python3-tqdm", "tqdm"), "numba": ("python3-numba", "numba"), "mcap": ("python3-mcap", "mcap"),
    "rosbags": ("python3-rosbags-pip", "rosbags"), "h5py": ("python3-h5py", "h5py"),
    # No rosdep key: installed with pip, as the README says.
    "fluids": (None, "fluids"),
    # Optional (rocket-sim montecarlo --scheduler; Columns.to_pandas; the ground_station node's Foxglove
    # WebSocket, `pip install foxglove-sdk`), extras of setup.py.
    "dask": (None, None),
    "pandas": (None, None),
    "foxglove": (None, None),
}


def declared(path):
    root = ET.parse(path).getroot()
    return {e.text.strip() for tag in ("depend", "exec_depend", "build_depend", "build_export_depend", "buildtool_depend")
            for e in root.iter(tag)}


def imported_modules():
    names = set()
    for path in (ROOT / "rocket_sim").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names - {"rocket_sim"} - set(sys.stdlib_module_names)


def is_ros_package(name):
    """An ament package: it has a share/<name>/package.xml on a ROS install or beside the wheels."""
    try:
        from ament_index_python.packages import get_package_share_directory
        if (Path(get_package_share_directory(name)) / "package.xml").exists():
            return True
    except (ImportError, LookupError, ValueError, OSError):
        pass
    return (Path(sys.prefix) / "share" / name / "package.xml").exists() or name == "rocket_sim_msgs"


def test_every_imported_ros_package_and_library_is_declared():
    deps = declared(ROOT / "package.xml")
    modules = imported_modules()
    ros = {m for m in modules if m not in LIBRARIES and is_ros_package(m)}
    unknown = modules - ros - set(LIBRARIES)
    assert not unknown, f"imported but neither a ROS package nor in LIBRARIES: {sorted(unknown)}"
    assert {"rclpy", "rocket_sim_msgs", "std_msgs", "geometry_msgs", "sensor_msgs"} <= ros  # the check sees them
    assert not ros - deps, f"ROS packages imported but not in package.xml: {sorted(ros - deps)}"
    keys = {LIBRARIES[m][0] for m in modules & set(LIBRARIES)} - {None}
    assert not keys - deps, f"rosdep keys missing from package.xml: {sorted(keys - deps)}"
    # rclpy's action server needs action_msgs at run time, though no module names it.
    assert "action_msgs" in deps
    # Built before rocket_sim by colcon: a build dependency, not only a run one.
    root = ET.parse(ROOT / "package.xml").getroot()
    assert "rocket_sim_msgs" in {e.text for e in root.iter("depend")} | {e.text for e in root.iter("build_depend")}


def test_setup_installs_every_library_pip_can():
    tree = ast.parse((ROOT / "setup.py").read_text())
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "setup")
    requires = next(k.value for k in call.keywords if k.arg == "install_requires")
    names = {ast.literal_eval(e).split(">")[0].split("=")[0].split("<")[0].lower() for e in requires.elts}
    needed = {LIBRARIES[m][1] for m in imported_modules() & set(LIBRARIES)} - {None}
    assert not needed - names, f"missing from setup.py install_requires: {sorted(needed - names)}"


def test_interface_package_declares_what_its_actions_and_services_need():
    deps = declared(ROOT / "msg_defs" / "package.xml")
    assert list((ROOT / "msg_defs" / "action").glob("*.action")) and "action_msgs" in deps
    assert list((ROOT / "msg_defs" / "srv").glob("*.srv")) and "service_msgs" in deps
    assert {"rosidl_default_generators", "rosidl_default_runtime", "std_msgs", "geometry_msgs"} <= deps


def test_the_version_is_written_once_in_package_xml():
    """setup.py reads package.xml's version, and the installed package reports it."""
    import re

    import rocket_sim
    written = re.search(r"<version>([^<]+)</version>", (ROOT / "package.xml").read_text()).group(1)
    assert rocket_sim.__version__ == written
    assert all(written not in (ROOT / f).read_text() for f in ("setup.py", "rocket_sim/__init__.py"))
