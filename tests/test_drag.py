"""The drag estimate (rocket_sim.aero.drag): each term against its closed form, and the build-up of
the shipped OpenRocket designs against the friction, pressure and base drag OpenRocket computed for
them (its stored time series)."""
import math
from pathlib import Path

import numpy as np
import pytest

from rocket_sim.aero import drag
from rocket_sim.aero.components import Airframe, FinSet, LaunchLug, RailButton, Shell
from rocket_sim.io.openrocket import load_ork, read_ork, simulations

DESIGNS = Path(__file__).resolve().parents[1] / "rocket_sim" / "data" / "openrocket"
NU, SOUND = 1.5e-5, 340.0


def tube(length=1.0, radius=0.05, **kw):
    return Shell("tube", 0.0, length, radius, radius, **kw)


def test_skin_friction_turbulent_roughness_limited_and_compressible():
    # Smooth enough: the turbulent law; rough: the roughness-limited value (a larger floor).
    assert drag.friction_coefficient(1e7, 0.0, 1.0, 1e-7) == pytest.approx(1 / (1.5 * math.log(1e7) - 5.6) ** 2)
    assert drag.friction_coefficient(1e7, 0.0, 1.0, 500e-6) == pytest.approx(0.032 * 500e-6**0.2)
    assert drag.friction_coefficient(1e3, 0.0, 1.0, 0.0) == pytest.approx(1.48e-2)
    low = drag.friction_coefficient(1e7, 0.0, 1.0, 0.0)
    assert drag.friction_coefficient(1e7, 0.5, 1.0, 0.0) == pytest.approx(low * (1 - 0.1 * 0.25))
    assert drag.friction_coefficient(1e7, 2.0, 1.0, 0.0) == pytest.approx(low / (1 + 0.15 * 4) ** 0.58)


def test_a_bare_cylinder_is_friction_on_its_wetted_area_and_base_drag():
    length, radius, mach = 2.0, 0.05, 0.3
    terms = drag.drag_terms(Airframe((tube(length, radius),)), mach, False, 0.0, SOUND, NU)
    cf = drag.friction_coefficient(mach * SOUND * length / NU, mach, length, 60e-6)
    fineness = length / (2 * radius)
    assert terms["friction"] == pytest.approx(cf * (1 + 1 / (2 * fineness)) * 2 * length / radius, rel=1e-4)
    assert terms["base"] == pytest.approx(0.12 + 0.13 * mach**2)
    assert terms["pressure"] == 0.0 and terms["parasitic"] == 0.0
    # The motor's exit fills part of the base while it burns.
    powered = drag.drag_terms(Airframe((tube(length, radius),)), mach, True, 0.03, SOUND, NU)
    assert powered["base"] == pytest.approx(terms["base"] * (1 - 0.03**2 / radius**2))


@pytest.mark.parametrize("length,fade", [(0.04, 1.0), (0.08, 0.5), (0.2, 0.0)])
def test_a_boattail_has_base_drag_faded_by_its_length_to_height_ratio(length, fade):
    # Fore diameter 0.1, aft 0.06: length / (d1 - d2) = 1, 2 and 5 for these lengths.
    tail = Shell("tail", 1.0, length, 0.05, 0.03)
    airframe = Airframe((tube(), tail))
    mach = 0.5
    expected = (0.12 + 0.13 * mach**2) * fade * (0.05**2 - 0.03**2) / 0.05**2
    assert drag.drag_terms(airframe, mach, False, 0.0, SOUND, NU)["pressure"] == pytest.approx(expected)


def test_nose_pressure_drag_follows_the_cone_law_and_vanishes_for_tangent_shapes_at_low_speed():
    radius, length = 0.05, 0.3
    cone = Shell("cone", 0.0, length, 0.0, radius, "conical")
    sin_e = radius / math.hypot(radius, length)
    for mach in (1.5, 2.5):
        beta = math.sqrt(mach**2 - 1)
        assert drag._fore_pressure(cone, mach) == pytest.approx(2.1 * sin_e**2 + 0.5 * sin_e / beta)
    assert drag._fore_pressure(cone, 1.0) == pytest.approx(sin_e)
    assert drag._fore_pressure(cone, 0.0) == pytest.approx(0.8 * sin_e**2)  # the joint angle is the cone's
    ogive = Shell("ogive", 0.0, length, 0.0, radius, "ogive", 1.0)
    assert drag._fore_pressure(ogive, 0.0) == pytest.approx(0.0, abs=1e-6)  # tangent to the body
    assert drag._fore_pressure(ogive, 2.0) == pytest.approx(drag._fore_pressure(cone, 2.0))  # B.8 factor 1
    secant = Shell("secant", 0.0, length, 0.0, radius, "ogive", 0.5)
    assert drag._fore_pressure(secant, 2.0) == pytest.approx(0.82 * drag._fore_pressure(cone, 2.0))
    # Continuous through the transonic joins, rising with Mach up to 1.
    curve = [drag._fore_pressure(cone, m) for m in np.linspace(0.0, 1.6, 161)]
    assert np.all(np.diff(curve[:101]) >= 0) and np.max(np.abs(np.diff(curve))) < 0.02


