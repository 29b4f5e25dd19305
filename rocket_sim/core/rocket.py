"""The parameter database of the dynamic models (the paper's Tables 3 and 5) as plain data.

Everything here is in SI units, angles in radians, body positions from the nose tip (aft positive).
Building these objects from a file is the I/O layer's job (rocket_sim.io.config).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from rocket_sim.core.constants import EARTH_ROTATION_RATE
from rocket_sim.core.tables import ColumnTable, Table

MASS_COLUMNS = ("mass", "x_cm", "i_xx", "i_yy", "i_zz", "c_da")


def enu_direction(elevation: ArrayLike, azimuth: ArrayLike) -> np.ndarray:
    """Unit vector(s) (east, north, up), shape (..., 3), of a direction ``elevation`` rad above the
    horizontal and ``azimuth`` rad from north towards east: a tower's, an air start's."""
    elevation, azimuth = np.asarray(elevation, float), np.asarray(azimuth, float)
    ce = np.cos(elevation)
    return np.stack([ce * np.sin(azimuth), ce * np.cos(azimuth), np.sin(elevation)], axis=-1)


@dataclass(frozen=True)
class Aerodynamics:
    """Aerodynamic coefficients, each a Table over a subset of its allowed axes.

    c_a, c_n : axes among ("re", "alpha", "mach").  c_r : among ("re", "alpha_f", "mach").
    x_cp : among ("alpha", "mach"), m from the nose tip.  c_a_power_off replaces c_a once the
    motor has stopped; None keeps c_a.
    c_mq : among ("mach",): the pitch (and yaw) damping coefficient about the centre of pressure,
    per unit of the nondimensional rate omega d / (2 V), reference area a_rb and length d (the
    diameter): the damping moment is 1/2 rho V^2 a_rb d c_mq omega d / (2 V), negative c_mq damping.
    About the centre of mass the damping is larger by C_N_alpha (X_cp - X_cm)^2 (2 / d^2), the parallel
    axis part, which the model already has from the rotational velocity at the CP (eq. 13); c_mq is
    the spread of the normal force along the body, which one force at X_cp cannot express: for
    components at x_i, -(2 / d^2) sum C_N_alpha,i (x_i - X_cp)^2.
    c_lp : among ("mach",): a roll damping coefficient, the moment 1/2 rho V^2 a_rb d c_lp p d / (2 V)
    for the roll rate p, negative damping; beyond the fins' own damping, which the model has from the
    rotation's velocity at the fins (c_r at their angle of attack). 0 by default.
    A c_a without an "alpha" axis is its small-angle value; the model scales it by cos(alpha)
    so that a rocket flying backwards is pushed forwards.
    """
    c_a: Table
    c_n: Table
    x_cp: Table
    c_r: Table = field(default_factory=lambda: Table.constant(0.0))
    c_a_power_off: Table = None
    n_fin_points: int = 4
    c_mq: Table = field(default_factory=lambda: Table.constant(0.0))
    c_lp: Table = field(default_factory=lambda: Table.constant(0.0))


@dataclass(frozen=True)
class Geometry:
    """x_rb body length (m); a_rb reference area (m^2); x_f fin plane (m); r_f roll arm (m);
    eta fin cant (rad); x_accel accelerometer position (m)."""
    x_rb: float
    a_rb: float
    x_f: float
    r_f: float
    eta: float = 0.0
    x_accel: float = 0.0

    @property
    def diameter(self) -> float:
        return math.sqrt(4.0 * self.a_rb / math.pi)


@dataclass(frozen=True)
class Parachute:
    """A recovery device: drag coefficient c_d, area (m^2), opened ``delay`` seconds after its trigger,
    which is armed once the previous device has opened (the first: at liftoff): apogee (the default),
    an altitude on the way down (``deploy_altitude``, m above the pad), a flight time (``deploy_time``,
    s from the start of the flight) or a time after this configuration's motor burns out
    (``after_burnout``, s: a motor's ejection charge), or a descent faster than ``descent_rate`` (m/s).
    A time trigger may open it on the way up. Its C_D A grows linearly from the previous device's over
    ``inflation`` s. ``body_cda`` (m^2) is the airframe's own drag area hanging below it (None: computed
    from the rocket, rocket_sim.aero.descent)."""
    name: str
    c_d: float
    area: float
    deploy_altitude: float = None
    delay: float = 0.0
    deploy_time: float = None
    after_burnout: float = None
    descent_rate: float = None
    inflation: float = 0.0
    body_cda: float | None = None

    @property
    def at_apogee(self) -> bool:
        return self.deploy_altitude is None and self.descent_rate is None and self.trigger_time(0.0) is None

    def trigger_time(self, burnout_time: float) -> float | None:
        """The flight time (s) of a time trigger, for a motor burning out at ``burnout_time``; else None."""
        if self.deploy_time is not None:
            return self.deploy_time
        return None if self.after_burnout is None else burnout_time + self.after_burnout


@dataclass(frozen=True)
class DragDevice:
    """Air brakes or another drag device of drag area ``cda`` (C_D A, m^2 fully open) acting along the
    rocket's axis while open during the climb: opened at a flight time (``open_time``) or a time after
    the motor burns out (``open_after_burnout``), closed likewise (never: open until apogee). A
    ``commanded`` device opens only as a flight computer commands it (rocket_sim.flight.stepper), its
    actuator moving the deployment fraction at most ``rate`` per second, ``latency`` s after a command;
    in a flight without one it stays closed."""
    name: str
    cda: float
    open_time: float = None
    open_after_burnout: float = None
    close_time: float = None
    close_after_burnout: float = None
    commanded: bool = False
    rate: float = math.inf
    latency: float = 0.0

    def window(self, burnout_time: float) -> tuple[float, float]:
        """(open, close) flight times (s) for a motor burning out at ``burnout_time``."""
        def at(time, after):
            return time if time is not None else (burnout_time + after if after is not None else None)
        opening = at(self.open_time, self.open_after_burnout)
        closing = at(self.close_time, self.close_after_burnout)
        return (burnout_time if opening is None else opening), (math.inf if closing is None else closing)


@dataclass(frozen=True)
class Recovery:
    """Parachutes in deployment order. A deployed parachute replaces the previous one's C_D A_P:
    each altitude range has its own values (the paper's Table 5)."""
    parachutes: tuple = ()
    failure_probability: float = 0.0


@dataclass(frozen=True)
class RocketConfiguration:
    """One rigid body's parameter database (one of the paper's 'configurations').

    thrust : ColumnTable over time since ignition with column "thrust" (N).
    mass_properties : ColumnTable over time since ignition with MASS_COLUMNS (kg, m, kg m^2, kg m^2/s).
    ignition_time : flight time (s) at which this configuration's motor time starts.
    """
    name: str
    thrust: ColumnTable
    mass_properties: ColumnTable
    aero: Aerodynamics
    geometry: Geometry
    recovery: Recovery = Recovery()
    ignition_time: float = 0.0
    airframe: object = None
    """The components the tables were computed from (rocket_sim.aero), if any: for drawing."""
    drag_devices: tuple = ()
    """DragDevice: air brakes and the like."""

    @property
    def burnout_time(self) -> float:
        """Flight time of the last non-zero thrust sample."""
        t, thrust = self.thrust.axis, self.thrust.column("thrust")
        burning = np.flatnonzero(thrust > 0)
        if burning.size == 0:
            return self.ignition_time
        return self.ignition_time + t[min(burning[-1] + 1, t.size - 1)]

    def mass_at(self, t: float) -> float:
        return self.mass_properties(t - self.ignition_time)[0][0]

    def with_ignition(self, ignition_time: float) -> RocketConfiguration:
        return replace(self, ignition_time=ignition_time)


@dataclass(frozen=True)
class LaunchTower:
    """length (m), elevation above the horizon (rad), azimuth clockwise from north (rad); ``buttons``:
    the rail buttons' positions (m from the nose tip), () for a tower that guides the whole rocket."""
    length: float = 0.0
    elevation: float = math.pi / 2
    azimuth: float = 0.0
    buttons: tuple = ()

    def guided(self, body_length: float) -> float:
        """How far the rocket moves along the tower before it is free (m): the whole length, or, on a
        rail, until its last button (the aft-most) leaves the rail, the rocket's tail starting at the
        rail's foot."""
        if not self.buttons:
            return self.length
        return self.length - (body_length - max(self.buttons))

    def direction(self) -> tuple[float, float, float]:
        return tuple(float(v) for v in enu_direction(self.elevation, self.azimuth))


@dataclass(frozen=True)
class InitialState:
    """A flight that starts in the air (an air start, a drop test) instead of on the pad: at ``time``
    (s, flight time; the motor's ignition is on the same clock), position (m ENU from the pad),
    velocity (m/s ENU), the roll axis at ``elevation`` above the horizon and ``azimuth`` clockwise
    from north (rad), turned by ``roll`` about it (rad), and body_rates (rad/s, body x, y, z)."""
    time: float = 0.0
    position: tuple = (0.0, 0.0, 0.0)
    velocity: tuple = (0.0, 0.0, 0.0)
    elevation: float = math.pi / 2
    azimuth: float = 0.0
    roll: float = 0.0
    body_rates: tuple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class LaunchSite:
    """latitude, longitude (deg), altitude (m above mean sea level), launch time (aware datetime or None)."""
    latitude: float = 0.0
    longitude: float = 0.0
    altitude: float = 0.0
    time: object = None


@dataclass(frozen=True)
class Stages:
    """Two-stage flight: the complete rocket flies until ``separation_time``; then the upper stage
    (its motor igniting ``upper_ignition_delay`` later) and the booster fly on separately."""
    separation_time: float
    upper: RocketConfiguration
    booster: RocketConfiguration
    upper_ignition_delay: float = 0.0


@dataclass(frozen=True)
class Integration:
    """Tolerances, largest step (s), time limit (s), altitude limit (m above the pad) and step budget: a
    flight that climbs past ``max_altitude`` (by default the top of the standard atmosphere's table) has
    left the models, and one that takes ``max_steps`` steps (a tumbling, unstable rocket) is going
    nowhere: each is reported as failed, with its reason, rather than integrated further."""
    rtol: float = 1e-6
    atol: float = 1e-6
    max_step: float = 10.0
    max_time: float = 1200.0
    max_altitude: float = 85000.0
    max_steps: int = 100000


@dataclass(frozen=True)
class FlightConfig:
    """Everything one deterministic flight needs besides the atmosphere; ``weather`` names the
    description's default profile file, if it has one."""
    rocket: RocketConfiguration
    tower: LaunchTower = LaunchTower()
    site: LaunchSite = LaunchSite()
    stages: Stages = None
    integration: Integration = Integration()
    scenario: str = None
    weather: str = None
    source: str = "<memory>"
    gravity: str = "inverse_square"
    """The gravity law (rocket_sim.core.constants.GRAVITY_MODELS)."""
    initial: InitialState = None
    """Where a flight that does not start on the pad starts."""
    earth_rotation: bool = False
    """Fly in the pad's frame turning with the Earth (Coriolis and centrifugal forces)."""

    def frame_rotation(self) -> tuple[float, float, float]:
        """The Earth's rotation in the pad's ENU frame (rad/s, (3,)); zero when the frame is inertial."""
        if not self.earth_rotation:
            return (0.0, 0.0, 0.0)
        phi = math.radians(self.site.latitude)
        return (0.0, EARTH_ROTATION_RATE * math.cos(phi), EARTH_ROTATION_RATE * math.sin(phi))
