"""Flight logs as ROS 2 data: FlightLog <-> avionics topics.

Topics: /imu/data (sensor_msgs/Imu: specific force on body axes, rates; NaN where an axis is not
recorded), /pressure (sensor_msgs/FluidPressure), /altitude (rocket_sim_msgs/Altitude, m above the pad;
a bag written before it, with std_msgs/Float64 there, reads too),
/navsat/fix (sensor_msgs/NavSatFix, where the log has its GNSS track: altitude NaN where the track has
none), /flight_events (the detected launch and apogee). The clock starts at the log's first sample (a ROS
time is never negative, and a log records the pad before the launch), and a bag's log time is each
message's header stamp.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rocket_sim_msgs.msg import Altitude, FlightEvent
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix

from rocket_sim.flight.result import FlightEvent as Event
from rocket_sim.io.bag import BagWriter, open_bag
from rocket_sim.io.errors import InputError
from rocket_sim.io.logs.flight_log import FlightLog
from rocket_sim.io.logs.gnss import GnssTrack, attach_track
from rocket_sim.ros.messages import EVENTS_QOS, MAX_DEPTH, event_message, gnss_fix, header, offered_qos, type_name

AVIONICS_TYPES = {"/imu/data": Imu, "/pressure": FluidPressure, "/altitude": Altitude, "/navsat/fix": NavSatFix,
                  "/flight_events": FlightEvent}
OWN_TYPES = {type_name(kind): kind for kind in (Altitude, FlightEvent)}

def replay_qos(messages: Sequence[tuple[float, str, object]], topic: str | None = None) -> QoSProfile:
    """The QoS a log's ``topic`` (None: /clock, one tick per message) is published with: reliable, with
    a history that holds the whole log (as flight_sim's telemetry holds a whole flight), so that a
    subscriber that falls behind a replay at 5x catches up instead of losing samples."""
    if topic == "/flight_events":
        return EVENTS_QOS
    count = len(messages) if topic is None else sum(1 for _, t, _ in messages if t == topic)
    return QoSProfile(depth=min(MAX_DEPTH, max(100, count)), reliability=ReliabilityPolicy.RELIABLE)


def log_messages(log: FlightLog, frame: str = "base_link", world: str = "map") -> list[tuple[float, str, object]]:
    """Time-ordered (t, topic, message) of a FlightLog, t from its first sample."""
    firsts = [a[0] for a in (log.accel_time, log.baro_time) if a is not None and len(a)]
    if not firsts:
        raise ValueError("the log has no samples")
    start = min(firsts)
    launch = (log.launch_time if log.specific_force is not None else start) - start
    out = []
    if log.specific_force is not None:
        gyro = None
        if log.angular_rate is not None:
            gyro = np.stack([np.interp(log.accel_time, log.gyro_time, log.angular_rate[:, k]) for k in range(3)], 1)
        for k, t in enumerate(log.accel_time):
            imu = Imu(header=header(t - start, frame))
            f = log.specific_force[k]
            imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = (float(v) for v in f)
            imu.orientation_covariance[0] = -1.0  # orientation not measured (REP 145)
            if gyro is not None:
                imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = (float(v) for v in gyro[k])
            else:
                imu.angular_velocity_covariance[0] = -1.0
            out.append((t - start, "/imu/data", imu))
    if log.baro_time is not None:
        for k, t in enumerate(log.baro_time):
            if log.pressure is not None:
                out.append((t - start, "/pressure", FluidPressure(header=header(t - start, frame),
                                                                    fluid_pressure=float(log.pressure[k]))))
            if log.altitude is not None:
                out.append((t - start, "/altitude", Altitude(header=header(t - start, frame),
                                                             altitude=float(log.altitude[k]))))
    if log.gnss is not None:
        out += _fix_messages(log.gnss, start, frame)
    events = [Event("liftoff", launch, np.zeros(3), np.zeros(3), "rocket")]
    if log.altitude is not None:
        t_apogee, apogee = log.apogee()
        events.append(Event("apogee", t_apogee - start, np.array([0.0, 0.0, apogee]), np.zeros(3), "rocket"))
    out += [(e.t, "/flight_events", event_message(e, world)) for e in events]
    out.sort(key=lambda item: item[0])
    return out


def _fix_messages(track: GnssTrack, start: float, frame: str) -> list[tuple[float, str, NavSatFix]]:
    out = []
    altitude = track.altitude if track.altitude is not None else np.full(track.time.size, np.nan)
    for t, lat, lon, alt in zip(track.time, track.latitude, track.longitude, altitude):
        if t < start:
            continue
        out.append((t - start, "/navsat/fix", gnss_fix(t - start, frame, lat, lon, alt)))
    return out


def log_to_bag(log: FlightLog, directory: str | Path) -> Path:
    """Write a FlightLog as a bag; the messages are all made before the bag is, and a failed write
    leaves no bag."""
    try:
        messages = log_messages(log)
    except ValueError as exc:
        raise InputError(log.source, "", f"cannot make a bag of this log: {exc}") from None
    with BagWriter(directory, atomic=True, compress=True) as bag:
        for topic, kind in AVIONICS_TYPES.items():
            bag.add_topic(topic, type_name(kind), [offered_qos(replay_qos(messages, topic))])
        for t, topic, msg in messages:
            bag.write(topic, msg, round(t * 1e9))
    return bag.directory


def bag_to_log(directory: str | Path) -> FlightLog:
    """FlightLog of a bag's avionics topics (a log2bag bag, a recorded or exported simulation)."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    accel_t, accel, gyro, baro_t, pressure, alt_t, altitude, events, fixes = [], [], [], [], [], [], [], [], []
    with Reader(open_bag(directory)) as reader:
        for conn, stamp, raw in reader.messages():
            if conn.topic not in ("/imu/data", "/pressure", "/altitude", "/pose", "/flight_events", "/navsat/fix"):
                continue
            # rosbags' store knows the standard types only; rclpy knows this package's own
            own = OWN_TYPES.get(conn.msgtype)
            msg = deserialize_message(raw, own) if own is not None else store.deserialize_cdr(raw, conn.msgtype)
            t = stamp * 1e-9
            if conn.topic == "/imu/data":
                accel_t.append(t)
                a, w = msg.linear_acceleration, msg.angular_velocity
                accel.append((a.x, a.y, a.z))
                gyro.append((w.x, w.y, w.z))
            elif conn.topic == "/pressure":
                baro_t.append(t)
                pressure.append(msg.fluid_pressure)
            elif conn.topic == "/flight_events":
                p, v = msg.position, msg.velocity
                events.append(Event(msg.name, msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
                                    np.array([p.x, p.y, p.z]), np.array([v.x, v.y, v.z]), msg.body))
            elif conn.topic == "/navsat/fix":
                fixes.append((t, msg.latitude, msg.longitude, msg.altitude))
            elif conn.topic == "/altitude":
                alt_t.append(t)
                altitude.append(msg.altitude if own is not None else msg.data)
            else:
                alt_t.append(t)
                altitude.append(msg.pose.position.z)
    if not accel_t and not alt_t:
        raise InputError(directory, "", "no /imu/data, /altitude or /pose messages in the bag")
    arr = np.array
    times = arr(alt_t) if alt_t else arr(baro_t)
    # A simulation's events (log2bag writes only the detected liftoff and apogee) give its tower
    # clearance and landing; the pose and telemetry are the payload's, so a booster's are left out.
    events = sorted((e for e in events if e.body != "booster"), key=lambda e: e.t)
    landed = next((e for e in events if e.name == "landed"), None)
    log = FlightLog(str(directory), arr(accel_t) if accel_t else None, arr(accel) if accel else None,
                    arr(accel_t) if accel_t else None, arr(gyro) if gyro else None, times,
                    np.interp(times, arr(baro_t), arr(pressure)) if pressure else None,
                    arr(altitude) if altitude else None,
                    landing=None if landed is None else (float(landed.position[0]), float(landed.position[1])))
    log.events = events
    if len(fixes) >= 2:
        t, lat, lon, alt = (np.array(c) for c in zip(*sorted(fixes)))
        attach_track(log, GnssTrack(f"{directory} /navsat/fix", t, lat, lon, alt if np.isfinite(alt).all() else None))
    return log
