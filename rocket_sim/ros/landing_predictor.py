"""``landing_predictor``: where will it land, from the telemetry, while it is still in the air.

Subscribes to what flight_sim and avionics_replay publish (``navsat/fix``, ``pressure``, ``altitude``
(rocket_sim_msgs/Altitude: stamped, so that it can be put in time order with the rest), ``imu/data``,
``flight_events``; any may be missing or late), feeds rocket_sim.stochastic.receiver's
Receiver and Tracker, and at ``rate`` predictions a second of telemetry time runs
rocket_sim.stochastic.live's Monte Carlo forward from the estimate in a worker thread. It publishes
``landing/statistics`` (LandingStatistics), ``landing/points`` (PoseArray), ``landing/markers``
(MarkerArray), ``landing/impact_point`` (PointStamped, the vacuum ballistic impact point) and
``landing/fix`` (NavSatFix of the predicted mean, for a map), each stamped with the telemetry time it
used, and ``landing/estimate`` (Odometry: the filter's position and velocity with their covariance,
at ESTIMATE_HZ of telemetry time). A prediction due while the last is still running is skipped: the next starts from the newest
state, and a WARN says how many were skipped.
"""
from __future__ import annotations

import math
import sys
import threading
import time

import numba
from geometry_msgs.msg import Point, PointStamped, PoseArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rocket_sim_msgs.msg import Altitude, FlightEvent, LandingStatistics
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix
from visualization_msgs.msg import MarkerArray

from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.profile import default_forecast_path, load_forecast
from rocket_sim.io.uncertainty import resolve_uncertainty
from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model
from rocket_sim.ros.messages import (
    EVENTS_QOS,
    LATCHED,
    geodetic,
    header,
    landing_markers,
    landing_poses,
    seconds,
    statistics_message,
)
from rocket_sim.ros.params import declare, fast_executor, integer, nonempty, number, run_node
from rocket_sim.stochastic.live import N_ASCENT, N_DESCENT, LivePredictor, Prediction
from rocket_sim.stochastic.receiver import REORDER_S, Receiver
from rocket_sim.stochastic.tracking import Tracker

ESTIMATE_HZ = 10.0
TELEMETRY_IN = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
"""Reliable (it matches flight_sim's and avionics_replay's publishers) but a short queue: a predictor that
cannot keep up with a fast replay takes the newest samples and its queue drops the older ones, so it
never falls behind the telemetry (the filter predicts over what it missed)."""


