"""Hostile input as properties: every key of the shipped descriptions given every wrong kind of value,
and every file reader given every kind of file that is not what it reads, end in one InputError that
names the file (and the key), never another exception, a hang or unbounded memory."""
import math
import os
import shutil
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rocket_sim.io.errors import InputError

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "rocket_sim" / "data"
DESCRIPTIONS = [DATA / "rockets" / "paper_l730.yaml", DATA / "rockets" / "two_stage_example.yaml",
                DATA / "fleet" / "hedy" / "hedy.yaml", DATA / "fleet" / "juno3" / "juno3.yaml"]
WRONG = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12),
                  st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([1e308, -1e308, -1.0, 0.0]),
                  st.text(max_size=12), st.lists(st.integers(), max_size=3), st.dictionaries(st.text(max_size=3),
                                                                                             st.integers(), max_size=2))
DERANDOMIZED = settings(derandomize=True, database=None, deadline=None, max_examples=400,
                        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def _key_paths(node, prefix=()):
    if isinstance(node, dict):
        items = node.items()
    elif isinstance(node, list):
        items = enumerate(node)
    else:
        return
    for key, value in items:
        yield prefix + (key,)
        yield from _key_paths(value, prefix + (key,))


def _copy_beside(source, tmp):
    """The description with its files beside it in ``tmp`` (paths relative to it kept working)."""
    target = tmp / source.parent.name
    if not target.exists():
        shutil.copytree(source.parent, target, ignore=shutil.ignore_patterns("*.nc"))
        for sibling in ("motors", "weather"):
            if (source.parent.parent / sibling).exists() and not (tmp / sibling).exists():
                shutil.copytree(source.parent.parent / sibling, tmp / sibling)
    return target / source.name


PATHS = [(d, p) for d in DESCRIPTIONS for p in _key_paths(yaml.safe_load(d.read_text()))]


@DERANDOMIZED
@given(st.sampled_from(PATHS), WRONG)
def test_every_key_given_a_wrong_value_is_one_line_naming_the_file(tmp_path_factory, target, value):
    from rocket_sim.io.config import load_rocket
    source, key_path = target
    tmp = tmp_path_factory.getbasetemp() / "descriptions"
    tmp.mkdir(exist_ok=True)
    copy = _copy_beside(source, tmp)
    data = yaml.safe_load(source.read_text())
    node = data
    for key in key_path[:-1]:
        node = node[key]
    node[key_path[-1]] = value
    mutated = copy.with_name("mutated.yaml")
    mutated.write_text(yaml.safe_dump(data))
    try:
        load_rocket(mutated)
    except InputError as exc:
        assert str(exc).startswith(str(mutated)) and "\n" not in str(exc)


@pytest.mark.parametrize("value", [None, "text", [1, 2], math.nan, -1.0, 1e308, {"a": 1}])
def test_the_cli_refuses_a_wrong_value_in_one_line_with_exit_2(tmp_path, value):
    data = yaml.safe_load((DATA / "rockets" / "paper_l730.yaml").read_text())
    data["motor"]["position"] = value
    data["motor"]["file"] = str(DATA / "motors" / "Cesaroni_2765L730-P.eng")
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(data))
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "describe", str(tmp_path / "r.yaml"), "--out",
                          str(tmp_path / "o")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    assert out.stderr.strip().splitlines()[-1].startswith(f"rocket-sim: error: {tmp_path / 'r.yaml'}: motor.position")


def _readers():
    from rocket_sim.analysis.fleet import load_fleet
    from rocket_sim.io.config import load_rocket
    from rocket_sim.io.drag_curve import load_drag_curve
    from rocket_sim.io.eng import load_motor
    from rocket_sim.io.era5 import load_era5_profile
    from rocket_sim.io.logs import load_log
    from rocket_sim.io.logs.columns import load_column_map
    from rocket_sim.io.logs.gnss import load_gnss
    from rocket_sim.io.openrocket import read_ork
    from rocket_sim.io.profile import load_profile
    from rocket_sim.io.uncertainty import load_uncertainty
    from rocket_sim.io.wind_pairs import load_wind_model, read_pair_list
    noon = datetime(2022, 10, 13, 12, tzinfo=UTC)
    return {"rocket.yaml": load_rocket, "drag.csv": load_drag_curve, "motor.eng": load_motor,
            "era5.nc": lambda p: load_era5_profile(p, 39.4, -8.3, noon), "log.csv": load_log, "track.csv": load_gnss,
            "design.ork": read_ork, "profile.csv": load_profile, "uncertainty.json": load_uncertainty,
            "model.json": load_wind_model, "pairs.csv": read_pair_list, "fleet.yaml": load_fleet,
            "columns.yaml": load_column_map}


def _hostile(kind, path):
    if kind == "truncated":
        path.write_bytes(b"ts,lat")
    elif kind == "random":
        path.write_bytes(bytes(range(256)) * 64)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "nul":
        path.write_bytes(b"\0" * 4096)
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    elif kind == "loop":
        path.symlink_to(path)
    elif kind == "sparse":
        with open(path, "wb") as fh:
            fh.truncate(1 << 40)


KINDS = ("truncated", "random", "empty", "nul", "fifo", "directory", "loop", "sparse")


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", sorted(_readers()))
def test_every_reader_refuses_every_kind_of_wrong_file_in_one_line(tmp_path, name, kind):
    path = tmp_path / name
    _hostile(kind, path)
    with pytest.raises(InputError) as caught:
        _readers()[name](path)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)


@pytest.mark.parametrize("make, message", [
    (lambda h5: h5.create_dataset("z", shape=(10**4, 37, 100, 100), dtype="f4", chunks=(1, 37, 100, 100)),
     "z: holds 3,700,000,000 values"),
    (lambda h5: h5.create_dataset("u", shape=(1000,), dtype="f8", external=[("/dev/zero", 0, 8000)]),
     "u: its data are stored outside the file"),
])
def test_an_era5_file_is_read_only_as_far_as_a_profile_needs(tmp_path, make, message):
    """A 10 kB file that declares 3.7 billion values, or one whose data live in /dev/zero: refused
    before anything is read (the reader once grew to 3.3 GB on such a file)."""
    import resource

    import h5py

    from rocket_sim.io.era5 import load_era5_profile
    with h5py.File(tmp_path / "e.nc", "w") as h5:
        make(h5)
        h5.create_dataset("ignored", data=[1.0])
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(InputError, match=message):
        load_era5_profile(tmp_path / "e.nc", 39.4, -8.3, datetime(2022, 10, 13, tzinfo=UTC))
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 200_000  # kB
    assert (tmp_path / "e.nc").stat().st_size < 100_000
