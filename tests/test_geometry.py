"""Geometry to coefficients and mass properties, against closed forms; the NDRT 2020 flight."""
import csv
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from rocket_sim.aero.barrowman import fin_set_normal_force, normal_force, shell_normal_force
from rocket_sim.aero.components import Airframe, FinSet, PointMass, Shell
from rocket_sim.aero.mass import dry_mass, fin_mass_properties, shell_mass_properties
from rocket_sim.io.config import load_rocket
from rocket_sim.io.errors import InputError

DATA = Path(__file__).resolve().parent.parent / "rocket_sim" / "data"


def test_conical_nose_slope_two_and_cp_at_two_thirds():
    nose = Shell("nose", 0.0, 0.5, 0.0, 0.05, "conical")
    slope, x_cp, _, _ = shell_normal_force(nose, math.pi * 0.05**2)
    assert slope == pytest.approx(2.0)
    assert x_cp == pytest.approx(2 / 3 * 0.5, rel=1e-5)


def test_tangent_ogive_cp_near_0466_of_its_length():
    for fineness in (3.0, 5.0):
        nose = Shell("nose", 0.0, 2 * fineness * 0.05, 0.0, 0.05, "tangent_ogive")
        assert shell_normal_force(nose, math.pi * 0.05**2)[1] / nose.length == pytest.approx(0.466, abs=0.005)
    x, r = Shell("n", 0.0, 0.5, 0.0, 0.05, "tangent_ogive").stations()
    assert r[-1] == pytest.approx(0.05) and (r[-1] - r[-2]) / (x[-1] - x[-2]) == pytest.approx(0.0, abs=0.01)


def test_barrowman_textbook_fin_set():
    d, cr, ct, s, sweep, n = 0.1, 0.12, 0.06, 0.1, 0.08, 4
    fins = FinSet.trapezoidal("fins", n, cr, ct, s, sweep, position=1.0, body_radius=d / 2)
    slope, x_cp = fin_set_normal_force(fins, math.pi * d**2 / 4, mach=0.0)
    # Barrowman (1967), written out: midchord line length and the interference factor.
    l_f = math.sqrt(s**2 + (sweep + ct / 2 - cr / 2) ** 2)
    expected = (1 + (d / 2) / (s + d / 2)) * 4 * n * (s / d) ** 2 / (1 + math.sqrt(1 + (2 * l_f / (cr + ct)) ** 2))
    x_expected = 1.0 + sweep * (cr + 2 * ct) / (3 * (cr + ct)) + (cr + ct - cr * ct / (cr + ct)) / 6
    assert slope == pytest.approx(expected, rel=1e-4)
    assert x_cp == pytest.approx(x_expected, rel=1e-4)


def test_cylinder_adds_no_normal_force_at_small_angles():
    nose = Shell("nose", 0.0, 0.3, 0.0, 0.05, "conical")
    with_tube = Airframe((nose, Shell("tube", 0.3, 1.0, 0.05, 0.05)))
    alone = Airframe((nose,))
    assert normal_force(with_tube, 0.0, 0.3)[2] == pytest.approx(normal_force(alone, 0.0, 0.3)[2])
    assert normal_force(with_tube, 0.0, 0.3)[1] == pytest.approx(normal_force(alone, 0.0, 0.3)[1])
    # At larger angles the tube's body lift adds normal force.
    assert normal_force(with_tube, 0.3, 0.3)[0] > normal_force(alone, 0.3, 0.3)[0] * 1.2


