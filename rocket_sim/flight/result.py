"""Flight results: the segments each block integrated, the events, and the Table 8 summary."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from rocket_sim.core.rocket_model import RocketModel, attitude

OUTPUT_COLUMNS = (
    "t", "x", "y", "z", "vx", "vy", "vz", "qs", "qx", "qy", "qz", "wx", "wy", "wz",
    "alpha", "mach", "accel_x", "accel_y", "accel_z", "ax", "ay", "az", "thrust", "mass",
)
"""Time histories recorded for every accepted step. x, y, z: position ENU (m); v*: velocity (m/s);
q*: orientation; w*: angular velocity in body axes (rad/s); alpha: angle of attack (rad); mach;
accel_*: accelerometer specific force in body axes (m/s^2); a*: acceleration of the centre of mass,
ENU (m/s^2). Quantities a three-degree-of-freedom segment does not model are NaN."""


@dataclass
class FlightEvent:
    name: str
    t: float
    position: np.ndarray
    velocity: np.ndarray
    body: str

    def as_dict(self) -> dict:
        return {"name": self.name, "t": self.t, "position": [float(v) for v in self.position],
                "velocity": [float(v) for v in self.velocity], "body": self.body}


@dataclass
class Solution:
    """Accepted steps of one phase: t (n,) s and the states y (n, m)."""
    t: np.ndarray
    y: np.ndarray


@dataclass
class Segment:
    """One block's integration: a model, its phase name and the integrator's Solution."""
    body: str
    phase: str
    model: object
    solution: object

    @cached_property
    def outputs(self) -> np.ndarray:
        """(n, len(OUTPUT_COLUMNS)) array of the recorded time histories."""
        sol, model = self.solution, self.model
        rows = np.full((sol.t.size, len(OUTPUT_COLUMNS)), np.nan)
        rows[:, 0] = sol.t
        rows[:, 1:4] = sol.y[:, 0:3]
        if isinstance(model, RocketModel):
            for k, (t, y) in enumerate(zip(sol.t, sol.y)):
                f = model.forces(t, y)
                rows[k, 4:7] = f.velocity
                rows[k, 7:11] = attitude(y)
                rows[k, 11:14] = f.omega_body
                rows[k, 14] = f.alpha
                rows[k, 15] = f.mach
                rows[k, 16:19] = model.accelerometer(t, y, f)
                rows[k, 19:22] = [(dp - f.mass_rate * v) / f.mass for dp, v in zip(f.dydt[7:10], f.velocity)]
                rows[k, 22] = f.thrust
                rows[k, 23] = f.mass
        else:
            rows[:, 4:7] = sol.y[:, 3:6] / model.mass
            for k, (t, y) in enumerate(zip(sol.t, sol.y)):
                rows[k, 19:22] = np.asarray(model(t, y)[3:6]) / model.mass
            rows[:, 22] = 0.0
            rows[:, 23] = model.mass
        return rows

    def column(self, name: str) -> np.ndarray:
        return self.outputs[:, OUTPUT_COLUMNS.index(name)]


@dataclass
class Body:
    """One flying body's history: 'rocket', or 'upper' and 'booster' after a staging."""
    name: str
    segments: list = field(default_factory=list)
    events: list = field(default_factory=list)
    nfev: int = 0

    def history(self) -> tuple[np.ndarray, list[str]]:
        """(n, len(OUTPUT_COLUMNS)) outputs of all segments in time order, and each row's phase."""
        rows = [seg.outputs for seg in self.segments]
        phases = [seg.phase for seg in self.segments for _ in range(seg.solution.t.size)]
        return np.vstack(rows), phases

    def event(self, name: str) -> FlightEvent | None:
        return next((ev for ev in self.events if ev.name == name), None)


@dataclass
class FlightResult:
    """Result of a scenario. ``bodies`` maps names to Body; ``main`` names the payload-carrying body."""
    scenario: str
    bodies: dict
    main: str = "rocket"
    config: object = None
    nfev: int = 0

    @property
    def events(self) -> list[FlightEvent]:
        return sorted((ev for body in self.bodies.values() for ev in body.events), key=lambda ev: ev.t)

    def summary(self, body: str | None = None) -> dict:
        """The Table 8 quantities (and a few more) of one body, SI units, as a flat dict."""
        b = self.bodies[body or self.main]
        h, phases = b.history()
        col = OUTPUT_COLUMNS.index
        speed = np.linalg.norm(h[:, col("vx"):col("vz") + 1], axis=1)
        accel = np.linalg.norm(h[:, col("ax"):col("az") + 1], axis=1)
        apogee, landed, clear = b.event("apogee"), b.event("landed"), b.event("tower_clear")
        ascent = h[:, 0] <= (apogee.t if apogee else np.inf)
        summary = {
            "scenario": self.scenario,
            "body": b.name,
            "apogee_m": float(apogee.position[2]) if apogee else float(np.nanmax(h[:, col("z")])),
            "time_to_apogee_s": float(apogee.t) if apogee else math.nan,
            "max_speed_mps": _peak(speed[ascent]),
            "max_mach": _peak(h[ascent, col("mach")]),
            "max_acceleration_mps2": _peak(accel[ascent]),
            "tower_clear_speed_mps": float(np.linalg.norm(clear.velocity)) if clear else math.nan,
            "flight_time_s": float(landed.t) if landed else math.nan,
            "landing_east_m": float(landed.position[0]) if landed else math.nan,
            "landing_north_m": float(landed.position[1]) if landed else math.nan,
            "landing_speed_mps": float(np.linalg.norm(landed.velocity)) if landed else math.nan,
            "static_margin_cal": self._static_margin(b, clear),
            "parachute_failed": any(ev.name == "parachute_failure" for ev in b.events),
        }
        return summary

    def _static_margin(self, body, clear):
        if clear is None:
            return math.nan
        seg = next(s for s in body.segments if isinstance(s.model, RocketModel))
        cfg = seg.model.config
        x_cm = cfg.mass_properties(clear.t - cfg.ignition_time)[0][1]
        speed = float(np.linalg.norm(clear.velocity))
        sound = seg.model.atmosphere.speed_of_sound(seg.model.atmosphere(float(clear.position[2]))[1])
        x_cp = cfg.aero.x_cp({"alpha": 0.0, "mach": speed / sound})
        return float((x_cp - x_cm) / cfg.geometry.diameter)


def _peak(values):
    """The largest finite value, NaN when there is none (an air start's climb of no rows in 6 DOF)."""
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else math.nan
