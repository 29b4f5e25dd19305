"""``avionics_replay``: publishes a recorded flight-computer log (or a bag) on the avionics topics,
with /clock, at a chosen rate factor, so ground-station software can be run against a real flight."""
from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from rocket_sim.io.logs import load_log
from rocket_sim.io.logs.gnss import attach_track, load_gnss
from rocket_sim.ros.log_bag import AVIONICS_TYPES, bag_to_log, log_messages, replay_qos
from rocket_sim.ros.messages import ACK_TIMEOUT, stamp, wait_for_acks
from rocket_sim.ros.params import NodeParameterError, declare, integer, number, run_node


class AvionicsReplay(Node):
    NAME = "avionics_replay"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            "log": ("", "flight log file (Raven, CATS, AltOS, R-DAS with 'columns') or a bag directory"),
            "kind": ("", "log format: raven, cats, altos, rdas; empty: recognised from the header"),
            "columns": ("", "YAML column map for other CSV logs"),
            "gnss": ("", "the flight computer's GNSS track (CSV), replayed on navsat/fix; empty: none"),
            "rate_factor": (1.0, "log seconds per wall second; 0: as fast as possible", number(0.0, 1000.0)),
            "wait_for_subscribers": (0, "wait (up to 10 s) for this many /imu/data subscribers first", integer(0, 1000)),
            "ack_timeout": (*ACK_TIMEOUT, number(0.0, 3600.0)),
        })
        if not p["log"]:
            raise NodeParameterError("parameter 'log' must name a flight log or a bag directory")
        path = Path(p["log"])
        self.log = bag_to_log(path) if path.is_dir() else load_log(path, p["kind"] or None, p["columns"] or None)
        if p["gnss"]:
            attach_track(self.log, load_gnss(p["gnss"]))
        for warning in self.log.warnings:
            self.get_logger().warn(warning)
        self.p = p
        self.stopping = threading.Event()
        self.messages = log_messages(self.log)
        self.clock = self.create_publisher(Clock, "/clock", replay_qos(self.messages))
        self.streams = {topic: self.create_publisher(kind, topic, replay_qos(self.messages, topic))
                        for topic, kind in AVIONICS_TYPES.items()}

    def replay(self) -> bool:
        wanted, deadline = self.p["wait_for_subscribers"], time.monotonic() + 10.0
        # Polled, as rclpy's own wait_for_node polls: it offers no wait on graph changes (ros2/rclpy#929).
        while (wanted and self.streams["/imu/data"].get_subscription_count() < wanted
               and time.monotonic() < deadline and not self.stopping.wait(0.02)):
            pass
        messages = self.messages
        rate, start, t0 = self.p["rate_factor"], time.monotonic(), messages[0][0]
        for t, topic, msg in messages:
            if self.stopping.is_set():
                return True
            if rate > 0:
                delay = start + (t - t0) / rate - time.monotonic()
                if delay > 0 and self.stopping.wait(delay):
                    return True
            self.clock.publish(Clock(clock=stamp(t)))
            self.streams[topic].publish(msg)
        self.get_logger().info(f"replayed {len(messages)} messages of {self.log.source}")
        wait_for_acks(self, [self.clock, *self.streams.values()], self.p["ack_timeout"])
        return True


def main(args: list[str] | None = None) -> int:
    return run_node(AvionicsReplay, lambda node: node.replay(), args)


if __name__ == "__main__":
    sys.exit(main())
