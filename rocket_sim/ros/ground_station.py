"""``ground_station``: the flight and its predicted landing on a Foxglove WebSocket, where no
foxglove_bridge is installed (the foxglove-sdk package serves the protocol).

It relays, in latitude and longitude for the Map panel: ``/navsat/fix`` as foxglove.LocationFix (the
track), ``/landing/fix`` (the predicted mean) likewise, and ``/landing/geojson`` (foxglove.GeoJSON:
the 1 sigma and 2 sigma ellipses as polygons, the predicted landings, the mean and the vacuum impact
point); for plots, ``/flight`` (JSON: the predictor's altitude, climb and descent rate, phase-free
numbers) and ``/landing/summary`` (the ellipse's axes and the count of flights). Messages are JSON with
the Foxglove schema names, so a Foxglove client decodes them without a descriptor. The shipped layout
(launch_configs/foxglove/ground_station.json) shows them; over foxglove_bridge on a Jazzy install the
same layout shows the ROS topics of the same names.
"""
from __future__ import annotations

import json
import sys
import threading

import foxglove
import numpy as np
from geometry_msgs.msg import PointStamped, PoseArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rocket_sim_msgs.msg import LandingStatistics
from sensor_msgs.msg import NavSatFix

from rocket_sim.core.rocket import LaunchSite
from rocket_sim.ros.messages import LATCHED, geodetic
from rocket_sim.ros.params import declare, integer, nonempty, run_node
from rocket_sim.stochastic.statistics import ellipse_outline

MAX_POINTS = 300
"""Predicted landings drawn on the map at most (a subsample beyond)."""
OBJECT = {"type": "object"}
SCHEMAS = {"/navsat/fix": "foxglove.LocationFix", "/landing/fix": "foxglove.LocationFix",
           "/landing/geojson": "foxglove.GeoJSON", "/flight": None, "/landing/summary": None}


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def location_fix(msg: NavSatFix) -> dict:
    """A NavSatFix as foxglove.LocationFix (JSON)."""
    return {"timestamp": {"sec": msg.header.stamp.sec, "nsec": msg.header.stamp.nanosec},
            "frame_id": msg.header.frame_id, "latitude": msg.latitude, "longitude": msg.longitude,
            "altitude": msg.altitude if np.isfinite(msg.altitude) else 0.0,
            "position_covariance": [float(v) for v in msg.position_covariance],
            "position_covariance_type": int(msg.position_covariance_type)}


def landing_geojson(stats: LandingStatistics, points: np.ndarray, impact: np.ndarray | None) -> dict:
    """The prediction as a GeoJSON FeatureCollection in longitude/latitude (RFC 7946 order)."""
    site = LaunchSite(latitude=stats.site_latitude, longitude=stats.site_longitude, altitude=stats.site_altitude)

    def lonlat(east_north: np.ndarray) -> list:
        enu = np.column_stack([east_north, np.zeros(len(east_north))])
        lat, lon, _ = geodetic(enu, site)
        return [[float(a), float(b)] for a, b in zip(lon, lat)]

    mean = np.array([stats.mean_east, stats.mean_north])
    cov = np.reshape(stats.covariance, (2, 2))
    features = [{"type": "Feature", "properties": {"name": f"{k:g} sigma", "style": {"color": color, "fillOpacity": 0.1}},
                 "geometry": {"type": "Polygon", "coordinates": [lonlat(ellipse_outline(mean, cov, k))]}}
                for k, color in ((1.0, "#ff8000"), (2.0, "#ffbf00"))]
    features.append({"type": "Feature", "properties": {"name": "predicted landing"},
                     "geometry": {"type": "Point", "coordinates": lonlat(mean[None, :])[0]}})
    if len(points):
        step = max(1, len(points) // MAX_POINTS)
        features.append({"type": "Feature", "properties": {"name": f"{len(points)} simulated landings"},
                         "geometry": {"type": "MultiPoint", "coordinates": lonlat(points[::step])}})
    if impact is not None:
        features.append({"type": "Feature", "properties": {"name": "vacuum impact point"},
                         "geometry": {"type": "Point", "coordinates": lonlat(impact[None, :])[0]}})
    return {"geojson": json.dumps({"type": "FeatureCollection", "features": features})}


class GroundStation(Node):
    NAME = "ground_station"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            "host": ("127.0.0.1", "address the Foxglove WebSocket server listens on", nonempty),
            "port": (8765, "its port (0: any free one, logged)", integer(0, 65535)),
        })
        self.server = foxglove.start_server(name="rocket_sim ground station", host=p["host"], port=p["port"])
        self.channels = {topic: foxglove.Channel(topic, message_encoding="json", schema=foxglove.Schema(
            name=name, encoding="jsonschema", data=json.dumps(OBJECT).encode())) if name else foxglove.Channel(topic)
            for topic, name in SCHEMAS.items()}
        self.lock = threading.Lock()
        self.points, self.impact = np.zeros((0, 2)), None
        telemetry = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.create_subscription(NavSatFix, "navsat/fix", lambda m: self._log("/navsat/fix", location_fix(m), m),
                                 telemetry)
        self.create_subscription(NavSatFix, "landing/fix", lambda m: self._log("/landing/fix", location_fix(m), m),
                                 LATCHED)
        self.create_subscription(PoseArray, "landing/points", self._on_points, LATCHED)
        self.create_subscription(PointStamped, "landing/impact_point", self._on_impact, LATCHED)
        self.create_subscription(LandingStatistics, "landing/statistics", self._on_statistics, LATCHED)
        self.create_subscription(Odometry, "landing/estimate", self._on_estimate, telemetry)
        self.get_logger().info(f"Foxglove WebSocket on ws://{p['host']}:{self.server.port} "
                               f"(open it in Foxglove with launch_configs/foxglove/ground_station.json)")

    def _log(self, topic: str, message: dict, msg) -> None:
        self.channels[topic].log(message, log_time=_ns(msg.header.stamp))

    def _on_points(self, msg: PoseArray) -> None:
        with self.lock:
            self.points = np.array([[p.position.x, p.position.y] for p in msg.poses]).reshape(-1, 2)

    def _on_impact(self, msg: PointStamped) -> None:
        with self.lock:
            self.impact = np.array([msg.point.x, msg.point.y])

    def _on_statistics(self, msg: LandingStatistics) -> None:
        if not np.isfinite(msg.mean_east) or not any(msg.covariance):
            return
        with self.lock:
            points, impact = self.points, self.impact
        self._log("/landing/geojson", landing_geojson(msg, points, impact), msg)
        self._log("/landing/summary", {"semi_major_2sigma_m": msg.ellipse_2sigma.semi_major,
                                       "semi_minor_2sigma_m": msg.ellipse_2sigma.semi_minor,
                                       "n": msg.n, "scenario": msg.scenario}, msg)

    def _on_estimate(self, msg: Odometry) -> None:
        climb = msg.twist.twist.linear.z
        self._log("/flight", {"altitude_m": msg.pose.pose.position.z, "climb_rate_mps": climb,
                              "descent_rate_mps": -climb}, msg)

    def destroy_node(self) -> None:
        self.server.stop()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node(GroundStation, None, args)


if __name__ == "__main__":
    sys.exit(main())
