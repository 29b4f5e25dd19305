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


@pytest.mark.parametrize("call, kind, message", [
    (lambda rs, c: rs.fly("not a config"), TypeError, "config must be a FlightConfig"),
    (lambda rs, c: rs.montecarlo(c, n=10**10), ValueError, "n must be a whole number from 1 to 10,000,000"),
    (lambda rs, c: rs.montecarlo(c, n=0), ValueError, "n must be a whole number"),
    (lambda rs, c: rs.montecarlo(c, n=2.5), ValueError, "n must be a whole number"),
    (lambda rs, c: rs.montecarlo(c, n=2, seed=-1), ValueError, "seed must be a whole number from 0"),
    (lambda rs, c: rs.montecarlo(c, n=2, workers=0), ValueError, "workers must be a whole number from 1"),
    (lambda rs, c: rs.montecarlo(c, n=2, scenario="bogus"), ValueError, "unknown scenario 'bogus'"),
])
def test_the_api_refuses_what_cannot_be_flown_naming_it(call, kind, message):
    import rocket_sim.api as rs
    from rocket_sim.io.config import default_rocket_path, load_rocket
    with pytest.raises(kind, match=message):
        call(rs, load_rocket(default_rocket_path()))


def test_numpy_scalars_are_numbers_to_the_api():
    import numpy as np
    import yaml

    import rocket_sim.api as rs
    from rocket_sim.io.config import default_rocket_path, load_rocket
    data = yaml.safe_load(default_rocket_path().read_text())
    data["motor"]["file"] = str(default_rocket_path().parent.parent / "motors" / "Cesaroni_2765L730-P.eng")
    data["motor"]["position"] = np.float32(data["motor"]["position"])
    assert rs.rocket(data).rocket.name
    flights, summary = rs.montecarlo(load_rocket(default_rocket_path()), n=np.int32(3), seed=np.int64(4),
                                     sigmas={"c_a": np.float32(0.1)})
    assert summary["n"] == 3 and summary["seed"] == 4
