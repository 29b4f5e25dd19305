"""The ground_station node's Foxglove WebSocket, read by a client that speaks the protocol as a Foxglove
client does (the foxglove.sdk.v1 subprotocol: subscribe by advertised channel, decode the JSON
messages): the track and the predicted ellipse in latitude and longitude, checked back against the ROS
messages with pymap3d."""
import asyncio
import json
import os
import re
import signal
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pymap3d
import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("rocket_sim_msgs")
websockets = pytest.importorskip("websockets")
pytest.importorskip("foxglove")

os.environ["FASTDDS_BUILTIN_TRANSPORTS"] = "SHM"
os.environ["ROS_DOMAIN_ID"] = str(10 + (os.getpid() + 23) % 80)

from geometry_msgs.msg import Point, Pose, PoseArray  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rocket_sim_msgs.msg import LandingStatistics  # noqa: E402
from sensor_msgs.msg import NavSatFix  # noqa: E402

from rocket_sim.ros.messages import LATCHED, header  # noqa: E402

pytestmark = pytest.mark.ros
BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parent.parent
SITE = (39.39, -8.29, 120.0)
MEAN, COV = np.array([400.0, -250.0]), np.array([[90000.0, 20000.0], [20000.0, 40000.0]])


def _port(process, deadline):
    """The port the node logs it listens on."""
    found = []

    def read():
        for line in process.stdout:
            match = re.search(r"ws://[\d.]+:(\d+)", line)
            if match:
                found.append(int(match.group(1)))
                return
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(max(0.0, deadline - time.monotonic()))
    assert found, "the ground station did not say its port"
    return found[0]


async def _collect(port, topics, seconds):
    """{topic: [decoded JSON messages]} of ``topics`` over ``seconds``, as a Foxglove client subscribes."""
    out = {t: [] for t in topics}
    async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"]) as ws:
        channels, subscribed, end = {}, {}, time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                frame = await asyncio.wait_for(ws.recv(), timeout=0.5)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                message = json.loads(frame)
                if message.get("op") == "advertise":
                    for channel in message["channels"]:
                        channels[channel["topic"]] = channel
                    wanted = [(k, channels[t]) for k, t in enumerate(topics) if t in channels and t not in subscribed]
                    for k, channel in wanted:
                        subscribed[channel["topic"]] = k
                    if wanted:
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                            {"id": k, "channelId": c["id"]} for k, c in wanted]}))
                continue
            opcode, subscription = frame[0], struct.unpack_from("<I", frame, 1)[0]
            if opcode == 1:  # message data: op, subscription id, log time (ns), payload
                topic = topics[subscription]
                out[topic].append(json.loads(frame[13:]))
    return out, channels


def test_the_ground_station_serves_the_track_and_the_ellipse_to_a_foxglove_client():
    station = subprocess.Popen([str(BIN / "ground_station"), "--ros-args", "-p", "port:=0"], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    rclpy.init()
    node = rclpy.create_node("ground_station_test")
    try:
        port = _port(station, time.monotonic() + 60)
        fixes = node.create_publisher(NavSatFix, "/navsat/fix", QoSProfile(depth=100,
                                                                           reliability=ReliabilityPolicy.RELIABLE))
        points = node.create_publisher(PoseArray, "/landing/points", LATCHED)
        stats = node.create_publisher(LandingStatistics, "/landing/statistics", LATCHED)
        estimate = node.create_publisher(Odometry, "/landing/estimate", QoSProfile(depth=100,
                                                                                  reliability=ReliabilityPolicy.RELIABLE))
        result = {}

        def client():
            result["value"] = asyncio.run(_collect(port, ["/navsat/fix", "/landing/geojson", "/flight"], 12.0))
        reader = threading.Thread(target=client)
        reader.start()
        deadline = time.monotonic() + 10.0
        k = 0
        while reader.is_alive() and time.monotonic() < deadline:
            t = 10.0 + 0.1 * k
            fixes.publish(NavSatFix(header=header(t, "map"), latitude=SITE[0] + 1e-5 * k, longitude=SITE[1],
                                    altitude=SITE[2] + k))
            odometry = Odometry(header=header(t, "map"))
            odometry.pose.pose.position.z, odometry.twist.twist.linear.z = 100.0 + k, -7.5
            estimate.publish(odometry)
            if k % 10 == 0:
                points.publish(PoseArray(header=header(t, "map"), poses=[Pose(position=Point(x=MEAN[0], y=MEAN[1]))]))
                stats.publish(LandingStatistics(header=header(t, "map"), n=100, mean_east=MEAN[0], mean_north=MEAN[1],
                                                covariance=COV.ravel().tolist(), site_latitude=SITE[0],
                                                site_longitude=SITE[1], site_altitude=SITE[2]))
            k += 1
            time.sleep(0.1)  # a telemetry stream's pace, not a synchronisation
        reader.join(30)
        collected, channels = result["value"]
    finally:
        node.destroy_node()
        rclpy.shutdown()
        station.send_signal(signal.SIGINT)
        station.wait(timeout=30)
    assert station.returncode == 0
    assert channels["/navsat/fix"]["schemaName"] == "foxglove.LocationFix"
    assert channels["/landing/geojson"]["schemaName"] == "foxglove.GeoJSON"
    track = collected["/navsat/fix"]
    assert len(track) >= 10 and all(abs(m["longitude"] - SITE[1]) < 1e-12 for m in track)
    steps = np.round(np.diff([m["latitude"] for m in track]) / 1e-5)
    assert np.all(steps >= 1)  # in order, each a fix that was published
    assert collected["/flight"] and collected["/flight"][-1]["descent_rate_mps"] == 7.5
    features = json.loads(collected["/landing/geojson"][-1]["geojson"])["features"]
    polygons = {f["properties"]["name"]: f["geometry"]["coordinates"][0] for f in features
                if f["geometry"]["type"] == "Polygon"}
    for name, k in (("1 sigma", 1.0), ("2 sigma", 2.0)):
        lon, lat = np.array(polygons[name]).T
        east, north, _ = pymap3d.geodetic2enu(lat, lon, np.full(lat.size, SITE[2]), *SITE)
        d = np.column_stack([east, north]) - MEAN
        d2 = np.einsum("ij,jk,ik->i", d, np.linalg.inv(COV), d)
        np.testing.assert_allclose(d2, k * k, rtol=2e-3)  # on the ellipse, back through WGS 84
    mean = next(f for f in features if f["properties"]["name"] == "predicted landing")["geometry"]["coordinates"]
    east, north, _ = pymap3d.geodetic2enu(mean[1], mean[0], SITE[2], *SITE)
    assert np.hypot(east - MEAN[0], north - MEAN[1]) < 0.05
    layout = json.loads((ROOT / "launch_configs" / "foxglove" / "ground_station.json").read_text())
    shown = json.dumps(layout["configById"])
    assert all(topic in shown for topic in ("/navsat/fix", "/landing/geojson", "/flight.altitude_m", "/landing/markers"))
