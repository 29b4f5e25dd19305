"""``recorder``: records chosen topics to a rosbag2 MCAP bag directory (rocket_sim.io.bag).

As ``ros2 bag record`` does: each topic is subscribed when its first publisher appears, with the QoS
its publishers offer (reliable only if all of them are, transient_local only if all of them are), and
their offered profiles go into the bag. Messages are stored as the serialised bytes received (raw
subscriptions, no deserialisation), stamped with the node's clock (simulation time with
use_sim_time). Topic discovery runs on the steady clock, so it works before /clock has ticked.

Split by ``max_bag_duration`` (s) or ``max_bag_size`` (bytes); the open chunk reaches the disk every
0.5 s. SIGINT or SIGTERM: the messages already delivered are taken and written (for up to
``drain_timeout`` s), the bag is closed, exit 0. A SIGKILL loses at most the last 0.5 s;
``rocket-sim bag reindex`` (or any reader of this project) repairs the bag.
"""
from __future__ import annotations

import importlib
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.topic_endpoint_info import TopicEndpointInfo

from rocket_sim.io.bag import BagWriter
from rocket_sim.ros.messages import offered_qos
from rocket_sim.ros.params import NodeParameterError, declare, fast_executor, integer, number, start

DEFAULT_TOPICS = ["/clock", "/pose", "/twist", "/odom", "/imu/data", "/pressure", "/navsat/fix", "/flight_events",
                  "/forecast", "/landing_statistics", "/landing_points", "/landing_markers"]
DEPTH = 100_000
"""Messages a subscription holds before the recorder takes them: a whole flight published as fast as
possible fits (the middleware allocates them only as they arrive)."""
IDLE_S = 0.5
"""On shutdown, the recorder stops once no message has arrived for this long."""


def message_class(full_type: str) -> type:
    package, kind, name = full_type.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def request_qos(endpoints: Sequence[TopicEndpointInfo]) -> QoSProfile:
    """The subscription QoS that connects to every publisher in ``endpoints`` (rosbag2's
    adapt_request_to_offers)."""
    reliable = all(e.qos_profile.reliability == ReliabilityPolicy.RELIABLE for e in endpoints)
    latched = all(e.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for e in endpoints)
    return QoSProfile(depth=DEPTH, reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Recorder(Node):
    NAME = "recorder"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            "bag": ("", "bag directory to create; empty: bags/rocket_sim_<UTC time>"),
            "topics": (DEFAULT_TOPICS, "topics to record"),
            "max_bag_duration": (0.0, "split the bag into files of at most this many seconds; 0: no split",
                                 number(0.0)),
            "max_bag_size": (0, "split the bag into files of at most this many bytes; 0: no split", integer(0)),
            "drain_timeout": (8.0, "on shutdown, seconds at most to write the messages still arriving",
                              number(0.0, 600.0)),
        })
        if not p["topics"] or not all(isinstance(t, str) and t for t in p["topics"]):
            raise NodeParameterError("parameter 'topics' must name at least one topic")
        directory = Path(p["bag"] or f"bags/rocket_sim_{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())}")
        try:
            self.bag = BagWriter(directory, max_duration_s=p["max_bag_duration"], max_size_bytes=p["max_bag_size"])
        except OSError as exc:
            raise NodeParameterError(f"parameter 'bag': {exc}") from None
        self.p = p
        self.wanted = {t if t.startswith("/") else "/" + t for t in p["topics"]}
        self.subscribed = {}
        self._lock = threading.Lock()
        self._closed = False
        self.last_message = time.monotonic()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.1, self._discover, clock=steady)
        self.create_timer(0.25, self._flush, clock=steady)
        self._discover()
        self.get_logger().info(f"recording {len(self.wanted)} topics to {directory}")

    def _discover(self):
        for topic, types in self.get_topic_names_and_types():
            if topic not in self.wanted or topic in self.subscribed:
                continue
            endpoints = self.get_publishers_info_by_topic(topic)
            if not endpoints:
                continue
            full_type = types[0]
            self.bag.add_topic(topic, full_type, [offered_qos(e.qos_profile) for e in endpoints])
            self.subscribed[topic] = self.create_subscription(
                message_class(full_type), topic, lambda data, t=topic, ty=full_type: self._store(t, ty, data),
                request_qos(endpoints), raw=True)

    def _store(self, topic, full_type, data):
        with self._lock:
            if not self._closed:
                self.bag.write_serialized(topic, full_type, data, self.get_clock().now().nanoseconds)
                self.last_message = time.monotonic()

    def _flush(self):
        with self._lock:
            if not self._closed:
                self.bag.flush()

    def close(self) -> None:
        with self._lock:
            if not self._closed:
                self._closed = True
                self.bag.close()
                counts = ", ".join(f"{t.name} {t.count}" for t in self.bag.topics.values())
                self.get_logger().info(f"bag complete: {self.bag.directory} ({counts})")


def main(args: list[str] | None = None) -> int:
    # Signals are handled here, not by rclpy: its handler would shut the context down before the
    # messages already delivered are written.
    node, stopping = start(Recorder, args)
    if node is None:
        return 2
    executor = fast_executor()
    executor.add_node(node)
    try:
        while not stopping.is_set():
            executor.spin_once(timeout_sec=0.1)
        deadline = time.monotonic() + node.p["drain_timeout"]
        while time.monotonic() - node.last_message < IDLE_S and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        node.close()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
