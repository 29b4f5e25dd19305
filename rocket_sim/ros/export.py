"""A flown flight to a rosbag2 MCAP bag without DDS: the topics flight_sim publishes, at its rate, with
the QoS it offers them with."""
from __future__ import annotations

from pathlib import Path

from rocket_sim_msgs.msg import FlightEvent

from rocket_sim.core.rocket import LaunchSite
from rocket_sim.flight.result import FlightResult
from rocket_sim.flight.telemetry import sample
from rocket_sim.io.bag import BagWriter
from rocket_sim.ros.messages import (
    EVENTS_QOS,
    TELEMETRY_TYPES,
    TOPICS,
    absolute,
    event_message,
    geodetic,
    offered_qos,
    telemetry_qos,
    telemetry_streams,
    type_name,
)

FRAMES = ("map", "base_link", "base_link")


def export_bag(result: FlightResult, site: LaunchSite, directory: str | Path, rate_hz: float = 100.0,
               frames: tuple[str, str, str] = FRAMES) -> Path:
    """Write ``result``'s main body as a bag in ``directory``; returns the directory. Nothing is left
    behind if it fails."""
    events = sorted(result.bodies[result.main].events, key=lambda e: e.t)
    samples = list(sample(result, rate_hz))
    streams = telemetry_streams(samples, geodetic([s.position for s in samples], site), frames)
    events_topic = absolute(TOPICS["events"])
    with BagWriter(directory, atomic=True, compress=True) as bag:
        for key, kind in TELEMETRY_TYPES.items():
            bag.add_topic(absolute(TOPICS[key]), type_name(kind), [offered_qos(telemetry_qos(rate_hz))])
        bag.add_topic(events_topic, type_name(FlightEvent), [offered_qos(EVENTS_QOS)])
        k = 0
        for i, s in enumerate(samples):
            while k < len(events) and events[k].t <= s.t:
                bag.write(events_topic, event_message(events[k], frames[0]), events[k].t * 1e9)
                k += 1
            for key, data in streams.items():
                bag.write_serialized(absolute(TOPICS[key]), type_name(TELEMETRY_TYPES[key]), data[i], s.t * 1e9)
        for event in events[k:]:
            bag.write(events_topic, event_message(event, frames[0]), event.t * 1e9)
    return bag.directory
