"""OpenRocket's own example designs as its releases 15.03, 22.02 and 23.09 wrote them: each flown against
its stored simulations or refused in one line; the forms only older files use (15.03's propellant
mass); the flights they hold that newer examples do not (a dart, a payload parting after apogee)."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rocket_sim.analysis.validation import openrocket
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.openrocket import atmosphere, import_ork, load_ork

DESIGNS = Path(__file__).resolve().parents[1] / "rocket_sim" / "data" / "openrocket"

OLDER = sorted((DESIGNS / "older").glob("*.ork"))


@pytest.mark.parametrize("path", OLDER, ids=[p.stem for p in OLDER])
def test_every_older_openrocket_design_is_flown_or_refused_in_one_line(path):
    """OpenRocket's own examples as 15.03, 22.02 and 23.09 wrote them: figures, or one line saying what
    this project cannot read yet (exit 2), never a traceback."""
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "validate", "--openrocket", str(path), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert "Traceback" not in out.stderr, out.stderr[-3000:]
    if out.returncode == 0:
        rows = json.loads(out.stdout)
        assert {r["figure"] for r in rows} >= {"mass_kg", "x_cm_m", "apogee_m"}
    else:
        errors = [line for line in out.stderr.splitlines() if "error" in line]
        assert out.returncode == 2 and len(errors) == 1 and path.name in errors[0], out.stderr


@pytest.mark.slow
def test_a_dart_an_upper_stage_without_a_motor_coasts_from_the_separation():
    """OpenRocket's Two-stage rocket (22.02) and Boosted Dart (15.03) carry an unpowered dart: no second
    ignition, the dart coasting from the stageseparation event. Their stored flights, with this
    project's drag: launch mass within 0.1 %, apogee within 3 % (Boosted Dart's 15.03 motor case from
    the launch mass less both stages' parts)."""
    for name, bound in (("Two-stage rocket (OpenRocket 22.02).ork", 1.0), ("Boosted Dart (OpenRocket 15.03).ork", 3.0)):
        rows = [r for r in openrocket(DESIGNS / "older" / name) if r["figure"] in ("mass_kg", "apogee_m")]
        assert len(rows) == 4, rows
        for row in rows:
            assert abs(row["difference_percent"]) < (0.1 if row["figure"] == "mass_kg" else bound), (name, row)
        stages = import_ork(DESIGNS / "older" / name).data["stages"]
        assert "motor" not in stages["upper"] and "motor" in stages["booster"]


@pytest.mark.slow
def test_a_payload_parting_at_the_ejection_after_apogee_opens_its_parachute_then():
    """OpenRocket's TARC Payloader (15.03): the payload stage parts from the booster at the booster's
    ejection charge (10.46 s, after the 8.3 s apogee) and its parachute opens at that lower stage
    separation; the complete rocket falls from the apogee to it. Apogee within 1 % of OpenRocket's."""
    path = DESIGNS / "older" / "TARC Payloader (OpenRocket 15.03).ork"
    config, imported = load_ork(path, None)
    events = {e.name: e for e in fly(config, atmosphere(imported)).bodies["upper"].events}
    assert events["apogee"].t < events["separation"].t == pytest.approx(10.465, abs=0.01)
    assert events["Parachute"].t == pytest.approx(events["separation"].t, abs=1e-3)
    apogee = next(r for r in openrocket(path) if r["figure"] == "apogee_m")
    assert abs(apogee["difference_percent"]) < 1.0, apogee


def test_a_15_03_motor_is_rebuilt_from_its_propellant_mass_and_the_launch_mass():
    """OpenRocket 15.03 stored "Propellant mass", not "Motor mass": the case is the launch mass less the
    parts and the propellant. For the model rocket's Estes A8-3 that gives Estes' own figures: 16.2 g
    loaded, 3.12 g of propellant, a 13.1 g case."""
    imported = import_ork(DESIGNS / "older" / "A simple model rocket (OpenRocket 15.03).ork")
    motor = imported.data["motor"]
    assert motor["total_mass"] - motor["propellant_mass"] == pytest.approx(0.0131, abs=0.0008)
    assert motor["propellant_mass"] == pytest.approx(0.00312, abs=0.0003)
    assert any("stored its propellant, not its total mass" in w for w in imported.warnings)


def test_conditions_a_file_leaves_out_are_openrockets_defaults_and_said():
    """15.03 wrote no <winddirection>: OpenRocket flies such a file with the wind from the east (its
    PinkNoiseWindModel's pi/2), so its stored Hybrid flight lands west of the pad, as this project's
    does now (before: from the north, drifting south); the defaults taken are said."""
    path = DESIGNS / "older" / "Hybrid rocket with dual parachute deployment (OpenRocket 15.03).ork"
    config, imported = load_ork(path, None, simulation="Simulation 1")
    assert imported.wind == (2.0, 90.0)
    assert any("leaves out winddirection 1.5708: OpenRocket's defaults taken" in w for w in imported.warnings)
    series = imported.simulation.series
    lat, lon = np.radians(series["Latitude"]), np.radians(series["Longitude"])
    theirs = math.degrees(math.atan2((lon[-1] - lon[0]) * math.cos(lat[0]), lat[-1] - lat[0]))
    summary = fly(config, atmosphere(imported)).summary()
    ours = math.degrees(math.atan2(summary["landing_east_m"], summary["landing_north_m"]))
    assert abs((ours - theirs + 180) % 360 - 180) < 10, (ours, theirs)