def test_static_margin_of_a_three_component_rocket_by_hand(tmp_path):
    shutil.copytree(DATA / "motors", tmp_path / "motors")
    (tmp_path / "r").mkdir()
    description = {
        "name": "hand",
        "components": [
            {"type": "nose_cone", "shape": "conical", "length": 0.3, "radius": 0.05, "mass": 0.3, "x_cm": 0.2},
            {"type": "body_tube", "length": 1.2, "radius": 0.05, "mass": 1.2},
            {"type": "fins", "count": 3, "root_chord": 0.15, "tip_chord": 0.05, "span": 0.1, "sweep": 0.1,
             "position": 1.35, "mass": 0.3},
        ],
        "drag": {"c_d": 0.5},
    }
    path = tmp_path / "r" / "hand.yaml"
    path.write_text(yaml.safe_dump(description))
    rocket = load_rocket(path).rocket
    d = 0.1
    # CP by hand: cone 2 at 0.2 m; fins by Barrowman.
    l_f = math.sqrt(0.1**2 + (0.1 + 0.025 - 0.075) ** 2)
    fins = (1 + 0.05 / 0.15) * 4 * 3 * (0.1 / d) ** 2 / (1 + math.sqrt(1 + (2 * l_f / 0.2) ** 2))
    x_fins = 1.35 + 0.1 * (0.15 + 0.1) / (3 * 0.2) + (0.2 - 0.0075 / 0.2) / 6
    x_cp = (2 * 0.2 + fins * x_fins) / (2 + fins)
    # CM by hand: nose at 0.2 m (given), tube at 0.9 m, fins at their plate centroid.
    # Trapezoid (0,0) (0.1,0.1) (0.15,0.1) (0.15,0): a triangle and a rectangle.
    tri, rect = 0.5 * 0.1 * 0.1, 0.05 * 0.1
    x_fin_cm = 1.35 + (tri * (0 + 0.1 + 0.1) / 3 + rect * 0.125) / (tri + rect)
    x_cm = (0.3 * 0.2 + 1.2 * 0.9 + 0.3 * x_fin_cm) / 1.8
    margin = (rocket.aero.x_cp({"alpha": 0.0, "mach": 0.0}) - rocket.mass_properties(0.0)[0][1]) / d
    assert rocket.mass_properties(0.0)[0][1] == pytest.approx(x_cm, rel=1e-4)
    assert margin == pytest.approx((x_cp - x_cm) / d, rel=1e-3)
    # Pitch damping about the CP: each component's normal force at its own station.
    c_mq = -2 / d**2 * (2 * (0.2 - x_cp) ** 2 + fins * (x_fins - x_cp) ** 2)
    assert rocket.aero.c_mq({"mach": 0.0}) == pytest.approx(c_mq, rel=1e-3)


def test_thin_cylinder_and_cone_inertia_closed_forms():
    m, r, length = 2.0, 0.05, 1.0
    tube = Shell("tube", 0.5, length, r, r, mass=m)
    mass, x_cm, transverse, roll = shell_mass_properties(tube)
    assert (x_cm, roll) == pytest.approx((1.0, m * r**2))
    assert transverse == pytest.approx(m * (r**2 / 2 + length**2 / 12), rel=1e-4)
    cone = Shell("cone", 0.0, 0.4, 0.0, 0.05, "conical", mass=0.5)
    mass, x_cm, transverse, roll = shell_mass_properties(cone)
    # Lateral surface of a cone: CM 2/3 of the way from the apex, I_axis = m r^2 / 2,
    # I_transverse about the CM = m (r^2 / 4 + L^2 / 18).
    assert x_cm == pytest.approx(2 / 3 * 0.4, rel=1e-4)
    assert roll == pytest.approx(0.5 * 0.05**2 / 2, rel=1e-4)
    assert transverse == pytest.approx(0.5 * (0.05**2 / 4 + 0.4**2 / 18), rel=1e-3)


def test_fin_plate_mass_properties_and_component_sum():
    fins = FinSet.trapezoidal("fins", 4, 0.2, 0.2, 0.1, 0.0, position=1.0, body_radius=0.05, mass=0.4)
    mass, x_cm, transverse, roll = fin_mass_properties(fins)
    # Rectangular plates 0.2 x 0.1 from r = 0.05 to 0.15: <r^2> = (0.15^3 - 0.05^3) / (3 * 0.1).
    r2 = (0.15**3 - 0.05**3) / 0.3
    assert x_cm == pytest.approx(1.1, rel=1e-6)
    assert roll == pytest.approx(0.4 * r2, rel=1e-3)
    assert transverse == pytest.approx(0.4 * (0.2**2 / 12 + r2 / 2), rel=1e-3)
    frame = Airframe((Shell("tube", 0.0, 1.2, 0.05, 0.05, mass=1.0),), (fins,), (PointMass("ballast", 0.6, 0.1),))
    dry = dry_mass(frame)
    assert dry.mass == pytest.approx(2.0)
    assert dry.x_cm == pytest.approx((1.0 * 0.6 + 0.4 * 1.1 + 0.6 * 0.1) / 2.0)


