"""``recorder``: records chosen topics to a rosbag2 MCAP bag directory (rocket_sim.io.bag).

Subscribes as the topics appear (their types found through the graph), stores the serialized messages
as received, stamped with the node's clock (simulation time with use_sim_time). SIGINT or SIGTERM
closes the bag; a SIGKILL leaves it readable up to its last flushed chunk.
"""
import importlib
import signal
import sys
import threading
import time
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from rocket_sim.io.bag import BagWriter
from rocket_sim.ros.params import NodeParameterError, declare, run_node

DEFAULT_TOPICS = ["/clock", "/pose", "/twist", "/odom", "/imu/data", "/pressure", "/navsat/fix", "/flight_events",
                  "/forecast", "/landing_statistics", "/landing_points", "/landing_markers"]
LATCHED_TOPICS = {"/forecast", "/landing_statistics", "/landing_points", "/landing_markers"}


def message_class(full_type):
    package, kind, name = full_type.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


class Recorder(Node):
    def __init__(self):
        super().__init__("recorder")
        p = declare(self, {
            "bag": ("", "bag directory to create; empty: bags/rocket_sim_<UTC time>"),
            "topics": (DEFAULT_TOPICS, "topics to record"),
        })
        if not p["topics"]:
            raise NodeParameterError("topics must name at least one topic")
        directory = Path(p["bag"] or f"bags/rocket_sim_{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())}")
        try:
            self.bag = BagWriter(directory)
        except FileExistsError as exc:
            raise NodeParameterError(str(exc)) from None
        self.wanted = set(p["topics"])
        self.subscribed = {}
        self._lock = threading.Lock()
        self._closed = False
        self.create_timer(0.2, self._discover)
        self._discover()
        self.get_logger().info(f"recording {len(self.wanted)} topics to {directory}")

    def _discover(self):
        for topic, types in self.get_topic_names_and_types():
            if topic in self.wanted and topic not in self.subscribed:
                full_type = types[0]
                qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL if topic in LATCHED_TOPICS
                                 else DurabilityPolicy.VOLATILE)
                self.subscribed[topic] = self.create_subscription(
                    message_class(full_type), topic, lambda data, t=topic, ty=full_type: self._store(t, ty, data),
                    qos, raw=True)

    def _store(self, topic, full_type, data):
        with self._lock:
            if not self._closed:
                self.bag.write_serialized(topic, full_type, data, self.get_clock().now().nanoseconds)

    def close(self):
        with self._lock:
            if not self._closed:
                self._closed = True
                self.bag.close()
                self.get_logger().info(f"bag complete: {self.bag.directory}")


def main(args=None):
    holder = {}

    class Closing(Recorder):
        def __init__(self):
            super().__init__()
            holder["node"] = self

    def stop(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    try:
        return run_node(Closing, None, args, threads=1)
    finally:
        if "node" in holder:
            holder["node"].close()


if __name__ == "__main__":
    sys.exit(main())
