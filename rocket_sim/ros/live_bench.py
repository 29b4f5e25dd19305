"""The landing_predictor node following flight_sim over DDS, measured (``rocket-sim bench --live``):
how often it updates, how long after its telemetry each update arrives, and whether the landing lies
inside its 2 sigma ellipse. A benchmark's figures, printed, not a test's bounds."""
from __future__ import annotations

import bisect
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rocket_sim_msgs.msg import FlightEvent, LandingStatistics
from sensor_msgs.msg import NavSatFix

from rocket_sim.io.profile import default_forecast_path
from rocket_sim.ros.messages import EVENTS_QOS, LATCHED, seconds


def follow_flight_sim(factor: float = 10.0, publish_rate: float = 20.0, timeout: float = 600.0) -> dict:
    """Run landing_predictor, then flight_sim at ``factor`` x real time in the embedded forecast (both
    as processes), and measure the predictions from this process's subscriber."""
    os.environ.setdefault("FASTDDS_BUILTIN_TRANSPORTS", "SHM")
    os.environ.setdefault("ROS_DOMAIN_ID", str(os.getpid() % 80 + 10))
    binaries, forecast = Path(sys.executable).parent, default_forecast_path()
    predictor = subprocess.Popen([str(binaries / "landing_predictor"), "--ros-args", "-p", f"forecast:={forecast}"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    rclpy.init()
    node = rclpy.create_node("live_bench")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stats, events, fix_stamps, fix_walls = [], [], [], []

    def on_fix(msg):
        fix_stamps.append(seconds(msg))
        fix_walls.append(time.monotonic())
    node.create_subscription(LandingStatistics, "/landing/statistics", lambda m: stats.append((time.monotonic(), m)),
                             LATCHED)
    node.create_subscription(FlightEvent, "/flight_events", events.append, EVENTS_QOS)
    node.create_subscription(NavSatFix, "/navsat/fix", on_fix, QoSProfile(depth=10_000,
                                                                          reliability=ReliabilityPolicy.RELIABLE))
    sim = None
    try:
        deadline = time.monotonic() + timeout
        while not stats and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        sim = subprocess.Popen([str(binaries / "flight_sim"), "--ros-args", "-p", f"wind:={forecast}", "-p",
                                f"real_time_factor:={factor}", "-p", f"publish_rate:={publish_rate}", "-p",
                                "weather_timeout:=0.0"], stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        while sim.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 3.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
    finally:
        for process in (sim, predictor):
            if process is not None and process.poll() is None:
                process.send_signal(signal.SIGINT)
                process.wait(timeout=30)
        node.destroy_node()
        rclpy.shutdown()
    landed = next((e for e in events if e.name == "landed"), None)
    apogee = next((e for e in events if e.name == "apogee"), None)
    lags, inside = [], []
    for wall, msg in stats[1:]:
        k = bisect.bisect_left(fix_stamps, seconds(msg))
        if k < len(fix_walls):
            lags.append(wall - fix_walls[k])
        if landed is not None and apogee is not None and seconds(msg) > seconds(apogee):
            d = np.array([landed.position.x - msg.mean_east, landed.position.y - msg.mean_north])
            inside.append(float(d @ np.linalg.solve(np.reshape(msg.covariance, (2, 2)), d)) <= 4.0)
    flight = seconds(landed) if landed is not None else float("nan")
    return {"factor": factor, "flight_s": flight, "updates": len(stats) - 1, "lags_s": lags, "inside": inside,
            "sim_status": None if sim is None else sim.returncode}
