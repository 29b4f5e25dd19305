"""Components to the paper's parameter tables, so the dynamics stay unchanged: C_N(alpha, Ma),
X_cp(alpha, Ma), C_R(alpha_f, Ma), C_A(Ma) power on and off, the pitch damping c_mq(Ma), and the
geometry the model needs."""
from __future__ import annotations

import math

import numpy as np

from rocket_sim.aero.barrowman import normal_force, pitch_damping, roll_arm, single_fin_slope
from rocket_sim.aero.components import Airframe, FinSet
from rocket_sim.aero.drag import axial_curve
from rocket_sim.core.rocket import Aerodynamics, Geometry
from rocket_sim.core.tables import Table

MACH_GRID = np.array([0.0, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.5, 2.0, 2.5, 3.0])
ALPHA_GRID = np.radians(np.r_[np.arange(0.0, 30.0, 1.0), np.arange(30.0, 181.0, 5.0)])
ALPHA_F_LIMIT = math.radians(20.0)
"""Fin angle of attack up to which C_R grows linearly; beyond, the table clamps (a crude stall)."""


SLOPE_ALPHA_GRID = np.linspace(0.0, math.pi, 91)
"""rad: where a description's C_N_alpha is tabulated as C_N (every 2 degrees)."""


def normal_force_from_slope(slope: Table) -> Table:
    """C_N(alpha[, Ma]) = C_N_alpha(Ma) sin(alpha) from a slope (per radian; a constant or a table over
    Mach): linear at small alpha, zero flying backwards."""
    if slope.axis_names:
        return Table({"alpha": SLOPE_ALPHA_GRID, "mach": np.asarray(slope.grids[0])},
                     np.outer(np.sin(SLOPE_ALPHA_GRID), slope.values))
    return Table({"alpha": SLOPE_ALPHA_GRID}, slope(None) * np.sin(SLOPE_ALPHA_GRID))


def linear_roll_forcing(slope: float) -> Table:
    """C_R(alpha_f) = slope alpha_f (per radian of fin cant) over -pi/2 to pi/2."""
    return Table({"alpha_f": [-math.pi / 2, math.pi / 2]}, [-slope * math.pi / 2, slope * math.pi / 2])


def main_fin_set(airframe: Airframe) -> FinSet | None:
    """The fin set that dominates the normal force: its plane, roll arm and cant go to the model."""
    if not airframe.fins:
        return None
    return max(airframe.fins, key=lambda f: float(single_fin_slope(f, airframe.reference_area, 0.0)) * f.count)


def geometry(airframe: Airframe, x_accel: float = 0.0) -> Geometry:
    fins = main_fin_set(airframe)
    if fins is None:
        x_f, r_f, eta = airframe.length, airframe.reference_radius, 0.0
    else:
        mac, _, x_mac, _ = fins.planform
        x_f, r_f, eta = fins.position + x_mac + mac / 4, roll_arm(fins), fins.cant
    return Geometry(x_rb=airframe.length, a_rb=airframe.reference_area, x_f=x_f, r_f=r_f, eta=eta, x_accel=x_accel)


def normal_force_tables(airframe: Airframe) -> tuple[Table, Table]:
    c_n = np.empty((ALPHA_GRID.size, MACH_GRID.size))
    x_cp = np.empty_like(c_n)
    for j, mach in enumerate(MACH_GRID):
        c_n[:, j], x_cp[:, j], _ = normal_force(airframe, ALPHA_GRID, mach)
    axes = {"alpha": ALPHA_GRID, "mach": MACH_GRID}
    return Table(axes, c_n), Table(axes, x_cp)


def roll_table(airframe: Airframe) -> Table:
    """C_R(alpha_f, Ma) summed over the fin sets, referred to the main set's roll arm."""
    main = main_fin_set(airframe)
    if main is None:
        return Table.constant(0.0)
    slope = np.array([sum(f.count * single_fin_slope(f, airframe.reference_area, m) * roll_arm(f) / roll_arm(main)
                          for f in airframe.fins) for m in MACH_GRID])
    alpha_f = np.array([-ALPHA_F_LIMIT, ALPHA_F_LIMIT])
    return Table({"alpha_f": alpha_f, "mach": MACH_GRID}, np.outer(alpha_f, slope))


def aerodynamics(airframe: Airframe, axial: tuple[Table, Table] | None = None, scale: float = 1.0,
                 motor_radius: float = 0.0) -> Aerodynamics:
    """Aerodynamics from the components; ``axial`` = (c_a_power_on, c_a_power_off) Tables replaces the
    drag estimate. ``scale`` multiplies the axial force either way."""
    if axial is None:
        on = axial_curve(airframe, MACH_GRID, powered=True, motor_radius=motor_radius)
        off = axial_curve(airframe, MACH_GRID, powered=False, motor_radius=motor_radius)
        axial = (Table({"mach": MACH_GRID}, on), Table({"mach": MACH_GRID}, off))
    c_a, c_a_off = (t.scaled(scale) if t is not None else None for t in axial)
    c_n, x_cp = normal_force_tables(airframe)
    c_mq = Table({"mach": MACH_GRID}, [pitch_damping(airframe, m) for m in MACH_GRID])
    return Aerodynamics(c_a=c_a, c_n=c_n, x_cp=x_cp, c_r=roll_table(airframe), c_a_power_off=c_a_off, c_mq=c_mq)
