"""Library results as ROS 2 messages (no node logic here).

Frames (REP 103/105): ``map`` is ENU with its origin at the launch pad; ``base_link`` is the rocket's
body frame, x yaw, y pitch, z the roll axis towards the nose (on a vertical tower at azimuth 0 it is
aligned with map). The IMU reports specific force (REP 145: +9.81 m/s^2 along the up axis at rest).
"""
import numpy as np
import pymap3d
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseArray, PoseStamped, Quaternion, TwistStamped, Vector3
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix, NavSatStatus
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from rocket_sim.core import quaternion as quat
from rocket_sim_msgs.msg import Ellipse, FlightEvent, LandingStatistics, WindProfile

EVENT_KINDS = {"liftoff": FlightEvent.LAUNCH, "tower_clear": FlightEvent.TOWER_CLEAR, "burnout": FlightEvent.BURNOUT,
               "apogee": FlightEvent.APOGEE, "separation": FlightEvent.SEPARATION, "drogue": FlightEvent.DROGUE,
               "main": FlightEvent.MAIN, "parachute_failure": FlightEvent.PARACHUTE_FAILURE,
               "landed": FlightEvent.LANDED}


def stamp(t):
    sec = int(np.floor(t))
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)) % 1_000_000_000)


def header(t, frame):
    return Header(stamp=stamp(t), frame_id=frame)


def _quaternion(q):
    return Quaternion(w=float(q[0]), x=float(q[1]), y=float(q[2]), z=float(q[3]))


def _vector(v):
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _point(v):
    return Point(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def geodetic(positions, site):
    """(latitude, longitude, altitude) arrays of ENU positions (n, 3) about the launch site."""
    p = np.atleast_2d(np.asarray(positions, dtype=float))
    return pymap3d.enu2geodetic(p[:, 0], p[:, 1], p[:, 2], site.latitude, site.longitude, site.altitude)


def telemetry_messages(sample, fix_position, frames, imu_noise=None):
    """{topic key: message} for one telemetry Sample. ``fix_position``: its (latitude, longitude,
    altitude); ``frames``: (map, base_link, imu frame); ``imu_noise``: (rng, accel sd, accel bias (3,),
    gyro sd) or None."""
    world, body, imu_frame = frames
    # One header per frame, shared by this sample's messages (they are serialised, never mutated).
    h_world, h_body = header(sample.t, world), header(sample.t, body)
    h_imu = h_body if imu_frame == body else header(sample.t, imu_frame)
    r = quat.rotation_matrix(*sample.quaternion.tolist())
    pose = Pose(position=_point(sample.position), orientation=_quaternion(sample.quaternion))
    omega_world = quat.rotate(r, *sample.omega_body.tolist())
    twist = TwistStamped(header=h_world)
    twist.twist.linear, twist.twist.angular = _vector(sample.velocity), _vector(omega_world)
    odom = Odometry(header=h_world, child_frame_id=body)
    odom.pose.pose = pose
    # nav_msgs/Odometry: the twist is in the child frame.
    odom.twist.twist.linear = _vector(quat.rotate_inverse(r, *sample.velocity.tolist()))
    odom.twist.twist.angular = _vector(sample.omega_body)
    accel, gyro = sample.specific_force_body, sample.omega_body
    if imu_noise is not None:
        rng, accel_sd, bias, gyro_sd = imu_noise
        accel = accel + bias + rng.normal(0.0, accel_sd, 3)
        gyro = gyro + rng.normal(0.0, gyro_sd, 3)
    imu = Imu(header=h_imu, orientation=pose.orientation,
              angular_velocity=_vector(gyro), linear_acceleration=_vector(accel))
    if imu_noise is not None:
        imu.linear_acceleration_covariance = list(np.diag([imu_noise[1] ** 2] * 3).ravel())
        imu.angular_velocity_covariance = list(np.diag([imu_noise[3] ** 2] * 3).ravel())
    lat, lon, alt = fix_position
    fix = NavSatFix(header=h_body, latitude=float(lat), longitude=float(lon), altitude=float(alt))
    fix.status.status, fix.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
    fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
    return {
        "clock": Clock(clock=h_world.stamp),
        "pose": PoseStamped(header=h_world, pose=pose),
        "twist": twist,
        "odom": odom,
        "imu": imu,
        "pressure": FluidPressure(header=h_body, fluid_pressure=float(sample.pressure)),
        "navsat": fix,
    }


def event_message(event, world):
    return FlightEvent(header=header(event.t, world), kind=EVENT_KINDS.get(event.name, FlightEvent.OTHER),
                       name=event.name, body=event.body, position=_point(event.position),
                       velocity=_vector(event.velocity))


def wind_profile_message(altitude, wind, t, world, source, temperature=None, pressure=None):
    """WindProfile from altitudes (m MSL) and (G, 3) wind."""
    msg = WindProfile(header=header(t, world), altitude=[float(a) for a in altitude], source=source)
    msg.east, msg.north, msg.up = ([float(v) for v in wind[:, k]] for k in range(3))
    msg.temperature = [] if temperature is None else [float(v) for v in temperature]
    msg.pressure = [] if pressure is None else [float(v) for v in pressure]
    return msg


def _ellipse(values, gaussian, empirical):
    return Ellipse(semi_major=float(values[0]), semi_minor=float(values[1]), azimuth_deg=float(values[2]),
                   gaussian_content=float(gaussian), empirical_content=float(empirical))


def statistics_message(summary, site, t, world):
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


def landing_poses(points, t, world):
    return PoseArray(header=header(t, world), poses=[Pose(position=Point(x=float(e), y=float(n), z=0.0),
                                                          orientation=Quaternion(w=1.0)) for e, n in points])


def landing_markers(points, mean, cov, t, world):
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


def absolute(topic):
    return topic if topic.startswith("/") else "/" + topic
