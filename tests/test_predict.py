"""``rocket-sim predict``: a simulated flight's bag replayed through the live prediction (the truth known
exactly, read back by an independent reader of what was written), and bad input."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "rocket_sim" / "data"
DEMO = DATA / "rockets" / "paper_l730.yaml"
FORECAST = DATA / "weather" / "default_forecast.csv"


def run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "rocket_sim.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=900)


@pytest.fixture(scope="module")
def demo_bag(tmp_path_factory):
    pytest.importorskip("rclpy")
    out = tmp_path_factory.mktemp("bag")
    done = run_cli("fly", str(DEMO), "--wind", str(FORECAST), "--bag", str(out / "demo"), "--rate", "20", "--json",
                   cwd=out)
    assert done.returncode == 0, done.stderr
    return out / "demo", json.loads(done.stdout)


def test_predict_replays_a_bag_and_converges_on_its_landing(demo_bag, tmp_path):
    bag, summary = demo_bag
    done = run_cli("predict", str(bag), "--sim", str(DEMO), "--forecast", str(FORECAST), "--rate", "0.1", "--out",
                   str(tmp_path / "p"), "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    (replay,) = json.loads(done.stdout)  # stdout is JSON alone; the progress bar went to stderr
    assert json.loads((tmp_path / "p" / "live.json").read_text())[0]["goals"] == replay["goals"]
    assert (tmp_path / "p" / f"live_{bag.name}.png").stat().st_size > 10_000
    truth = replay["truth"]  # the bag's landing event, as fly reported it
    assert np.hypot(truth["east_m"] - summary["landing_east_m"], truth["north_m"] - summary["landing_north_m"]) < 1.0
    assert abs(truth["time_s"] - summary["flight_time_s"]) < 1.0
    rows = replay["rows"]
    assert rows[0]["phase"] == "preflight" and truth["height_m"] == 0.0
    descent = [r for r in rows if r["phase"] == "descent"]
    assert len(descent) >= 10
    # The forecast is the flight's own: the prediction from the apogee on holds the landing and closes on it.
    assert all(r["inside_2sigma"] for r in descent)
    assert descent[-1]["miss_m"] < 20.0 and descent[-1]["semi_major_2sigma_m"] < 0.1 * descent[0]["semi_major_2sigma_m"]
    assert max(r["cost_s"] for r in rows[1:]) < 1.0


def test_predict_says_what_is_missing_in_one_line(demo_bag, tmp_path):
    bag, _ = demo_bag
    no_sim = run_cli("predict", str(bag), cwd=tmp_path)
    assert no_sim.returncode == 2 and "--sim ROCKET.yaml" in no_sim.stderr and len(no_sim.stderr.splitlines()) == 1
    missing = run_cli("predict", str(tmp_path / "nothing.csv"), "--sim", str(DEMO), cwd=tmp_path)
    assert missing.returncode == 2 and "nothing.csv" in missing.stderr and "Traceback" not in missing.stderr
    log = tmp_path / "alt.csv"
    log.write_text("time,altitude\n" + "".join(f"{t / 10:.1f},{max(0.0, 50 * (t / 10 - 1) - (t / 10 - 1) ** 2):.2f}\n"
                                              for t in range(0, 600)))
    no_truth = run_cli("predict", str(log), "--sim", str(DEMO), cwd=tmp_path)
    assert no_truth.returncode == 2 and "neither a landing nor a GNSS track" in no_truth.stderr
    assert "--gnss" in no_truth.stderr and not (tmp_path / "out" / "predict" / "live.json").exists()
