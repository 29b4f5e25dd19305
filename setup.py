"""rocket_sim: an ament_python package that is also a plain pip-installable Python package.

``colcon build`` (ROS 2 Jazzy) installs the executables under lib/rocket_sim/ for ``ros2 run`` and the
data files under share/rocket_sim/; ``pip install`` puts the same console scripts on PATH.
"""
import os
import re
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "rocket_sim"
VERSION = re.search(r"<version>([^<]+)</version>", Path(__file__).with_name("package.xml").read_text()).group(1)
"""The version is package.xml's (ROS reads it there): written once."""


def tree(source, target):
    """data_files entries reproducing the directory ``source`` below share/rocket_sim/``target``
    (symbolic links followed: launch_configs/rockets is the package's embedded data)."""
    entries = []
    for folder, _, files in sorted(os.walk(source, followlinks=True)):
        if files:
            rel = Path(folder).relative_to(source)
            entries.append((str(Path("share", PACKAGE, target, rel)), sorted(str(Path(folder, f)) for f in files)))
    return entries


def package_files(folder):
    """Every file below ``PACKAGE/folder``, relative to the package, at any depth (a glob such as
    ``data/*/*`` misses data/flights/<flight>/*, which an editable install hides)."""
    root = Path(PACKAGE)
    return sorted(str(Path(d, f).relative_to(root)) for d, _, files in os.walk(root / folder) for f in files
                  if "__pycache__" not in d)


setup(
    name=PACKAGE,
    version=VERSION,
    packages=find_packages(exclude=["tests"]),
    package_data={PACKAGE: package_files("data")},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        *tree("launch_configs", "launch_configs"),
    ],
    python_requires=">=3.10",
    # rclpy and the message packages come from ROS (apt, or the ros-jazzy-* wheels of requirements.txt).
    install_requires=["numpy>=1.26", "scipy>=1.11", "numba>=0.60", "pyyaml>=6", "fluids>=1.0.25", "matplotlib>=3.7", "tqdm>=4.66",
                      "pymap3d>=3.0", "mcap>=1.1", "rosbags>=0.10", "h5py>=3.8"],
    extras_require={"dask": ["dask[distributed]>=2024.1"], "pandas": ["pandas>=2.0"],
                    "ground_station": ["foxglove-sdk>=0.30"]},
    zip_safe=False,
    maintainer="rocket_sim developers",
    maintainer_email="rocket-sim@example.org",
    description="Stochastic 6-DOF flight simulator for passively controlled high-power rockets",
    license="MIT",
    entry_points={"console_scripts": [
        f"rocket-sim = {PACKAGE}.cli:main",
        f"flight_sim = {PACKAGE}.ros.flight_sim:main",
        f"weather = {PACKAGE}.ros.weather:main",
        f"montecarlo = {PACKAGE}.ros.montecarlo:main",
        f"recorder = {PACKAGE}.ros.recorder:main",
        f"avionics_replay = {PACKAGE}.ros.avionics_replay:main",
        f"landing_predictor = {PACKAGE}.ros.landing_predictor:main",
        f"ground_station = {PACKAGE}.ros.ground_station:main",
        f"avionics_example = {PACKAGE}.ros.avionics_example:main",
    ]},
)