def test_fin_edges_square_rounded_airfoil():
    fins = {s: FinSet.trapezoidal("f", 4, 0.2, 0.1, 0.1, 0.1, 0.8, 0.05, thickness=0.004, cross_section=s)
            for s in ("square", "rounded", "airfoil")}
    mach, frontal = 0.5, 4 * 0.004 * 0.1
    cos2 = 0.5  # a 45 degree leading edge
    assert fins["square"].leading_edge_cos2 == pytest.approx(cos2)
    stag = 0.85 * (1 + mach**2 / 4 + mach**4 / 40)
    rounded = (1 - mach**2) ** -0.417 - 1
    b = 0.12 + 0.13 * mach**2
    assert drag._fin_pressure(fins["square"], mach) == pytest.approx((stag * cos2 + b) * frontal)
    assert drag._fin_pressure(fins["rounded"], mach) == pytest.approx((rounded * cos2 + b / 2) * frontal)
    assert drag._fin_pressure(fins["airfoil"], mach) == pytest.approx(rounded * cos2 * frontal)
    # The round-edge law joins its supersonic branch at Ma 1.
    assert drag._rounded_edge(1 - 1e-9) == pytest.approx(drag._rounded_edge(1.0), abs=1e-6)


def test_lugs_and_rail_buttons():
    mach, speed = 0.3, 0.3 * SOUND
    stag, b = drag.stagnation(mach), drag.base(mach)
    pin = LaunchLug("pin", 0.5, 0.01, 0.004)  # solid: a blunt disc
    assert drag._lug(pin, mach, speed, NU) == pytest.approx((stag + b) * math.pi * 0.004**2)
    lug = LaunchLug("lug", 0.5, 0.05, 0.005, 0.0045, count=2)
    re = speed * 0.009 / NU
    bore = 0.316 * re**-0.25 * 0.05 / 0.009 * math.pi * 0.0045**2
    assert drag._lug(lug, mach, speed, NU) == pytest.approx(2 * ((stag + b) * math.pi * (0.005**2 - 0.0045**2) + bore))
    # A button far taller than the boundary layer feels the free stream: a cylinder in cross flow.
    tall = RailButton("b", 1e-4, 0.01, 0.5)
    assert drag._button(tall, mach, speed, NU) == pytest.approx(1.2 * stag / 0.85 * 0.01 * 0.5, rel=2e-3)
    # Deep in the boundary layer (linear profile): mean speed h / (2 delta), drag as its square.
    x = 2.0
    delta = 0.37 * x * (speed * x / NU) ** -0.2
    low = RailButton("b", x, 0.01, delta / 10)
    share = 1 / 20
    assert drag._button(low, mach, speed, NU) == pytest.approx(
        1.2 * drag.stagnation(mach * share) / 0.85 * share**2 * 0.01 * delta / 10)


FLOWN = ("Dual parachute deployment.ork", "Chute release.ork", "A simple model rocket.ork",
         "rocket_with_elliptical_fins.ork", "Two stage high power rocket.ork")


@pytest.mark.parametrize("design", FLOWN)
def test_the_build_up_matches_openrockets_own_for_the_shipped_designs(design):
    """Halfway from burnout to apogee of each design's first stored simulation (the upper stage for the
    two-stage rocket), at OpenRocket's Mach and Reynolds number: friction and base drag within 3 %,
    pressure (with lugs and buttons) within 3 % or 0.006, total C_D within 3 % of OpenRocket's."""
    sim = next(s for s in simulations(read_ork(DESIGNS / design)) if s.series)
    config, _ = load_ork(DESIGNS / design, simulation=sim.name)
    rocket = config.stages.upper if config.stages else config.rocket
    s = sim.series
    t = s["Time"]
    burnout = t[np.flatnonzero(s["Thrust"] > 0)[-1]]
    k = int(np.searchsorted(t, burnout + 0.5 * (t[np.argmax(s["Altitude"])] - burnout)))
    speed = s["Total velocity"][k]
    nu = speed * rocket.airframe.length / s["Reynolds number"][k]
    ours = drag.drag_terms(rocket.airframe, s["Mach number"][k], False, 0.0, s["Speed of sound"][k], nu)
    assert ours["friction"] == pytest.approx(s["Friction drag coefficient"][k], rel=0.03)
    assert ours["base"] == pytest.approx(s["Base drag coefficient"][k], rel=0.03)
    pressure = s["Pressure drag coefficient"][k]
    assert ours["pressure"] + ours["parasitic"] == pytest.approx(pressure, abs=max(0.006, 0.03 * pressure))
    assert sum(ours.values()) == pytest.approx(s["Drag coefficient"][k], rel=0.03)
