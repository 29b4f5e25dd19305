"""The common form of a recorded flight: specific force on body axes, rates, pressure or altitude,
each channel with its own time base (s from the start of the recording), SI units.

Body axes as in the simulator: x yaw, y pitch, z roll (nose forwards); a channel a unit does not
record is None, and a missing accelerometer axis is NaN.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from rocket_sim.core.atmosphere import pressure_altitude
from rocket_sim.core.constants import G0

if TYPE_CHECKING:  # gnss.py attaches tracks to logs: it imports this module
    from rocket_sim.io.logs.gnss import GnssTrack

APOGEE_MEDIAN_S = 0.5
"""s: the running median an apogee is read from."""


@dataclass
class FlightLog:
    source: str
    accel_time: np.ndarray = None
    specific_force: np.ndarray = None
    """(n, 3) m/s^2, what the accelerometer measures: +g along the roll axis at rest on the pad."""
    gyro_time: np.ndarray = None
    angular_rate: np.ndarray = None
    """(n, 3) rad/s."""
    baro_time: np.ndarray = None
    pressure: np.ndarray = None
    """Pa."""
    altitude: np.ndarray = None
    """m above the launch site."""
    velocity_time: np.ndarray = None
    velocity: np.ndarray = None
    """m/s along the flight path, as the unit reports it (or the simulation's speed)."""
    landing: tuple[float, float] | None = None
    """(east, north) m from the pad where the body came down, when known (GPS, recovery, simulation)."""
    ground_track: tuple = None
    """(t, east, north): (n,) arrays, the horizontal path in m from the pad on this log's clock (a GNSS
    track's, or the simulation's)."""
    gnss: GnssTrack | None = None
    """The GnssTrack the ground track came from (rocket_sim.io.logs.gnss), for /navsat/fix."""
    events: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    format: str = ""
    """What the file was read as ('Featherweight Raven export', a column map), for the reports."""
    _apogee: tuple = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self.altitude is None and self.pressure is not None and len(self.pressure):
            # A barometer without an altitude column (CATS): altitude above the first sample, as an
            # altimeter would give it.
            z = pressure_altitude(self.pressure)
            self.altitude = z - z[0]
            self.warnings.append("altitude derived from pressure (1976 standard atmosphere), 0 at the first sample")

    @property
    def has_altitude(self) -> bool:
        return self.altitude is not None and bool(np.isfinite(self.altitude).any())

    @property
    def has_axial(self) -> bool:
        return self.specific_force is not None and bool(np.isfinite(self.specific_force[:, 2]).any())

    @property
    def launch_time(self) -> float:
        """s: from the rise of the axial specific force, or of the altitude when there is no accelerometer."""
        if self.has_axial:
            return detect_launch(self.accel_time, self.specific_force[:, 2])
        if self.altitude is None:
            raise ValueError("the log has neither an axial accelerometer nor an altitude")
        return detect_altitude_launch(self.baro_time, self.altitude)

    def apogee(self) -> tuple[float, float]:
        """(time s, altitude m) of the highest point of the altitude's running median over
        APOGEE_MEDIAN_S: a spike of a few samples (an ejection charge's pressure pulse) does not set it."""
        t, z = self.baro_time, self.altitude
        key = (id(t), id(z), z.size)
        if self._apogee is not None and self._apogee[0] == key:
            return self._apogee[1]
        peak = np.nanmax(z)
        top = np.flatnonzero(z >= (0.5 * peak if peak > 0 else peak))  # the upper half: no median needed elsewhere
        lo = np.searchsorted(t, t[top] - APOGEE_MEDIAN_S / 2, "left")
        hi = np.searchsorted(t, t[top] + APOGEE_MEDIAN_S / 2, "right")
        smooth = np.array([np.median(z[a:b]) for a, b in zip(lo, hi)])
        k = int(np.argmax(smooth))
        self._apogee = (key, (float(t[top[k]]), float(smooth[k])))
        return self._apogee[1]

    def raw_apogee(self) -> tuple[float, float]:
        """(time s, altitude m) of the highest altitude sample, reported beside ``apogee``."""
        k = int(np.nanargmax(self.altitude))
        return float(self.baro_time[k]), float(self.altitude[k])


def detect_launch(t: np.ndarray, axial: np.ndarray, threshold: float = 3.0 * G0, rise: float = 1.5 * G0) -> float:
    """Time of launch from the axial specific force (m/s^2): the first sample above ``threshold``
    marks the boost; the launch is the last sample before it still below ``rise`` (about 0.5 g above
    the pad reading), which finds the start of the rise rather than a point part-way up it."""
    above = np.flatnonzero(axial > threshold)
    if above.size == 0:
        raise ValueError(f"no launch in the log: the axial specific force never exceeds {threshold / G0:.1f} g")
    first = above[0]
    quiet = np.flatnonzero(axial[:first] < rise)
    return float(t[quiet[-1]] if quiet.size else t[first])


def detect_altitude_launch(t: np.ndarray, altitude: np.ndarray, threshold: float = 10.0) -> float:
    """Time of launch from a barometric altitude (m above the pad): the last sample at or below the
    pad's level before the altitude first exceeds ``threshold``; the pad level is the median of the
    samples before that, so an offset or drift of the sensor on the pad does not move the launch."""
    above = np.flatnonzero(altitude > threshold)
    if above.size == 0:
        raise ValueError(f"no launch in the log: the altitude never exceeds {threshold:g} m")
    first = above[0]
    pad = np.median(altitude[:first]) if first else altitude[0]
    still = np.flatnonzero(altitude[:first] <= pad + 0.5)
    return float(t[still[-1]] if still.size else t[first])
