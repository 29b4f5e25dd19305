"""Hedy's liquid motor as a motor table: the shipped table is the notebook's tanks, recomputed here from
the numbers the description's header gives."""
from pathlib import Path

import numpy as np
import pytest

HEDY = Path(__file__).resolve().parent.parent / "rocket_sim" / "data" / "fleet" / "hedy"
RHO = {"ethanol": 788.0, "lox": 1130.0}
"""kg/m^3 at the notebook's tank states (ethanol 298 K, LOX 93 K, both 30 bar)."""
FLOW = {"ethanol": 0.45, "lox": 0.56, "nitrogen": 0.03}
HOLD_DOWN = 1.4
TANKS = {"ethanol": (0.852, 0.573, 0.0575), "lox": (1.960, 0.573, 0.0575),
         "nitrogen_a": (1.450, 0.235, 0.0465), "nitrogen_b": (2.653, 0.235, 0.0465)}
"""centre (m forward of the nozzle), height, radius (m) of each tank."""
LENGTH = 2.653 + 0.235 / 2


def motor_table(rows=41):
    """t, thrust, mass, x_cm (from the motor's forward end), i_xx, i_zz of the tanks' contents: the
    liquids drain from 5.27 l at their flows until the ethanol is gone less the hold-down (RocketPy's
    t_burn), each liquid sitting at its tank's aft end, the nitrogen flowing at 0.03 kg/s from each
    bottle into the ullage above each liquid (so the nitrogen's total stays constant)."""
    burn = min(5.27e-3 * RHO[k] / FLOW[k] for k in RHO) - HOLD_DOWN
    t = np.linspace(0.0, burn, rows)
    curve = np.loadtxt(HEDY / "hedy_thrust_euroc_launch.csv", delimiter=",", skiprows=1)
    thrust = np.interp(t, curve[:, 0], curve[:, 1])
    parts = []  # (mass, centre from the nozzle, own transverse inertia, own roll inertia)
    for name in ("ethanol", "lox"):
        centre, height, radius = TANKS[name]
        liquid = FLOW[name] * (burn - t)
        level = liquid / (RHO[name] * np.pi * radius**2)
        bottom = centre - height / 2
        parts.append((liquid, bottom + level / 2, liquid * (3 * radius**2 + level**2) / 12, liquid * radius**2 / 2))
        gas = FLOW["nitrogen"] * t
        ullage = height - level
        parts.append((gas, bottom + level + ullage / 2, gas * (3 * radius**2 + ullage**2) / 12, gas * radius**2 / 2))
    for name in ("nitrogen_a", "nitrogen_b"):
        centre, height, radius = TANKS[name]
        gas = FLOW["nitrogen"] * (burn - t)
        parts.append((gas, np.full(t.size, centre), gas * (3 * radius**2 + height**2) / 12, gas * radius**2 / 2))
    mass = sum(p[0] for p in parts)
    from_nozzle = sum(p[0] * p[1] for p in parts) / mass
    i_xx = sum(p[2] + p[0] * (p[1] - from_nozzle) ** 2 for p in parts)
    i_zz = sum(p[3] for p in parts)
    return np.column_stack([t, thrust, mass, LENGTH - from_nozzle, i_xx, i_zz])


def test_the_shipped_motor_table_is_the_notebooks_tanks():
    shipped = np.loadtxt(HEDY / "motor_table.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(shipped, motor_table(), rtol=1e-6, atol=1e-9)
    # 7.83 s of burn: 0.45 + 0.56 kg/s of liquid leave, the nitrogen (2 x 0.235 kg) stays aboard.
    burn = shipped[-1, 0]
    assert 7.8 < burn < 7.9
    assert shipped[0, 2] - shipped[-1, 2] == pytest.approx(1.01 * burn, rel=1e-6)
    assert shipped[-1, 2] == pytest.approx(2 * 0.03 * burn, rel=1e-6)