class LandingPredictor(Node):
    NAME = "landing_predictor"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            "rocket": ("", "rocket description YAML; empty: the embedded demo rocket"),
            "forecast": ("", "forecast profile; empty: the description's launch.weather, else the embedded one"),
            "wind_model": ("", "wind uncertainty model JSON; empty: the shipped one"),
            "uncertainty": ("fleet", "parameter uncertainty: fleet, paper or a calibrate file", nonempty),
            "rate": (1.0, "predictions per second of telemetry time", number(0.01, 20.0)),
            "n_ascent": (N_ASCENT, "flights a prediction flies before the apogee", integer(10, 100000)),
            "n_descent": (N_DESCENT, "flights a prediction flies after it", integer(10, 100000)),
            "seed": (1, "random seed of the predictions", integer(0, 2**62)),
            "reorder_s": (REORDER_S, "s (wall time) samples are held to be put in time order", number(0.0, 5.0)),
            "frame_id": ("map", "frame of the predicted positions (ENU from the pad)", nonempty),
            "threads": (1, "threads a prediction's Monte Carlo takes (the others keep the telemetry moving)",
                        integer(1, 256)),
        })
        self.p = p
        config = load_rocket(p["rocket"] or default_rocket_path())
        forecast = load_forecast(p["forecast"] or config.weather or default_forecast_path(), config.site)
        uncertainty, _ = resolve_uncertainty(p["uncertainty"])
        self.predictor = LivePredictor(config, forecast, load_wind_model(p["wind_model"] or default_wind_model_path()),
                                       uncertainty.sigmas, uncertainty.means, seed=p["seed"], n_ascent=p["n_ascent"],
                                       n_descent=p["n_descent"])
        self.site = config.site
        self.lock = threading.Lock()
        self.tracker = Tracker(burnout_time=self.predictor.burnout, warn=self.get_logger().warn)
        self.receiver = Receiver(self.tracker, config.site, p["reorder_s"], clock=time.monotonic)
        self.create_timer(0.05, lambda: self._take(self.receiver.due))
        self.stopping, self.idle = threading.Event(), threading.Event()
        self.idle.set()
        self.next_at, self.skipped, self.baro_source = None, 0, None
        self.out = {"statistics": self.create_publisher(LandingStatistics, "landing/statistics", LATCHED),
                    "points": self.create_publisher(PoseArray, "landing/points", LATCHED),
                    "markers": self.create_publisher(MarkerArray, "landing/markers", LATCHED),
                    "impact": self.create_publisher(PointStamped, "landing/impact_point", LATCHED),
                    "fix": self.create_publisher(NavSatFix, "landing/fix", LATCHED),
                    "estimate": self.create_publisher(Odometry, "landing/estimate", TELEMETRY_IN)}
        self.estimate_at = -math.inf
        self.create_subscription(NavSatFix, "navsat/fix", self._on_fix, TELEMETRY_IN)
        self.create_subscription(FluidPressure, "pressure", self._on_pressure, TELEMETRY_IN)
        self.create_subscription(Altitude, "altitude", self._on_altitude, TELEMETRY_IN)
        self.create_subscription(Imu, "imu/data", self._on_imu, TELEMETRY_IN)
        self.create_subscription(FlightEvent, "flight_events", self._on_event, EVENTS_QOS)
        self._start(lambda: self.predictor.preflight(), 0.0)
        self.get_logger().info(f"predicting the landing of {config.rocket.name} at {p['rate']:g} Hz of telemetry")

    # Telemetry in: each callback hands one sample to the receiver, then sees whether a prediction is due.
    def _on_fix(self, msg):
        self._take(lambda: self.receiver.fix(seconds(msg), msg.latitude, msg.longitude, msg.altitude))

    def _on_pressure(self, msg):
        if self._baro("pressure"):
            self._take(lambda: self.receiver.pressure(seconds(msg), msg.fluid_pressure))

    def _on_altitude(self, msg):
        if self._baro("altitude"):
            self._take(lambda: self.receiver.altitude(seconds(msg), msg.altitude))

    def _baro(self, source: str) -> bool:
        """Whether this barometer topic is the one taken: the first to come (a flight computer's altitude
        is its barometer's pressure again; the same sensor twice would count it twice)."""
        self.baro_source = self.baro_source or source
        return self.baro_source == source

    def _on_imu(self, msg):
        self._take(lambda: self.receiver.axial(seconds(msg), msg.linear_acceleration.z))

    def _on_event(self, msg):
        self._take(lambda: self.receiver.event(seconds(msg), msg.name))

    def _take(self, feed):
        with self.lock:
            feed()
            tracker = self.tracker
            if tracker.time >= self.estimate_at and math.isfinite(tracker.time):
                self.estimate_at = tracker.time + 1.0 / ESTIMATE_HZ
                self.out["estimate"].publish(self._odometry())
            if tracker.launch_time is None:
                return
            since = tracker.time - tracker.launch_time
            if self.next_at is None:
                self.next_at = since
            if since < self.next_at:
                return
            self.next_at = since + 1.0 / self.p["rate"]
            if not self.idle.is_set():
                self.skipped += 1
                if self.skipped in (1, 10, 100) or self.skipped % 1000 == 0:
                    self.get_logger().warn(f"a prediction is still running: {self.skipped} skipped so far, the next "
                                           f"starts from the newest state")
                return
            estimate, stamp = tracker.for_prediction(), tracker.time
        self._start(lambda: self.predictor.predict(estimate), stamp)

    def _odometry(self) -> Odometry:
        x, P, frame = self.tracker.x, self.tracker.P, self.p["frame_id"]
        msg = Odometry(header=header(self.tracker.time, frame), child_frame_id="base_link")
        msg.pose.pose.position = Point(x=float(x[0]), y=float(x[1]), z=float(x[2]))
        msg.pose.pose.orientation.w = 1.0
        msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = (float(v) for v in x[3:6])
        for k in range(3):  # position and linear velocity; the attitude is not estimated (-1: REP 145's unknown)
            for j in range(3):
                msg.pose.covariance[6 * k + j] = float(P[k, j])
                msg.twist.covariance[6 * k + j] = float(P[3 + k, 3 + j])
            msg.pose.covariance[6 * (3 + k) + 3 + k] = -1.0
        return msg

    def _start(self, work, stamp: float) -> None:
        self.idle.clear()

        def run():
            try:
                # Thread-local in numba: this worker's parallel regions only.
                numba.set_num_threads(min(self.p["threads"], numba.config.NUMBA_NUM_THREADS))
                if not self.stopping.is_set():
                    self._publish(work(), stamp)
            except Exception as exc:  # a prediction that fails must not take the node down: said, and skipped
                self.get_logger().error(f"prediction at {stamp:.2f} s failed: {type(exc).__name__}: {exc}")
            finally:
                self.idle.set()
        threading.Thread(target=run, daemon=True).start()

    def _publish(self, prediction: Prediction, stamp: float) -> None:
        summary = {**prediction.summary, "seed": self.p["seed"], "scenario": f"live {prediction.phase}"}
        frame = self.p["frame_id"]
        self.out["statistics"].publish(statistics_message(summary, self.site, stamp, frame))
        self.out["points"].publish(landing_poses(prediction.points, stamp, frame))
        if "landing_cov" in summary:
            mean = (summary["landing_mean_east_m"], summary["landing_mean_north_m"])
            self.out["markers"].publish(landing_markers(prediction.points, mean, summary["landing_cov"], stamp, frame))
            lat, lon, _ = geodetic([[mean[0], mean[1], 0.0]], self.site)
            self.out["fix"].publish(NavSatFix(header=header(stamp, frame), latitude=float(lat[0]),
                                              longitude=float(lon[0]), altitude=float(self.site.altitude)))
        east, north = prediction.impact_point
        self.out["impact"].publish(PointStamped(header=header(stamp, frame), point=Point(x=float(east), y=float(north))))
        for note in prediction.notes:
            self.get_logger().info(note)
        self.get_logger().debug(f"prediction at {stamp:.2f} s ({prediction.phase}) took {prediction.cost_s:.3f} s")

    def wait_idle(self, timeout: float) -> None:
        self.idle.wait(timeout)


def main(args: list[str] | None = None) -> int:
    return run_node(LandingPredictor, None, args, executor=lambda node: fast_executor())


if __name__ == "__main__":
    sys.exit(main())
