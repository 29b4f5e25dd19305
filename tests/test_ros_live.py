"""The landing_predictor node over real DDS between processes: following flight_sim at 10x real time
(the truth known exactly: the flight's own landing event), with bad telemetry injected into its
topics, and refusing bad parameters."""
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("rocket_sim_msgs")

os.environ["FASTDDS_BUILTIN_TRANSPORTS"] = "SHM"
os.environ["ROS_DOMAIN_ID"] = str(10 + (os.getpid() + 41) % 80)
os.environ["RCUTILS_COLORIZED_OUTPUT"] = "0"

from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rocket_sim_msgs.msg import FlightEvent, LandingStatistics  # noqa: E402
from ros_nodes import BIN, interrupt, node_and_executor, spin_until, start  # noqa: E402
from sensor_msgs.msg import NavSatFix  # noqa: E402

from rocket_sim.io.config import default_rocket_path, load_rocket  # noqa: E402
from rocket_sim.ros.messages import EVENTS_QOS, LATCHED, geodetic, header, seconds  # noqa: E402

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parent.parent
FORECAST = ROOT / "rocket_sim" / "data" / "weather" / "default_forecast.csv"


@pytest.fixture(scope="module")
def ros():
    yield from node_and_executor("landing_predictor_test")


@pytest.mark.slow
def test_the_predictor_follows_flight_sim_at_10x_and_shrugs_off_bad_fixes(ros):
    node, executor = ros
    stats, events = [], []
    node.create_subscription(LandingStatistics, "/landing/statistics", stats.append, LATCHED)
    node.create_subscription(FlightEvent, "/flight_events", events.append, EVENTS_QOS)
    glitches = node.create_publisher(NavSatFix, "/navsat/fix", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    predictor = start("landing_predictor", f"forecast:={FORECAST}")
    sim = None
    try:
        assert spin_until(executor, lambda: stats, 120), "no preflight prediction"
        assert stats[0].scenario == "live pad" and stats[0].ellipse_2sigma.semi_major > 0
        sim = start("flight_sim", f"wind:={FORECAST}", "real_time_factor:=10.0", "publish_rate:=20.0",
                    "weather_timeout:=0.0")
        assert spin_until(executor, lambda: sim.poll() is not None, 240), "flight_sim did not finish"
        spin_until(executor, lambda: False, 3.0)
        assert sim.returncode == 0 and predictor.poll() is None
        # On the ground, after the flight: a fix 10 km away, one of NaNs, then the fixes where it landed.
        landed = next(e for e in events if e.name == "landed")
        t, site = seconds(landed) + 1.0, load_rocket(default_rocket_path()).site
        lat, lon, alt = geodetic(np.array([[landed.position.x, landed.position.y, 0.0]]), site)
        before = len(stats)
        glitches.publish(NavSatFix(header=header(t, "map"), latitude=float(lat[0]) + 0.09, longitude=float(lon[0]),
                                   altitude=float(alt[0])))
        glitches.publish(NavSatFix(header=header(t + 0.01, "map"), latitude=math.nan, longitude=0.0, altitude=0.0))
        for k in range(1, 61):
            glitches.publish(NavSatFix(header=header(t + 0.1 * k, "map"), latitude=float(lat[0]) + 1e-9 * k,
                                       longitude=float(lon[0]), altitude=float(alt[0])))
        spin_until(executor, lambda: len(stats) > before + 1, 30.0)
        spin_until(executor, lambda: False, 2.0)
        after = [m for m in stats[before:] if seconds(m) > t]
    finally:
        output, _ = interrupt(predictor, sim)
    Path(os.environ.get("LIVE_TEST_LOG", os.devnull)).write_text(output)
    assert predictor.returncode == 0, output[-2000:]
    assert "sigma from the estimate: rejected" in output and "NaN" in output
    apogee = next(e for e in events if e.name == "apogee")
    truth = np.array([landed.position.x, landed.position.y])
    live = [m for m in stats[1:] if m.scenario == "live descent" and seconds(m) > seconds(apogee) + 3.0]
    assert len(live) >= 10
    stamps = [seconds(m) for m in stats[1:]]
    assert stamps == sorted(stamps)
    for m in live:
        d = truth - np.array([m.mean_east, m.mean_north])
        assert d @ np.linalg.solve(np.reshape(m.covariance, (2, 2)), d) <= 4.0, (seconds(m), d)
    last = live[-1]
    assert math.hypot(*(truth - [last.mean_east, last.mean_north])) < 50.0
    # The fix 10 km away moved nothing: the prediction after it is at the landing still.
    assert after and all(math.hypot(*(truth - [m.mean_east, m.mean_north])) < 10.0 for m in after)


def test_bad_parameters_are_one_line():
    done = subprocess.run([str(BIN / "landing_predictor"), "--ros-args", "-p", "rate:=0.0"], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 2 and "rate" in done.stderr + done.stdout and "Traceback" not in done.stderr
    missing = subprocess.run([str(BIN / "landing_predictor"), "--ros-args", "-p", "rocket:=/nonexistent.yaml"],
                             capture_output=True, text=True, timeout=120)
    assert missing.returncode == 2 and "nonexistent.yaml" in missing.stderr + missing.stdout


@pytest.mark.slow
def test_a_real_flight_replayed_into_the_predictor_closes_on_its_landing(ros):
    """Hedy 2025's CATS log and GNSS track through avionics_replay at 10x into the node (its
    description, its ERA5 weather): once the receiver is back from its 60 s freeze after the apogee
    (at 106 s; five fixes running believed over the estimate, at 1 Hz) the prediction is within 150 m of
    where the track ended (35 m up), and its last within 60 m."""
    from rocket_sim.analysis.fleet import default_fleet_path, load_fleet
    from rocket_sim.analysis.live_replay import truth
    from rocket_sim.io.logs.gnss import attach_track, load_gnss
    node, executor = ros
    hedy = next(f for f in load_fleet(default_fleet_path()) if f.name == "hedy_2025")
    log = hedy.flight_log()
    attach_track(log, load_gnss(hedy.gnss))
    end = truth(log)
    stats = []
    node.create_subscription(LandingStatistics, "/landing/statistics", stats.append, LATCHED)
    predictor = start("landing_predictor", f"rocket:={hedy.rocket}")
    replay = None
    try:
        assert spin_until(executor, lambda: stats, 120), "no preflight prediction"
        replay = start("avionics_replay", f"log:={hedy.log['file']}", f"gnss:={hedy.gnss}", "rate_factor:=10.0")
        assert spin_until(executor, lambda: replay.poll() is not None, 240), "avionics_replay did not finish"
        spin_until(executor, lambda: False, 3.0)
        assert replay.returncode == 0
    finally:
        output, _ = interrupt(predictor, replay)
    assert predictor.returncode == 0, output[-2000:]
    back = [m for m in stats[1:] if seconds(m) > log.launch_time + 115.0]
    assert len(back) >= 5
    misses = [math.hypot(end["east_m"] - m.mean_east, end["north_m"] - m.mean_north) for m in back]
    assert max(misses) < 150.0 and misses[-1] < 60.0, misses
