"""Telemetry as a ground station receives it, put in time order and into the tracker's frame.

Samples arrive on several streams with their own latencies (a GNSS receiver's fixes, a barometer, an
accelerometer, the flight computer's events): each is held a while, then handed to the Tracker in time
order, so that streams a little out of step do not reject each other; one that comes later still is
the tracker's to reject. Streams fall out of step by their transport's delays, which are wall time: with
a ``clock`` (the ROS adapter's) each sample is held REORDER_S of it after it arrived, whatever the
replay's rate (a window in telemetry time would be ten times longer at 1x than at 10x); without one
(a recorded flight read in order) REORDER_S of telemetry time after the newest. The pad is where the fixes were before the launch
(their median, as rocket_sim.io.logs.gnss reads a track's), else the description's site; a barometer's
altitude is taken above its own pressure on the pad (the 1976 standard atmosphere's pressure altitude,
as an altimeter reports it). A receiver that has lost lock repeats its last fix: a repeat is no
measurement and is dropped.
"""
from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable

import numpy as np
import pymap3d

from rocket_sim.core.atmosphere import pressure_altitude
from rocket_sim.core.rocket import LaunchSite
from rocket_sim.stochastic.tracking import Tracker

REORDER_S = 0.2
"""s: how long a sample is held to be put in order; the least latency it adds to an update."""
PAD_SAMPLES = 50
"""The pad's position and pressure are the medians of at most this many samples before the launch."""


class Receiver:
    """Feeds ``tracker`` from raw samples: ``fix``, ``pressure``, ``altitude``, ``axial``, ``event``."""

    def __init__(self, tracker: Tracker, site: LaunchSite, reorder_s: float = REORDER_S,
                 clock: Callable[[], float] | None = None):
        self.tracker, self.site, self.reorder_s, self.clock = tracker, site, reorder_s, clock
        self._queue: list = []
        self._order = itertools.count()
        self._newest = -math.inf
        self._fixes: list[tuple[float, float, float]] = []
        self._pressures: list[float] = []
        self._last_fix: tuple[float, float] | None = None

    @property
    def pad(self) -> tuple[float, float, float]:
        """(latitude, longitude, altitude m) of the pad: the pre-launch fixes' median, else the site."""
        if not self._fixes:
            return self.site.latitude, self.site.longitude, self.site.altitude
        lat, lon, alt = np.median(np.array(self._fixes), axis=0)
        return float(lat), float(lon), float(alt) if math.isfinite(alt) else self.site.altitude

    def _push(self, t: float, kind: str, value: object) -> None:
        arrived = self.clock() if self.clock is not None else math.nan
        heapq.heappush(self._queue, (t, next(self._order), arrived, kind, value))
        if math.isfinite(t):
            self._newest = max(self._newest, t)
        self.due()

    def due(self) -> None:
        """Hand on what has been held long enough (the ROS adapter calls it on a timer too: the last
        samples of a flight have nothing after them to push them out)."""
        if self.clock is None:
            self.flush(self._newest - self.reorder_s)
            return
        held = self.clock() - self.reorder_s
        while self._queue and self._queue[0][2] <= held:
            t, _, _, kind, value = heapq.heappop(self._queue)
            self._deliver(t, kind, value)

    def fix(self, t: float, latitude: float, longitude: float, altitude: float) -> None:
        if self._last_fix == (latitude, longitude):
            return
        self._last_fix = (latitude, longitude)
        self._push(t, "fix", (latitude, longitude, altitude))

    def pressure(self, t: float, pascal: float) -> None:
        self._push(t, "pressure", pascal)

    def altitude(self, t: float, metres: float) -> None:
        """A flight computer's own altitude above the pad."""
        self._push(t, "altitude", metres)

    def axial(self, t: float, specific_force: float) -> None:
        self._push(t, "axial", specific_force)

    def event(self, t: float, name: str) -> None:
        self._push(t, "event", name)

    def flush(self, until: float = math.inf) -> None:
        """Hand the tracker every sample up to ``until`` (all of them by default), in time order."""
        while self._queue and (self._queue[0][0] <= until or not math.isfinite(self._queue[0][0])):
            t, _, _, kind, value = heapq.heappop(self._queue)
            self._deliver(t, kind, value)

    def _deliver(self, t: float, kind: str, value) -> None:
        tracker, launched = self.tracker, self.tracker.launch_time is not None
        if kind == "fix":
            latitude, longitude, altitude = value
            if not launched and all(math.isfinite(v) for v in (latitude, longitude)) and len(self._fixes) < PAD_SAMPLES:
                self._fixes.append((latitude, longitude, altitude if math.isfinite(altitude) else math.nan))
            lat0, lon0, alt0 = self.pad
            e, n, u = pymap3d.geodetic2enu(latitude, longitude, altitude if math.isfinite(altitude) else alt0,
                                           lat0, lon0, alt0)
            tracker.gnss(t, np.array([e, n, u if math.isfinite(altitude) else math.nan]))
        elif kind == "pressure":
            if not launched and math.isfinite(value) and len(self._pressures) < PAD_SAMPLES:
                self._pressures.append(value)
            ground = (float(pressure_altitude(np.median(self._pressures))) if self._pressures
                      else self.site.altitude)
            tracker.baro(t, float(pressure_altitude(value)) - ground if math.isfinite(value) else math.nan)
        elif kind == "altitude":
            tracker.baro(t, value)
        elif kind == "axial":
            tracker.axial(t, value)
        else:
            tracker.event(t, value)
