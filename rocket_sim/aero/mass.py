"""Mass properties of the components: bodies as thin shells of uniform surface density (unless a
component's centre of mass is given), fins as flat plates, point masses (and launch lugs and rail
buttons) without inertia of their own.
"""
from __future__ import annotations

import math

import numpy as np

from rocket_sim.aero.components import Airframe, FinSet, Shell
from rocket_sim.core.motor import DryMass


def shell_mass_properties(shell: Shell) -> tuple[float, float, float, float]:
    """(mass, x_cm, transverse inertia about its own CM, roll inertia) of a thin shell."""
    x, r = shell.stations()
    ds = 2 * math.pi * r * np.sqrt(1 + np.gradient(r, x) ** 2)  # surface area per unit length
    area = np.trapezoid(ds, x)
    if shell.mass == 0 or area == 0:
        return 0.0, shell.position, 0.0, 0.0
    weight = ds / area  # mass fraction per unit length
    x_cm = np.trapezoid(weight * x, x) if shell.x_cm is None else shell.x_cm
    roll = shell.mass * np.trapezoid(weight * r**2, x)
    transverse = shell.mass * np.trapezoid(weight * (r**2 / 2 + (x - x_cm) ** 2), x)
    return shell.mass, float(x_cm), float(transverse), float(roll)


def fin_mass_properties(fins: FinSet) -> tuple[float, float, float, float]:
    """(mass, x_cm, transverse inertia about its own CM, roll inertia) of the whole fin set."""
    if fins.mass == 0:
        return 0.0, fins.position, 0.0, 0.0
    ys, lead, chord = fins.chords
    area = np.trapezoid(chord, ys)
    xc, yc = fins.centroid
    radial = fins.body_radius + ys
    # Each spanwise strip: chordwise spread c^2 / 12 about its middle, and its distance to the axis.
    x_var = np.trapezoid(chord * (chord**2 / 12 + (lead + chord / 2 - xc) ** 2), ys) / area
    r2 = np.trapezoid(chord * radial**2, ys) / area
    roll = fins.mass * r2
    # Fins spread evenly around the axis put, on average, half of r^2 into each transverse axis.
    transverse = fins.mass * (x_var + r2 / 2)
    return fins.mass, fins.position + xc, transverse, roll


def dry_mass(airframe: Airframe) -> DryMass:
    """DryMass (without motor) of the airframe's components."""
    parts = [shell_mass_properties(b) for b in airframe.bodies]
    parts += [fin_mass_properties(f) for f in airframe.fins]
    parts += [(m.mass, m.position, 0.0, 0.0) for m in airframe.masses]
    parts += [(p.mass, p.x_cm, 0.0, 0.0) for p in airframe.protrusions]
    total = sum(p[0] for p in parts)
    if total <= 0:
        raise ValueError("the components have no mass: give component masses or a measured dry mass")
    x_cm = sum(p[0] * p[1] for p in parts) / total
    i_t = sum(p[2] + p[0] * (p[1] - x_cm) ** 2 for p in parts)
    i_roll = sum(p[3] for p in parts)
    return DryMass(mass=total, x_cm=x_cm, i_xx=i_t, i_zz=max(i_roll, 1e-9))
