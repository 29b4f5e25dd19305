"""Normal force and centre of pressure through Mach 1: the fin theory's regimes against their closed
forms, the blends between them continuous and smooth, and every shipped OpenRocket design's stored CP
and normal force coefficient at every sample of its ascent."""
import math
from pathlib import Path

import numpy as np
import pytest

from rocket_sim.aero.barrowman import (
    CP_SUBSONIC_LIMIT,
    CP_SUPERSONIC_START,
    SUBSONIC_LIMIT,
    SUPERSONIC_START,
    busemann,
    fin_cp_fraction,
    normal_force,
    single_fin_slope,
)
from rocket_sim.aero.components import Airframe, FinSet, Shell
from rocket_sim.analysis.validation import cp_along_flight, openrocket
from rocket_sim.io.errors import InputError
from rocket_sim.io.openrocket import load_ork, read_ork, simulations

DESIGNS = Path(__file__).resolve().parents[1] / "rocket_sim" / "data" / "openrocket"
D = 0.128
A_REF = math.pi * D**2 / 4
FINS = FinSet.trapezoidal("fins", 4, 0.20, 0.08, 0.11, 0.10, position=1.6, body_radius=D / 2)


def _slope(mach, alpha=0.0):
    return float(single_fin_slope(FINS, A_REF, mach, alpha))


def test_subsonic_fin_is_diederichs_and_supersonic_is_busemanns_linear_term():
    """Below Ma 0.9 Barrowman's (Diederich's) one-fin slope, written out from the fin's span, area and
    midchord sweep; from Ma 1.5 at zero angle (A_f / A_ref) 2 / sqrt(Ma^2 - 1)."""
    s, area = FINS.span, FINS.area
    cos_gc = math.cos(math.atan2(0.10 + 0.08 / 2 - 0.20 / 2, s))
    for mach in (0.0, 0.5, 0.9):
        beta = math.sqrt(1 - mach**2)
        diederich = 2 * math.pi * s**2 / A_REF / (1 + math.sqrt(1 + (beta * s**2 / (area * cos_gc)) ** 2))
        assert _slope(mach) == pytest.approx(diederich, rel=1e-9)
    for mach in (1.5, 2.0, 3.0):
        assert _slope(mach) == pytest.approx(area / A_REF * 2 / math.sqrt(mach**2 - 1), rel=1e-9)


def test_busemann_coefficients_at_mach_2():
    """K_1 = 2 / beta and K_2 = ((gamma + 1) Ma^4 - 4 beta^2) / (4 beta^4) at Ma 2 (beta^2 = 3):
    1.1547 and (38.4 - 12) / 36 = 0.7333; the supersonic slope grows with the angle by them."""
    k1, k2, k3 = busemann(2.0)
    assert (k1, k2) == pytest.approx((2 / math.sqrt(3), 26.4 / 36), rel=1e-9)
    a = math.radians(8.0)
    assert _slope(2.0, a) == pytest.approx(FINS.area / A_REF * (k1 + k2 * a + k3 * a * a), rel=1e-12)
    assert _slope(2.0, math.radians(30.0)) == pytest.approx(_slope(2.0, math.radians(20.0)))  # stalled


@pytest.mark.parametrize("alpha", [0.0, math.radians(6.0)])
def test_fin_slope_is_continuous_and_smooth_through_mach_1(alpha):
    """The transonic blend meets each regime in value and slope (finite differences of 1e-6 in Mach),
    with no curvature where it leaves the subsonic one; no pole at Mach 1."""
    h = 1e-6
    for edge in (SUBSONIC_LIMIT, SUPERSONIC_START):
        below, at, above = (_slope(m, alpha) for m in (edge - h, edge, edge + h))
        assert above - at == pytest.approx(at - below, rel=1e-3, abs=1e-6)
        assert abs(above - below) < 1e-4
    curvature = (_slope(SUBSONIC_LIMIT + 2e-4, alpha) - 2 * _slope(SUBSONIC_LIMIT + 1e-4, alpha)
                 + _slope(SUBSONIC_LIMIT, alpha)) / 1e-8
    assert abs(curvature) < 0.5
    grid = np.linspace(0.0, 3.0, 301)
    values = np.array([_slope(m, alpha) for m in grid])
    assert np.all(np.isfinite(values)) and values.max() < 2 * values[0] + 1.0


