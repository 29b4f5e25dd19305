"""Motors and the mass properties of a rocket carrying one: solid motors from a thrust curve, and
motors given as tables (hybrids and liquids: tanks draining, their centre of mass moving).

The propellant burns in proportion to impulse delivered (as RASP-based simulators assume); it is a
grain of ``propellant_density`` filling the case's bore over its length, burning from a central core
outwards (a BATES or core-burning grain: its mass leaves from the inside, so its inertia per kilogram
grows as it burns); the case (the motor's mass less its propellant) is a thin tube of the motor's
length and diameter, and the nozzle is at its aft end.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from rocket_sim.core.rocket import MASS_COLUMNS
from rocket_sim.core.tables import ColumnTable


@dataclass(frozen=True)
class Motor:
    """A thrust curve with its masses and case dimensions.

    time, thrust : (n,) arrays, s and N, time from ignition, starting at 0.
    """
    name: str
    time: np.ndarray
    thrust: np.ndarray
    propellant_mass: float
    total_mass: float
    length: float
    diameter: float
    propellant_density: float = 1750.0
    """kg/m^3 (ammonium perchlorate composites: 1,700-1,800)."""

    def __post_init__(self):
        t, f = np.asarray(self.time, float), np.asarray(self.thrust, float)
        problems = []
        if t.ndim != 1 or t.size < 2 or t.shape != f.shape:
            problems.append("needs at least two (time, thrust) points")
        elif not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
            problems.append("thrust curve contains NaN or infinite values")
        elif t[0] < 0 or np.any(np.diff(t) < 0):
            problems.append("times must start at or after 0 and never decrease")
        elif np.any(f < 0):
            problems.append("thrust must not be negative")
        if not 0 <= self.propellant_mass <= self.total_mass:
            problems.append(f"propellant mass {self.propellant_mass} kg must be between 0 and the total "
                            f"mass {self.total_mass} kg")
        if problems:
            raise ValueError(f"motor {self.name}: " + "; ".join(problems))
        # RASP files may repeat a time to mark a step; nudge repeats apart so the curve is a function.
        t = t.copy()
        t[1:][np.diff(t) == 0] += 1e-6
        if t[0] > 0:
            t, f = np.r_[0.0, t], np.r_[0.0, f]
        if f[-1] != 0:
            t, f = np.r_[t, t[-1] + 1e-6], np.r_[f, 0.0]
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "thrust", f)

    @property
    def impulse(self) -> np.ndarray:
        """Cumulative impulse (N s) at each time sample."""
        return np.r_[0.0, np.cumsum(np.diff(self.time) * 0.5 * (self.thrust[1:] + self.thrust[:-1]))]

    def impulse_at(self, t: ArrayLike) -> np.ndarray:
        """Impulse (N s) delivered by time(s) t: the exact integral of the piecewise-linear curve."""
        t = np.clip(np.asarray(t, dtype=float), self.time[0], self.time[-1])
        k = np.clip(np.searchsorted(self.time, t, side="right") - 1, 0, self.time.size - 2)
        dt = t - self.time[k]
        slope = (self.thrust[k + 1] - self.thrust[k]) / (self.time[k + 1] - self.time[k])
        return self.impulse[k] + self.thrust[k] * dt + 0.5 * slope * dt**2

    @property
    def total_impulse(self) -> float:
        return float(self.impulse[-1])

    @property
    def burn_time(self) -> float:
        return float(self.time[np.flatnonzero(self.thrust > 0)[-1] + 1])

    def reshaped(self, burn_time: float, total_impulse: float) -> Motor:
        """The same curve stretched in time to ``burn_time`` (s) and scaled in thrust to deliver
        ``total_impulse`` (N s): a static fire's shape for the flight motor's measured figures."""
        if self.total_impulse <= 0:
            raise ValueError(f"motor {self.name}: a curve without thrust cannot be reshaped")
        stretch = burn_time / self.burn_time
        scale = total_impulse / (self.total_impulse * stretch)
        return replace(self, time=self.time * stretch, thrust=self.thrust * scale)

    def cut_at(self, t_end: float) -> Motor:
        """The curve up to ``t_end`` (s) and no thrust after it: a burn ended (a valve closed) before the
        recorded curve does."""
        keep = self.time < t_end
        end = float(np.interp(t_end, self.time, self.thrust))
        return replace(self, time=np.r_[self.time[keep], t_end], thrust=np.r_[self.thrust[keep], end])

    def thrust_table(self) -> ColumnTable:
        return ColumnTable(self.time, {"thrust": self.thrust})

    def properties(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        """(mass kg, centre of mass m from the forward end, transverse and roll inertia about it kg m^2,
        mass flow kg/s) at times t (s from ignition), arrays."""
        impulse = self.impulse_at(t)
        burnt = impulse / max(self.total_impulse, 1e-300)
        mass = self.total_mass - self.propellant_mass * burnt
        mdot = self.propellant_mass * np.interp(t, self.time, self.thrust) / max(self.total_impulse, 1e-300)
        i_t, i_roll = motor_inertia(self, mass - (self.total_mass - self.propellant_mass))
        return mass, np.full_like(mass, self.length / 2), i_t, i_roll, mdot


TABLE_COLUMNS = ("thrust", "mass", "x_cm", "i_xx", "i_zz")


@dataclass(frozen=True)
class TabulatedMotor:
    """A motor as tables over time from ignition, linear between samples: thrust (N), the motor's mass
    (kg), its centre of mass (m from its forward end) and its inertia about that centre (kg m^2,
    transverse i_xx and roll i_zz). The mass flow is the mass's own rate; the nozzle is at the aft end
    of ``length`` (m); ``diameter`` (m) the exit's size for the base drag."""
    name: str
    time: np.ndarray
    thrust: np.ndarray
    mass: np.ndarray
    x_cm: np.ndarray
    i_xx: np.ndarray
    i_zz: np.ndarray
    length: float
    diameter: float

    def __post_init__(self):
        t = np.asarray(self.time, float)
        columns = {name: np.asarray(getattr(self, name), float) for name in TABLE_COLUMNS}
        problems = []
        if t.ndim != 1 or t.size < 2 or any(c.shape != t.shape for c in columns.values()):
            problems.append("needs at least two rows, every column as long as t")
        elif not all(np.all(np.isfinite(c)) for c in (t, *columns.values())):
            problems.append("contains NaN or infinite values")
        elif t[0] != 0 or np.any(np.diff(t) <= 0):
            problems.append("t must start at 0 and increase")
        elif np.any(columns["thrust"] < 0):
            problems.append("thrust must not be negative")
        elif np.any(columns["mass"] <= 0) or np.any(np.diff(columns["mass"]) > 0):
            problems.append("mass must be positive and never grow")
        elif np.any(columns["i_xx"] < 0) or np.any(columns["i_zz"] < 0):
            problems.append("inertia must not be negative")
        elif np.any(columns["x_cm"] < 0) or np.any(columns["x_cm"] > self.length):
            problems.append(f"x_cm must be on the motor (0 to its length {self.length:g} m)")
        if problems:
            raise ValueError(f"motor {self.name}: " + "; ".join(problems))
        object.__setattr__(self, "time", t)
        for name, column in columns.items():
            object.__setattr__(self, name, column)

    @property
    def propellant_mass(self) -> float:
        return float(self.mass[0] - self.mass[-1])

    @property
    def total_mass(self) -> float:
        return float(self.mass[0])

    @property
    def burn_time(self) -> float:
        return float(self.time[np.flatnonzero(self.thrust > 0)[-1] + 1]) if np.any(self.thrust > 0) else 0.0

    def thrust_table(self) -> ColumnTable:
        thrust = self.thrust if self.thrust[-1] == 0 else np.r_[self.thrust, 0.0]
        time = self.time if self.thrust[-1] == 0 else np.r_[self.time, self.time[-1] + 1e-6]
        return ColumnTable(time, {"thrust": thrust})

    def properties(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        """As Motor.properties, from the tables."""
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self.time, t, side="right") - 1, 0, self.time.size - 2)
        slope = np.diff(self.mass) / np.diff(self.time)
        inside = t < self.time[-1]
        mdot = np.where(inside, -slope[k], 0.0)
        return (*(np.interp(t, self.time, c) for c in (self.mass, self.x_cm, self.i_xx, self.i_zz)), mdot)


