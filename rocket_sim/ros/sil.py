"""flight_sim in the loop: the flight stepped one control period at a time (rocket_sim.flight.stepper),
the sensors as a flight computer sees them (rocket_sim.stochastic.sensors), the flight computer's
commands obeyed.

Each tick (``control_rate`` Hz of simulation time) publishes the readings due (``pressure``,
``imu/data``, ``navsat/fix``, ``imu/mag``; each stamped with the time it is of) and the true values
beside them (``truth/pressure``, ``truth/imu/data``, ``truth/navsat/fix``, ``truth/pose``), the events,
``/clock``, then ``sil/tick`` (LoopTick: which topics carry this tick's readings). Commands come on
``recovery/deploy`` (DeployCommand) and ``air_brakes/command`` (AirBrakesCommand); one refused (a
device unknown or already open, before liftoff, a fraction not a number) is said with its reason and
published as a FlightEvent ``<device>_refused``. With ``lockstep`` the tick is not flown on until
``sil/ack`` (LoopAck) answers it and the commands it counts have arrived: a slow machine changes
nothing, and the same seed flies the same flight. Without, ticks follow ``real_time_factor`` and a
command is applied at the tick after it arrives; late ones (more than a period after their decision)
are counted. With ``bag`` every message published and received is written at its simulation time, so
a lockstep flight's bag is the same on a busy machine and an idle one.
"""
from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import replace

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rocket_sim_msgs.msg import AirBrakesCommand, DeployCommand, FlightEvent, LoopAck, LoopTick
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, MagneticField, NavSatFix

from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.flight.result import FlightEvent as Event
from rocket_sim.flight.stepper import Stepper
from rocket_sim.io.bag import BagWriter
from rocket_sim.ros.messages import EVENTS_QOS, event_message, geodetic, gnss_fix, header, seconds, stamp, type_name
from rocket_sim.stochastic.sensors import SensorModel, SensorSuite

