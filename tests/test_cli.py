"""The rocket-sim command as a user runs it, results read back with independent readers."""
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rocket_sim.cli", *args], capture_output=True, text=True,
                          cwd=cwd or ROOT, timeout=120)


def test_fly_json_has_the_documented_keys():
    out = run("fly", "launch_configs/rockets/paper_l730.yaml", "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    events = {e["name"]: e for e in summary["events"]}
    assert summary["events"][0]["name"] == "liftoff" and summary["events"][-1]["name"] == "landed"
    # The summary's figures are its own events' (located by the integrator), not a second estimate.
    assert summary["apogee_m"] == pytest.approx(events["apogee"]["position"][2], abs=1e-6)
    assert summary["time_to_apogee_s"] == pytest.approx(events["apogee"]["t"], abs=1e-9)
    assert summary["flight_time_s"] == pytest.approx(events["landed"]["t"], abs=1e-9)
    assert [summary["landing_east_m"], summary["landing_north_m"]] == pytest.approx(events["landed"]["position"][:2])
    assert summary["tower_clear_speed_mps"] == pytest.approx(math.hypot(*events["tower_clear"]["velocity"]))
    assert summary["max_speed_mps"] >= math.hypot(*events["burnout"]["velocity"]) > summary["tower_clear_speed_mps"]


def test_fly_writes_csv_that_an_independent_reader_agrees_with(tmp_path):
    wind = tmp_path / "wind.csv"
    wind.write_text("altitude,wind_east,wind_north\n0,3,0\n3000,8,2\n")
    out = run("fly", "--wind", str(wind), "--out", str(tmp_path / "o"), "--plot", "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    rows = list(csv.DictReader(open(tmp_path / "o" / "rocket.csv")))
    z = np.array([float(r["z"]) for r in rows])
    assert z.max() == pytest.approx(summary["apogee_m"], rel=1e-8)
    assert float(rows[-1]["x"]) == pytest.approx(summary["landing_east_m"], abs=1e-6)
    assert {r["phase"] for r in rows} == {"tower", "powered", "coast", "drogue", "main"}
    events = list(csv.DictReader(open(tmp_path / "o" / "events.csv")))
    assert [e["event"] for e in events][-1] == "landed"
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["apogee_m"] == summary["apogee_m"]
    for png in ("flight_path.png", "histories.png"):
        assert (tmp_path / "o" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list((tmp_path / "o").glob("*.part"))


def test_bad_input_exits_non_zero_with_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    out = run("fly", str(bad))
    assert out.returncode == 2
    assert out.stdout == ""
    assert out.stderr.splitlines() == [f"rocket-sim: error: {bad}: geometry: required key is missing"]
    out = run("fly", str(tmp_path / "absent.yaml"))
    assert out.returncode == 2
    assert "absent.yaml: cannot read rocket description (No such file or directory)" in out.stderr


def test_demo_runs_on_embedded_defaults(tmp_path):
    out = run("demo", "--out", str(tmp_path / "demo"), "--no-ros", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "Apogee altitude" in out.stdout
    assert (tmp_path / "demo" / "flight_path.png").exists()


def test_describe_prints_margin_and_draws_the_profile(tmp_path):
    out = run("describe", "launch_configs/rockets/ndrt_2020.yaml", "--plot", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert "margin (cal)" in out.stdout and "C_N_alpha" in out.stdout
    assert (tmp_path / "ndrt_2020_profile.png").read_bytes()[:4] == b"\x89PNG"


def test_validate_fleet_prints_json_and_refuses_a_bad_fleet_file_in_one_line(tmp_path):
    done = run("validate", "--fleet", "--json", "--loo", "0", "--out", str(tmp_path / "o"))
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    rows = report["flights"]
    assert [r["flight"] for r in rows] == ["ndrt_2020", "juno3", "halcyon", "andromeda", "astra", "erebus", "hedy_2025"]
    assert report["leave_one_out"] == [] and json.loads((tmp_path / "o" / "fleet.json").read_text()) == report
    bad = tmp_path / "fleet.yaml"
    bad.write_text("flights:\n  - {name: x, rocket: missing.yaml}\n")
    done = run("validate", "--fleet", str(bad))
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.strip().splitlines() == [f"rocket-sim: error: {bad}: flights[0].rocket: no such file: missing.yaml"]


def test_validate_fleet_predicts_each_flight_from_the_others(tmp_path):
    """A few flights per prediction: the table's shape and its figures' ranges, the plot written."""
    done = run("validate", "--fleet", "--json", "--loo", "6", "--out", str(tmp_path / "o"))
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    loo = {r["flight"]: r for r in report["leave_one_out"]}
    assert set(loo) == {"ndrt_2020", "juno3", "halcyon", "andromeda", "astra", "erebus", "hedy_2025"}
    for row in loo.values():
        assert row["apogee_p5_m"] <= row["apogee_p95_m"] and 0.0 <= row["apogee_pit"] <= 1.0
    assert {name for name, row in loo.items() if "landing_d2" in row} == {"juno3", "halcyon", "astra", "hedy_2025"}
    assert report["summary"]["flights"] == 7 and report["summary"]["landings"] == 4
    assert (tmp_path / "o" / "leave_one_out.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv, message", [
    (["--accuracy", "1"], "argument --accuracy: must be from 2 to 1000000, got 1"),
    (["--accuracy", "10", "--rtol", "0"], "argument --rtol: must be from 1e-12 to 0.1, got 0"),
    (["--montecarlo", "0"], "argument --montecarlo: must be from 1 to 10000000, got 0"),
    (["--workers", "x"], "argument --workers: expected an integer, got 'x'"),
])
def test_bench_refuses_bad_figures_in_one_line(argv, message):
    out = run("bench", *argv)
    errors = [line for line in out.stderr.splitlines() if "error" in line]
    assert out.returncode == 2 and errors == [f"rocket-sim bench: error: {message}"], out.stderr
    assert "Traceback" not in out.stderr


def test_a_command_imports_what_it_runs_and_help_lists_every_command():
    """`fly` does not import the benchmarks, the Monte Carlo or the plots (start-up); --help lists all."""
    code = ("import sys; from rocket_sim.cli import build_parser, _modules; build_parser(_modules(['fly'])); "
            "print(sorted(m for m in ('rocket_sim.cli.bench', 'rocket_sim.cli.montecarlo', 'rocket_sim.stochastic."
            "montecarlo', 'matplotlib') if m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "[]"
    listed = run("--help").stdout
    for command in ("fly", "demo", "launch", "describe", "validate", "import", "montecarlo", "wind", "calibrate",
                    "compare", "logs", "log2bag", "bag", "bench"):
        assert command in listed
