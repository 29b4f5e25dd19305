"""``rocket-sim describe``: what the rocket description amounts to, before flying it.

Centre of pressure, centre of mass and static margin over the burn, normal-force slope, and axial
force coefficient at a few Mach numbers, from the same tables the dynamics use.
"""
from __future__ import annotations

import numpy as np

from rocket_sim.core.rocket import FlightConfig, RocketConfiguration

MACH_POINTS = (0.1, 0.3, 0.5, 0.8, 0.9, 1.0, 1.2, 1.5, 2.0)
ALPHA_SMALL = 1e-4


def stability(rocket: RocketConfiguration, mach: float = 0.3, samples: int = 5) -> list[tuple[float, ...]]:
    """Rows (flight time s, mass kg, x_cm m, x_cp m, static margin calibres) over the burn at ``mach``."""
    burn = rocket.burnout_time - rocket.ignition_time
    x_cp = rocket.aero.x_cp({"alpha": 0.0, "mach": mach})
    rows: list[tuple[float, ...]] = []
    for t in np.linspace(0.0, max(burn, 0.0), samples if burn > 0 else 1):
        (mass, x_cm, *_), _ = rocket.mass_properties(t)
        rows.append((float(t), mass, x_cm, x_cp, (x_cp - x_cm) / rocket.geometry.diameter))
    return rows


def coefficients(rocket: RocketConfiguration) -> list[tuple[float, ...]]:
    """Rows (Mach, C_N_alpha per rad, x_cp m, C_A power on, C_A power off, c_mq about the CP)."""
    aero = rocket.aero
    rows: list[tuple[float, ...]] = []
    for mach in MACH_POINTS:
        point = {"alpha": ALPHA_SMALL, "mach": mach, "re": 1e7}
        c_n_alpha = aero.c_n(point) / np.sin(ALPHA_SMALL)
        off = aero.c_a_power_off(point) if aero.c_a_power_off is not None else aero.c_a(point)
        rows.append((mach, c_n_alpha, aero.x_cp({"alpha": 0.0, "mach": mach}), aero.c_a(point), off, aero.c_mq(point)))
    return rows


def format_description(config: FlightConfig) -> str:
    lines = []
    rockets = [("rocket", config.rocket)]
    if config.stages:
        rockets = [("complete", config.rocket), ("upper", config.stages.upper), ("booster", config.stages.booster)]
    for label, rocket in rockets:
        geo = rocket.geometry
        lines.append(f"{rocket.name} ({label}): length {geo.x_rb:.3f} m, reference diameter {geo.diameter * 1000:.1f} mm, "
                     f"fins at {geo.x_f:.3f} m, roll arm {geo.r_f * 1000:.1f} mm, cant {np.degrees(geo.eta):.2f} deg")
        lines.append("  stability over the burn (Mach 0.3):")
        lines.append(f"  {'t (s)':>8} {'mass (kg)':>10} {'CM (m)':>8} {'CP (m)':>8} {'margin (cal)':>13}")
        for row in stability(rocket):
            lines.append(f"  {row[0]:8.2f} {row[1]:10.3f} {row[2]:8.3f} {row[3]:8.3f} {row[4]:13.2f}")
        lines.append("  coefficients:")
        lines.append(f"  {'Mach':>8} {'C_N_alpha':>10} {'CP (m)':>8} {'C_A on':>8} {'C_A off':>8} {'C_mq (CP)':>10}")
        for row in coefficients(rocket):
            lines.append(f"  {row[0]:8.2f} {row[1]:10.2f} {row[2]:8.3f} {row[3]:8.3f} {row[4]:8.3f} {row[5]:10.0f}")
    return "\n".join(lines)