def test_free_form_fins_equal_the_same_trapezoid():
    trapezoid = FinSet.trapezoidal("t", 3, 0.15, 0.05, 0.1, 0.1, position=1.0, body_radius=0.05)
    outline = FinSet("p", 3, ((0, 0), (0.05, 0.05), (0.1, 0.1), (0.15, 0.1), (0.15, 0.05), (0.15, 0)), 1.0, 0.05)
    a_ref = math.pi * 0.05**2
    assert fin_set_normal_force(outline, a_ref, 0.5) == pytest.approx(fin_set_normal_force(trapezoid, a_ref, 0.5))


@pytest.mark.parametrize("components, message", [
    ([{"type": "nose_cone", "length": -0.3, "radius": 0.05}], "components[0]: nose_cone_1: length must be positive"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05},
      {"type": "fins", "name": "fins", "count": 4, "root_chord": 0.1, "tip_chord": 0.05, "span": 0.0, "position": 0.2}],
     "components[1]: fins: span must be positive"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05},
      {"type": "transition", "name": "boat tail", "length": 0.1, "fore_radius": 0.04, "aft_radius": 0.03}],
     "boat tail: fore radius 0.04 m does not meet nose_cone_1's aft radius 0.05 m"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05},
      {"type": "body_tube", "name": "tube", "position": 0.2, "length": 1.0, "radius": 0.05}],
     "tube: overlaps nose_cone_1 (starts at 0.2 m, nose_cone_1 ends at 0.3 m)"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05, "shape": "bullet"}], "unknown shape 'bullet'"),
    ([{"type": "wing", "length": 0.3}], "components[0].type: unknown component type 'wing'"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05},
      {"type": "fins", "name": "fins", "count": 4, "root_chord": 0.1, "tip_chord": 0.05, "span": 0.05, "position": 0.2,
       "cross_section": "wedge"}], "components[1]: fins: unknown cross-section 'wedge'"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05, "roughness": 0.5}],
     "nose_cone_1: roughness must be a height between 0 and 0.01 m"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05},
      {"type": "rail_button", "name": "buttons", "position": 0.1, "diameter": 0.01, "height": 0.01, "count": 2,
       "separation": 0.5}], "buttons: 0.1 to 0.6 m is not on the airframe (0 to 0.3 m)"),
    ([{"type": "nose_cone", "length": 0.3, "radius": 0.05},
      {"type": "launch_lug", "name": "lug", "position": 0.1, "length": 0.05, "radius": 0.005, "inner_radius": 0.01}],
     "lug: needs length >= 0, radius > 0 and 0 <= inner_radius <= radius"),
])
def test_bad_geometry_names_the_component(tmp_path, components, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"name": "bad", "components": components, "mass": {"dry": {
        "mass": 1.0, "x_cm": 0.5, "i_xx": 0.1, "i_zz": 0.01}}}))
    with pytest.raises(InputError) as err:
        load_rocket(path)
    assert message in str(err.value) and "bad.yaml" in str(err.value)


def _raven_apogee():
    """The log's own apogee, read with the csv module alone: (m, s)."""
    with open(DATA / "flights" / "ndrt_2020" / "raven_flight_data.csv") as fh:
        rows = list(csv.DictReader(fh, skipinitialspace=True))
    feet = np.array([float(r["Altitude (Ft-AGL)"]) for r in rows])
    times = np.array([float(r["Time (s)"]) for r in rows])
    return feet.max() * 0.3048, times[feet.argmax()]


def test_ndrt_2020_apogee_within_three_percent_of_the_log():
    from rocket_sim.analysis.validation import ndrt_2020
    figures, result, log = ndrt_2020()
    apogee, t_apogee = _raven_apogee()
    assert figures["apogee_measured_m"] == pytest.approx(apogee)
    assert figures["apogee_simulated_m"] == pytest.approx(apogee, rel=0.03)
    assert figures["time_to_apogee_simulated_s"] == pytest.approx(t_apogee - figures["launch_time_in_log_s"], rel=0.05)
    assert figures["altitude_rms_error_ascent_m"] < 60.0
    # ERA5 at the site: winds of 2-7 m/s from the south-west carry it north-east.
    assert figures["landing_east_m"] > 0 and figures["landing_north_m"] > 0