def test_fin_cp_moves_aft_from_the_quarter_chord_to_the_supersonic_fit():
    """A quarter of the mean aerodynamic chord to Ma 0.5, (A beta - 0.67) / (2 A beta - 1) from Ma 2
    (A = 2 s^2 / A_f), joined smoothly (value and slope at both ends), moving aft in between."""
    aspect = 2 * FINS.span**2 / FINS.area
    assert fin_cp_fraction(FINS, 0.3) == fin_cp_fraction(FINS, CP_SUBSONIC_LIMIT) == 0.25
    for mach in (2.0, 2.5, 3.0):
        beta = math.sqrt(mach**2 - 1)
        assert fin_cp_fraction(FINS, mach) == pytest.approx((aspect * beta - 0.67) / (2 * aspect * beta - 1))
    h = 1e-6
    for edge in (CP_SUBSONIC_LIMIT, CP_SUPERSONIC_START):
        below, at, above = (fin_cp_fraction(FINS, m) for m in (edge - h, edge, edge + h))
        assert above - at == pytest.approx(at - below, abs=1e-10)
    path = [fin_cp_fraction(FINS, m) for m in np.linspace(0.5, 2.0, 31)]
    assert np.all(np.diff(path) > -1e-12) and path[-1] > 0.25


def test_a_minimum_diameter_rockets_cp_stays_put_through_mach_1():
    """The issue's case, a 128 mm minimum-diameter rocket: Prandtl-Glauert without a transonic
    treatment moved its CP 16 cm aft from Ma 0.8 to 1.2 (C_N_alpha 10 -> 28). Now the fins' slope
    peaks near Mach 1 and falls off supersonic, and the CP moves by less than 2 % of the length."""
    nose = Shell("nose", 0.0, 0.6, 0.0, D / 2, "tangent_ogive")
    tube = Shell("body", 0.6, 1.2, D / 2, D / 2)
    airframe = Airframe((nose, tube), (FINS,))
    machs = (0.8, 0.9, 1.0, 1.1, 1.2)
    cp = [float(normal_force(airframe, 0.0, m)[1]) for m in machs]
    slope = [normal_force(airframe, 0.0, m)[2] for m in machs]
    assert max(cp) - min(cp) < 0.02 * airframe.length, cp
    assert max(slope) < 1.6 * slope[0] and slope[-1] < max(slope), slope


def _flown_simulations():
    cases = []
    for path in sorted(DESIGNS.glob("*.ork")) + sorted((DESIGNS / "older").glob("*.ork")):
        for sim in simulations(read_ork(path), path):
            if sim.series:
                cases.append(pytest.param(path, sim.name, id=f"{path.stem}/{sim.name}"))
    return cases


@pytest.mark.slow
@pytest.mark.parametrize("path, name", _flown_simulations())
def test_every_stored_cp_sample_within_2_percent_of_the_length(path, name):
    """Every sample of every stored simulation this project flies, from the rod to the apogee (the upper
    stage's after a separation), below 20 degrees of attack (Dual parachute deployment's simulation 3 reaches Mach 1.15, its 22.02
    simulation 1 Mach 1.19): CP within 2 % of the body length or 1 cm, and where OpenRocket stored
    its normal force coefficient, the median ratio within 2 %. With a set of one or two fins,
    OpenRocket's CP turns with the roll angle, which its series do not keep: the means are compared."""
    try:
        config, imported = load_ork(path, None, simulation=name)
    except InputError as e:
        pytest.skip(f"not flown by this project (test_openrocket checks it is one line): {e}")
    along = cp_along_flight(config.rocket, imported.simulation, config.stages.upper if config.stages else None)
    assert along["time_s"].size >= 20, along["time_s"].size
    shortest = min(c.geometry.x_rb for c in [config.rocket] + ([config.stages.upper] if config.stages else []))
    assert along["max_difference_percent_length"] < max(2.0, 100 * 0.01 / shortest), along
    if "c_n_ratio" in along and not along["roll_dependent"]:
        assert abs(np.median(along["c_n_ratio"]) - 1) < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("path, name", [(DESIGNS / "Dual parachute deployment.ork", "Simulation 3"),
                                        (DESIGNS / "older" / "Dual parachute deployment (OpenRocket 22.02).ork",
                                         "Simulation 1")])
def test_the_supersonic_flights_apogee_and_top_speed_within_2_percent(path, name):
    """The two stored flights through Mach 1 (to Mach 1.15 and 1.19), with this project's own drag
    and normal force: apogee and maximum velocity within 2 % of OpenRocket's."""
    rows = {r["figure"]: r for r in openrocket(path, name) if "difference_percent" in r}
    for figure in ("apogee_m", "max_speed_mps"):
        assert abs(rows[figure]["difference_percent"]) < 2.0, rows[figure]