@dataclass(frozen=True)
class DryMass:
    """The rocket without its motor: mass (kg), centre of mass (m from the nose), inertia about its own
    centre of mass (kg m^2): i_xx = i_yy transverse, i_zz roll."""
    mass: float
    x_cm: float
    i_xx: float
    i_zz: float
    i_yy: float = None


def jet_damping(mass_flow: np.ndarray, x_nozzle: float, x_cm: np.ndarray) -> np.ndarray:
    """Jet-damping coefficient c_da = m_dot (x_nozzle - x_cm)^2 (kg m^2/s) of propellant leaving at
    ``mass_flow`` kg/s through a nozzle ``x_nozzle`` m from the nose tip, the centre of mass at ``x_cm``;
    a table's rounding that makes the mass rise for a sample is no inflow."""
    return np.clip(mass_flow, 0.0, None) * (x_nozzle - np.asarray(x_cm)) ** 2


def mass_properties(dry: DryMass, motor: Motor | TabulatedMotor | None = None, motor_position: float = 0.0,
                    samples: int = 200) -> ColumnTable:
    """ColumnTable of MASS_COLUMNS against time since ignition for a dry rocket carrying ``motor``
    with its forward end ``motor_position`` m from the nose tip (constant without a motor).

    c_da is the jet-damping coefficient m_dot (x_nozzle - x_cm)^2 (kg m^2/s).
    """
    if motor is None:
        i_yy = dry.i_xx if dry.i_yy is None else dry.i_yy
        values = {"mass": dry.mass, "x_cm": dry.x_cm, "i_xx": dry.i_xx, "i_yy": i_yy, "i_zz": dry.i_zz, "c_da": 0.0}
        return ColumnTable([0.0, 1.0], {name: np.full(2, values[name]) for name in MASS_COLUMNS})
    t = np.union1d(motor.time, np.linspace(0.0, motor.time[-1], samples))
    m_motor, x_own, i_motor_t, i_motor_roll, mdot = motor.properties(t)
    x_motor = motor_position + x_own
    mass = dry.mass + m_motor
    x_cm = (dry.mass * dry.x_cm + m_motor * x_motor) / mass
    i_yy_dry = dry.i_xx if dry.i_yy is None else dry.i_yy
    transfer = dry.mass * (dry.x_cm - x_cm) ** 2 + m_motor * (x_motor - x_cm) ** 2 + i_motor_t
    columns = {
        "mass": mass,
        "x_cm": x_cm,
        "i_xx": dry.i_xx + transfer,
        "i_yy": i_yy_dry + transfer,
        "i_zz": dry.i_zz + i_motor_roll,
        "c_da": jet_damping(mdot, motor_position + motor.length, x_cm),
    }
    return ColumnTable(t, {name: columns[name] for name in MASS_COLUMNS})


def motor_inertia(motor: Motor, propellant: float | np.ndarray) -> tuple[float | np.ndarray, float | np.ndarray]:
    """(transverse, roll) inertia (kg m^2) of the motor about its own centre with ``propellant`` kg
    (scalar or array) left: the case a thin tube of radius R, the grain a hollow cylinder from the core
    radius r to R, r^2 = R^2 - m / (rho pi L) (a grain too heavy for the bore is taken as solid)."""
    radius, length = motor.diameter / 2, motor.length
    case = motor.total_mass - motor.propellant_mass
    propellant = np.asarray(propellant, dtype=float)
    core2 = np.clip(radius**2 - propellant / (motor.propellant_density * np.pi * max(length, 1e-300)), 0.0, radius**2)
    grain_roll = 0.5 * propellant * (radius**2 + core2)
    grain_t = propellant * ((radius**2 + core2) / 4 + length**2 / 12)
    return grain_t + case * (radius**2 / 2 + length**2 / 12), grain_roll + case * radius**2