LOOP_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Both ways of the loop: reliable, and kept for a reader that matches late (a flight computer whose
subscriptions are discovered one by one gets the first ticks' readings all the same)."""
READING_TOPICS = {"pressure": "pressure", "imu": "imu/data", "fix": "navsat/fix", "magnetic": "imu/mag"}


class LoopStopped(ValueError):
    """The flight computer did not answer, or answered what cannot be flown: the flight stops here."""


class Loop:
    """One flight in the loop on ``node`` (flight_sim), its parameters ``p``."""

    def __init__(self, node, config, suite: SensorSuite, p: dict):
        self.node, self.p, self.config, self.suite = node, p, config, suite
        self.period, self.pad = 1.0 / p["control_rate"], p["pad_time"]
        kinds = {"pressure": FluidPressure, "imu": Imu, "fix": NavSatFix, "magnetic": MagneticField}
        self.out = {kind: node.create_publisher(kinds[kind], topic, LOOP_QOS) for kind, topic in READING_TOPICS.items()}
        self.truth = {kind: node.create_publisher(kinds[kind], f"truth/{topic}", LOOP_QOS)
                      for kind, topic in READING_TOPICS.items() if kind != "magnetic"}
        self.truth["pose"] = node.create_publisher(PoseStamped, "truth/pose", LOOP_QOS)
        self.events = node.create_publisher(FlightEvent, "flight_events", EVENTS_QOS)
        self.clock = node.create_publisher(Clock, "/clock", LOOP_QOS)
        self.tick = node.create_publisher(LoopTick, "sil/tick", LOOP_QOS)
        self.inbox: deque = deque()
        self.acks: dict[int, LoopAck] = {}
        self.received = 0
        self.arrived = threading.Condition()
        self.commands = {
            "deploy": node.create_subscription(DeployCommand, "recovery/deploy", lambda m: self._take("deploy", m),
                                               LOOP_QOS).topic_name,
            "brakes": node.create_subscription(AirBrakesCommand, "air_brakes/command", lambda m: self._take("brakes", m),
                                               LOOP_QOS).topic_name}
        self.ack_topic = node.create_subscription(LoopAck, "sil/ack", self._on_ack, LOOP_QOS).topic_name
        self.latencies: list[float] = []
        self.late = 0
        self.bag = None

    def _take(self, kind, msg):
        with self.arrived:
            self.inbox.append((kind, msg))
            self.received += 1
            self.arrived.notify_all()

    def _on_ack(self, msg):
        with self.arrived:
            self.acks[msg.step] = msg
            self.arrived.notify_all()

    def _write(self, topic: str, msg, t: float) -> None:
        if self.bag is not None:
            if topic not in self.bag.topics:
                self.bag.add_topic(topic, type_name(type(msg)))
            self.bag.write(topic, msg, round(t * 1e9))

    def _send(self, publisher, msg, t: float) -> None:
        publisher.publish(msg)
        self._write(publisher.topic_name, msg, t)

    def run(self, atmosphere: Atmosphere, stopping: threading.Event) -> dict:
        """Fly in ``atmosphere`` to the landing (or a stop); returns what the loop measured."""
        self.stepper = Stepper(self.config, atmosphere, external_recovery=self.p["external_recovery"])
        self.sensors = SensorModel(self.suite, seed=self.p["noise_seed"])
        self.latencies, self.late = [], 0
        if not self.p["bag"]:
            return self._fly(stopping)
        with BagWriter(self.p["bag"]) as self.bag:
            try:
                return self._fly(stopping)
            except LoopStopped:
                self.bag.close()  # the flight's record up to the stop is whole: a bag, not a wreck
                raise

    def _fly(self, stopping):
        if self.p["lockstep"]:
            self._await_computer(stopping)
        start, step = time.monotonic(), 0
        while not self.stepper.landed and not stopping.is_set():
            t = step * self.period
            topics = self._publish(t)
            self._send(self.clock, Clock(clock=stamp(t)), t)
            self._send(self.tick, LoopTick(header=header(t, self.p["frame_id"]), step=step, topics=topics), t)
            if self.p["lockstep"]:
                self._await(step, t, stopping)
            elif self.p["real_time_factor"] > 0:
                delay = start + (t + self.period) / self.p["real_time_factor"] - time.monotonic()
                if delay > 0 and stopping.wait(delay):
                    break
            self._apply(t)
            step += 1
            if t >= self.pad:
                for event in self.stepper.advance(t + self.period - self.pad):
                    self._event(event)
        return {"steps": step, "latencies_s": self.latencies, "late": self.late,
                "landed": self.stepper.landed, "wall_s": time.monotonic() - start}

    def _publish(self, t: float) -> list[str]:
        sample = self.stepper.sample()
        sample.t = t
        topics = []
        frame, world = self.p["imu_frame_id"], self.p["frame_id"]
        for r in self.sensors.read(sample):
            msg, truth = self._messages(r, frame, world)
            self._send(self.out[r.kind], msg, t)
            if truth is not None:
                self._send(self.truth[r.kind], truth, t)
            topics.append(self.out[r.kind].topic_name)
        pose = PoseStamped(header=header(t, world))
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (float(v) for v in sample.position)
        q = sample.quaternion
        o = pose.pose.orientation
        o.w, o.x, o.y, o.z = (float(v) for v in q)
        self._send(self.truth["pose"], pose, t)
        return topics

    def _messages(self, r, frame, world):
        if r.kind == "pressure":
            return (FluidPressure(header=header(r.t, frame), fluid_pressure=r.value),
                    FluidPressure(header=header(r.t, frame), fluid_pressure=float(r.truth)))
        if r.kind == "imu":
            return _imu(r.t, frame, *r.value), _imu(r.t, frame, *r.truth)
        if r.kind == "fix":
            return self._fix(r.t, world, r.value), self._fix(r.t, world, r.truth)
        field = MagneticField(header=header(r.t, frame))
        field.magnetic_field.x, field.magnetic_field.y, field.magnetic_field.z = (float(v) for v in r.value)
        return field, None

    def _fix(self, t, world, position):
        lat, lon, alt = geodetic(np.array([position]), self.config.site)
        return gnss_fix(t, world, lat[0], lon[0], alt[0])

    def _await_computer(self, stopping: threading.Event) -> None:
        """Until a flight computer reads the ticks and answers them (the graph polled: rclpy has no
        wait on its changes, ros2/rclpy#929), at most lockstep_timeout."""
        deadline = time.monotonic() + self.p["lockstep_timeout"]
        while not (self.tick.get_subscription_count() and self.node.count_publishers(self.ack_topic)):
            if time.monotonic() > deadline:
                raise LoopStopped(f"lockstep: no flight computer subscribes to {self.tick.topic_name} and publishes "
                                  f"{self.ack_topic} within lockstep_timeout = {self.p['lockstep_timeout']:g} s")
            if stopping.wait(0.02):
                return

    def _await(self, step: int, t: float, stopping: threading.Event) -> None:
        deadline = time.monotonic() + self.p["lockstep_timeout"]
        with self.arrived:
            while not stopping.is_set():
                ack = self.acks.get(step)
                if ack is not None and self.received >= ack.commands:
                    self.acks = {k: v for k, v in self.acks.items() if k > step}
                    return
                left = deadline - time.monotonic()
                if left <= 0:
                    got = "no answer" if ack is None else f"its answer counts {ack.commands} commands, {self.received} came"
                    raise LoopStopped(f"lockstep: the flight computer did not answer tick {step} (t = {t:.3f} s) "
                                      f"within lockstep_timeout = {self.p['lockstep_timeout']:g} s ({got}): "
                                      f"stopped there")
                self.arrived.wait(min(left, 0.1))

    def _apply(self, t: float) -> None:
        """The commands arrived, in their order, taken at tick ``t`` (s): from it the flight obeys."""
        with self.arrived:
            commands, self.inbox = list(self.inbox), deque()
        flight_t = t - self.pad
        for kind, msg in commands:
            self._write(self.commands[kind], msg, t)
            latency = t - seconds(msg)
            if kind == "deploy":
                reason, device = self.stepper.deploy(msg.device), msg.device
            else:
                reason, device = self.stepper.air_brakes(msg.fraction, msg.device or None), msg.device or "air_brakes"
            if reason is not None:
                self.node.get_logger().warn(f"{kind} command for {device!r} at {t:.3f} s refused: {reason}")
                position = self.stepper.y[0:3].copy()
                self._event(Event(f"{device}_refused", flight_t, position, np.zeros(3), "rocket"))
                continue
            self.latencies.append(latency)
            if latency > self.period + 1e-9:
                self.late += 1

    def _event(self, event: Event) -> None:
        shifted = replace(event, t=event.t + self.pad)
        self._send(self.events, event_message(shifted, self.p["frame_id"]), shifted.t)


def _imu(t, frame, accel, gyro):
    msg = Imu(header=header(t, frame))
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = (float(v) for v in accel)
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = (float(v) for v in gyro)
    msg.orientation_covariance[0] = -1.0  # orientation not measured (REP 145)
    return msg


def summary_line(measured: dict) -> str:
    lat = np.array(measured["latencies_s"]) * 1e3
    said = f"{measured['steps']} ticks in {measured['wall_s']:.1f} s"
    if lat.size:
        said += (f"; {lat.size} commands, latency {np.median(lat):.1f} ms median, {lat.max():.1f} ms max, "
                 f"{measured['late']} late")
    return said + ("" if measured["landed"] else "; not landed")


__all__ = ["Loop", "LoopStopped", "summary_line"]
