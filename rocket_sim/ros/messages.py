"""Library results as ROS 2 messages (no node logic here).

Frames (REP 103/105): ``map`` is ENU with its origin at the launch pad; ``base_link`` is the rocket's
body frame, x yaw, y pitch, z the roll axis towards the nose (on a vertical tower at azimuth 0 it is
aligned with map). The IMU reports specific force (REP 145: +9.81 m/s^2 along the up axis at rest).
"""
from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import pymap3d
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseArray, PoseStamped, Quaternion, TwistStamped, Vector3
from nav_msgs.msg import Odometry
from numpy.typing import ArrayLike
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy
from rocket_sim_msgs.msg import Ellipse, FlightEvent, LandingStatistics, WindProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix, NavSatStatus
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from rocket_sim.core import quaternion as quat
from rocket_sim.core.rocket import LaunchSite
from rocket_sim.flight.result import FlightEvent as SimulatedEvent
from rocket_sim.flight.telemetry import Sample
from rocket_sim.io.bag import INFINITE, qos_profile
from rocket_sim.ros.cdr import Encoder

EVENT_KINDS = {"liftoff": FlightEvent.LAUNCH, "tower_clear": FlightEvent.TOWER_CLEAR, "burnout": FlightEvent.BURNOUT,
               "apogee": FlightEvent.APOGEE, "separation": FlightEvent.SEPARATION, "drogue": FlightEvent.DROGUE,
               "main": FlightEvent.MAIN, "parachute_failure": FlightEvent.PARACHUTE_FAILURE,
               "landed": FlightEvent.LANDED}


LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)
"""Data a late subscriber must still get: the forecast, Monte Carlo results."""
EVENTS_QOS = QoSProfile(depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)
"""Flight events: a ground station that joins after liftoff still learns of every event of the flight."""
BACKLOG_S = 600.0
"""Telemetry a publisher keeps until every reliable subscriber has it (a whole flight of up to ten
minutes): a recorder that falls behind at 50x real time catches up instead of losing samples. The
middleware allocates history as it fills, so the depth costs memory only when a subscriber lags."""
MAX_DEPTH = 100_000


ACK_TIMEOUT = (60.0, "after publishing, seconds at most to stay until every reliable subscriber has every "
                     "message (one that fell behind)")
"""The ``ack_timeout`` parameter of the publishing nodes: (default, description)."""


def wait_for_acks(node: Node, publishers: Iterable[Publisher], timeout: float) -> None:
    """Stay until every reliable subscriber of ``publishers`` has every message, ``timeout`` s at most
    (a subscriber that fell behind on a busy machine: the node's end would drop what its writers still
    hold); a WARN names the topics still behind."""
    from rclpy.duration import Duration
    deadline = time.monotonic() + timeout
    behind = [publisher.topic_name for publisher in publishers
              if not publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))]
    if behind:
        node.get_logger().warn(f"after {timeout:g} s (ack_timeout) a subscriber still lacks messages of "
                               f"{', '.join(behind)}")


