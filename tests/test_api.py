"""The Python interface, through the README's own example."""
import contextlib
import io
import math
import re
from pathlib import Path

import numpy as np
import pytest

import rocket_sim as rs

ROOT = Path(__file__).resolve().parents[1]


def readme_example():
    text = (ROOT / "README.md").read_text()
    return re.search(r"<!-- python-api -->\n```python\n(.*?)```", text, re.S).group(1)


def test_the_readme_example_runs_and_its_numbers_hold(monkeypatch):
    monkeypatch.chdir(ROOT)
    printed = io.StringIO()
    scope = {}
    with contextlib.redirect_stdout(printed):
        exec(compile(readme_example(), "README.md", "exec"), scope)  # noqa: S102
    result, table, flights, summary = scope["result"], scope["table"], scope["flights"], scope["summary"]
    # fly() used the description's weather: the same flight as given that atmosphere explicitly.
    from rocket_sim.io.profile import load_atmosphere
    config = scope["config"]
    explicit = rs.fly(config, load_atmosphere(config.weather, config.site)).summary()
    assert result.summary()["landing_east_m"] == pytest.approx(explicit["landing_east_m"], abs=1e-9)
    assert abs(explicit["landing_east_m"]) > 10  # the forecast's wind moved it: not still air
    # Columns: the history, named, with units, in time order.
    assert table.units["z"] == "m" and table.units["thrust"] == "N" and np.all(np.diff(table["t"]) >= 0)
    assert np.max(table["z"]) == pytest.approx(result.summary()["apogee_m"], rel=1e-3)
    # The in-memory Monte Carlo: every flight, its statistics, and no directory left.
    assert flights["index"].size == 40 and summary["n"] == 40
    assert summary["landing_mean_east_m"] == pytest.approx(np.mean(flights["landing_east_m"][flights["status"] == 0]))
    assert flights.units["apogee_m"] == "m" and flights.units["flight_time_s"] == "s"
    assert math.isfinite(summary["landing_mean_east_m"]) and "apogee" in printed.getvalue()


def test_columns_to_pandas_or_a_clear_message():
    table = rs.Columns({"z": np.array([0.0, 1.0])}, {"z": "m"})
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="to_pandas\\(\\) needs pandas"):
            table.to_pandas()
    else:
        assert list(table.to_pandas().columns) == ["z [m]"]


def test_a_mapping_is_validated_like_a_file():
    from rocket_sim.io.errors import InputError
    tube = {"type": "body_tube", "length": 1.0, "radius": 0.05, "mass": 1.0}
    with pytest.raises(InputError, match=r"^<python>: components\[0\]\.colour: unknown key"):
        rs.rocket({"name": "x", "components": [dict(tube, colour="red")]})
    with pytest.raises(InputError, match=r"^<python>: motor.file: give exactly one of 'file'"):
        rs.rocket({"name": "x", "components": [tube], "motor": {"position": 0.5}})