def telemetry_qos(rate_hz: float) -> QoSProfile:
    return QoSProfile(depth=min(MAX_DEPTH, max(100, math.ceil(rate_hz * BACKLOG_S))), reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def _duration(d):
    ns = d.nanoseconds
    if ns <= 0:  # unspecified: the middleware reports it as infinite
        return dict(INFINITE)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def offered_qos(profile: QoSProfile) -> dict:
    """rosbag2's record (``rocket_sim.io.bag.qos_profile``) of an rclpy QoSProfile as offered."""
    # A publisher left at the system default offers (and the graph reports) automatic liveliness.
    liveliness = "automatic" if profile.liveliness == LivelinessPolicy.SYSTEM_DEFAULT else profile.liveliness.short_key
    return qos_profile(reliability=profile.reliability.short_key, durability=profile.durability.short_key,
                       depth=profile.depth, history=profile.history.short_key, deadline=_duration(profile.deadline),
                       lifespan=_duration(profile.lifespan), liveliness=liveliness,
                       lease_duration=_duration(profile.liveliness_lease_duration),
                       avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions)


def stamp_parts(t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sec, nanosec) of times ``t`` (s, scalar or array), rounded to the nanosecond; a ROS time is
    never negative (rclpy refuses it), so neither may ``t`` be."""
    ns = np.round(np.asarray(t, dtype=float) * 1e9).astype(np.int64)
    if np.any(ns < 0):
        raise ValueError(f"a ROS time cannot be negative (got {float(np.min(t)):g} s)")
    return ns // 1_000_000_000, ns % 1_000_000_000


def stamp(t: float) -> Time:
    sec, nanosec = stamp_parts(t)
    return Time(sec=int(sec), nanosec=int(nanosec))


def seconds(msg: object) -> float:
    """The time (s) of a stamped message's header: stamp's inverse."""
    time = msg.header.stamp  # type: ignore[attr-defined]  # any message with a std_msgs/Header
    return time.sec + time.nanosec * 1e-9


def header(t: float, frame: str) -> Header:
    return Header(stamp=stamp(t), frame_id=frame)


def _quaternion(q):
    return Quaternion(w=float(q[0]), x=float(q[1]), y=float(q[2]), z=float(q[3]))


def _vector(v):
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _point(v):
    return Point(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def gnss_fix(t: float, frame: str, latitude: float, longitude: float, altitude: float) -> NavSatFix:
    """A GNSS receiver's fix (a GPS fix, its covariance not reported) at time ``t`` s."""
    fix = NavSatFix(header=header(t, frame), latitude=float(latitude), longitude=float(longitude),
                    altitude=float(altitude), position_covariance_type=NavSatFix.COVARIANCE_TYPE_UNKNOWN)
    fix.status.status, fix.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
    return fix


def geodetic(positions: np.ndarray, site: LaunchSite) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(latitude, longitude, altitude) arrays of ENU positions (n, 3) about the launch site."""
    p = np.atleast_2d(np.asarray(positions, dtype=float))
    return pymap3d.enu2geodetic(p[:, 0], p[:, 1], p[:, 2], site.latitude, site.longitude, site.altitude)


def _xyz(prefix, v):
    return {f"{prefix}.x": v[0], f"{prefix}.y": v[1], f"{prefix}.z": v[2]}


def _xyzw(prefix, q):
    return {f"{prefix}.w": q[0], f"{prefix}.x": q[1], f"{prefix}.y": q[2], f"{prefix}.z": q[3]}


def _stamped(prefix, sec, nanosec):
    return {f"{prefix}.sec": sec, f"{prefix}.nanosec": nanosec}


def telemetry_streams(samples: Sequence[Sample], fixes: tuple[np.ndarray, np.ndarray, np.ndarray],
                      frames: tuple[str, str, str], imu_noise: tuple | None = None,
                      origin: float = 0.0) -> dict[str, list[bytes]]:
    """{topic key: [CDR bytes]} of telemetry Samples, one message per sample and topic.

    ``fixes``: (latitude, longitude, altitude) arrays of the samples; ``frames``: (map, base_link, imu
    frame); ``imu_noise``: (rng, accel sd, accel bias (3,), gyro sd) or None; ``origin``: the sample
    time (s) stamped as ROS time 0 (the first pad sample, before ignition).
    """
    world, body, imu_frame = frames
    t = np.array([s.t for s in samples]) - origin
    p, v = np.array([s.position for s in samples]).T, np.array([s.velocity for s in samples]).T
    q, w = np.array([s.quaternion for s in samples]).T, np.array([s.omega_body for s in samples]).T
    accel, gyro = np.array([s.specific_force_body for s in samples]).T, w
    r = quat.rotation_matrix(*q)
    imu = Imu(header=Header(frame_id=imu_frame))
    if imu_noise is not None:
        rng, accel_sd, bias, gyro_sd = imu_noise
        # Per sample three accelerometer then three gyro draws, as a sensor reads them.
        noise = rng.standard_normal((t.size, 6)).T
        accel = accel + np.asarray(bias, dtype=float)[:, None] + accel_sd * noise[:3]
        gyro = gyro + gyro_sd * noise[3:]
        imu.linear_acceleration_covariance = list(np.diag([accel_sd ** 2] * 3).ravel())
        imu.angular_velocity_covariance = list(np.diag([gyro_sd ** 2] * 3).ravel())
    fix = gnss_fix(0.0, body, 0.0, 0.0, 0.0)
    sec, nanosec = stamp_parts(t)
    header_stamp = _stamped("header.stamp", sec, nanosec)
    pose = {**_xyz("position", p), **_xyzw("orientation", q)}
    # nav_msgs/Odometry: the twist is in the child frame.
    streams = {
        "clock": (Clock(), _stamped("clock", sec, nanosec)),
        "pose": (PoseStamped(header=Header(frame_id=world)),
                 {**header_stamp, **{f"pose.{k}": a for k, a in pose.items()}}),
        "twist": (TwistStamped(header=Header(frame_id=world)),
                  {**header_stamp, **_xyz("twist.linear", v), **_xyz("twist.angular", quat.rotate(r, *w))}),
        "odom": (Odometry(header=Header(frame_id=world), child_frame_id=body),
                 {**header_stamp, **{f"pose.pose.{k}": a for k, a in pose.items()},
                  **_xyz("twist.twist.linear", quat.rotate_inverse(r, *v)), **_xyz("twist.twist.angular", w)}),
        "imu": (imu, {**header_stamp, **_xyzw("orientation", q), **_xyz("angular_velocity", gyro),
                      **_xyz("linear_acceleration", accel)}),
        "pressure": (FluidPressure(header=Header(frame_id=body)),
                     {**header_stamp, "fluid_pressure": np.array([s.pressure for s in samples])}),
        "navsat": (fix, {**header_stamp, "latitude": fixes[0], "longitude": fixes[1], "altitude": fixes[2]}),
    }
    return {key: Encoder(template, list(columns)).encode(columns) for key, (template, columns) in streams.items()}


def event_message(event: SimulatedEvent, world: str) -> FlightEvent:
    return FlightEvent(header=header(event.t, world), kind=EVENT_KINDS.get(event.name, FlightEvent.OTHER),
                       name=event.name, body=event.body, position=_point(event.position),
                       velocity=_vector(event.velocity))


def wind_profile_message(altitude: ArrayLike, wind: np.ndarray, t: float, world: str, source: str,
                         temperature: ArrayLike | None = None, pressure: ArrayLike | None = None) -> WindProfile:
    """WindProfile from altitudes (m MSL) and (G, 3) wind."""
    msg = WindProfile(header=header(t, world), altitude=[float(a) for a in altitude], source=source)
    msg.east, msg.north, msg.up = ([float(v) for v in wind[:, k]] for k in range(3))
    msg.temperature = [] if temperature is None else [float(v) for v in temperature]
    msg.pressure = [] if pressure is None else [float(v) for v in pressure]
    return msg


def _ellipse(values, gaussian, empirical):
    return Ellipse(semi_major=float(values[0]), semi_minor=float(values[1]), azimuth_deg=float(values[2]),
                   gaussian_content=float(gaussian), empirical_content=float(empirical))


def statistics_message(summary: Mapping, site: LaunchSite, t: float, world: str) -> LandingStatistics:
    msg = LandingStatistics(header=header(t, world), n=summary["n"], n_failed=summary["n_failed"],
                            n_parachute_failures=summary["n_parachute_failures"], seed=summary["seed"],
                            scenario=summary["scenario"], site_latitude=site.latitude,
                            site_longitude=site.longitude, site_altitude=site.altitude)
    if "landing_cov" in summary:
        msg.mean_east, msg.mean_north = summary["landing_mean_east_m"], summary["landing_mean_north_m"]
        msg.covariance = [float(v) for v in np.ravel(summary["landing_cov"])]
        emp = summary.get("ellipse_content_empirical") or {}
        msg.ellipse_1sigma = _ellipse(summary["ellipse_1sigma"], summary["ellipse_content_gaussian"]["1sigma"],
                                      emp.get("1sigma", float("nan")))
        msg.ellipse_2sigma = _ellipse(summary["ellipse_2sigma"], summary["ellipse_content_gaussian"]["2sigma"],
                                      emp.get("2sigma", float("nan")))
        msg.apogee_mean, msg.apogee_std = summary["apogee_mean_m"], summary["apogee_std_m"]
    return msg


def landing_poses(points: np.ndarray, t: float, world: str) -> PoseArray:
    return PoseArray(header=header(t, world), poses=[Pose(position=Point(x=float(e), y=float(n), z=0.0),
                                                          orientation=Quaternion(w=1.0)) for e, n in points])


def landing_markers(points: np.ndarray, mean: ArrayLike, cov: np.ndarray, t: float, world: str) -> MarkerArray:
    """Landing points and 1σ/2σ ellipses for Foxglove or RViz."""
    from rocket_sim.stochastic.statistics import ellipse_outline
    h = header(t, world)
    dots = Marker(header=h, ns="landings", id=0, type=Marker.POINTS, action=Marker.ADD)
    dots.scale.x = dots.scale.y = 5.0
    dots.color.r, dots.color.g, dots.color.b, dots.color.a = 0.2, 0.4, 1.0, 0.8
    dots.points = [Point(x=float(e), y=float(n), z=0.0) for e, n in points]
    markers = [dots]
    for k, (sigma, alpha) in enumerate(((1.0, 1.0), (2.0, 0.6)), start=1):
        line = Marker(header=h, ns="ellipses", id=k, type=Marker.LINE_STRIP, action=Marker.ADD)
        line.scale.x = 3.0
        line.color.r, line.color.g, line.color.b, line.color.a = 1.0, 0.5, 0.0, alpha
        line.points = [Point(x=float(e), y=float(n), z=0.0) for e, n in ellipse_outline(mean, cov, sigma)]
        line.pose.orientation.w = 1.0
        markers.append(line)
    dots.pose.orientation.w = 1.0
    return MarkerArray(markers=markers)


TOPICS = {"clock": "/clock", "pose": "pose", "twist": "twist", "odom": "odom", "imu": "imu/data",
          "pressure": "pressure", "navsat": "navsat/fix", "events": "flight_events"}
"""Topic of each telemetry stream; relative names resolve in the node's namespace (``/`` by default)."""
TELEMETRY_TYPES = {"clock": Clock, "pose": PoseStamped, "twist": TwistStamped, "odom": Odometry, "imu": Imu,
                   "pressure": FluidPressure, "navsat": NavSatFix}


def type_name(kind: type) -> str:
    """'pkg/msg/Type' of a message class."""
    return f"{kind.__module__.split('.')[0]}/msg/{kind.__name__}"


def absolute(topic: str) -> str:
    return topic if topic.startswith("/") else "/" + topic
