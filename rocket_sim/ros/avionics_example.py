"""``avionics_example``: a flight computer in the loop, in plain rclpy: the template to copy.

It reads the barometer (``pressure``) and the accelerometer (``imu/data``), filters them into altitude
and vertical speed (a two-state Kalman filter: the accelerometer drives it, the barometer corrects it),
and decides as a dual-deploy altimeter does: liftoff, burnout, the apogee (the filtered speed through
zero), the main at ``main_altitude`` m above the pad; with ``target_apogee`` it flies air brakes to it
(from burnout, the apogee the drag it measures would give, corrected by a proportional-integral law).
Commands go out on ``recovery/deploy`` and ``air_brakes/command``. It answers each ``sil/tick`` on
``sil/ack`` once it has every reading the tick lists (they may arrive in any order), with the count of
commands it has sent: in lockstep the simulation waits for that answer. Its clock is the readings'
stamps, the simulation's time.
"""
from __future__ import annotations

import math
import sys

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rocket_sim_msgs.msg import AirBrakesCommand, DeployCommand, LoopAck, LoopTick
from sensor_msgs.msg import FluidPressure, Imu
from std_msgs.msg import Header

QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""As flight_sim's loop offers its topics (rocket_sim.ros.sil.LOOP_QOS): readings published before
this node's subscriptions were all discovered still arrive."""
G = 9.80665
LIFTOFF_G, LIFTOFF_S = 3.0, 0.1
"""Liftoff: the accelerometer above 3 g for 0.1 s."""
APOGEE_SPEED = 0.0
"""m/s: the apogee is the filtered vertical speed falling through this, after burnout."""
PAD_SAMPLES = 20
BRAKES_BELOW, BRAKES_FROM = 250.0, 1.0
"""m/s of the filtered climb between which the air brakes are flown."""


def altitude_of(pressure: float, ground: float) -> float:
    """m above the pad: the standard atmosphere's troposphere from the pad's own pressure."""
    return 44330.77 * (1.0 - (pressure / ground) ** 0.190263)


class FlightComputer:
    """The decisions, without ROS: ``baro(t, p)`` and ``accel(t, a_axial)`` in time order, then ``commands``."""

    def __init__(self, main_altitude: float, target_apogee: float = 0.0, gain: float = 20.0, ki: float = 30.0):
        self.main_altitude, self.target, self.gain, self.ki = main_altitude, target_apogee, gain, ki
        self.brake_t = None
        self.pad: list[float] = []
        self.ground = None
        self.h, self.v, self.P = 0.0, 0.0, [[4.0, 0.0], [0.0, 1.0]]
        self.t = None
        self.state = "pad"
        self.above_since = None
        self.axial = G
        self.brakes, self.integral = 0.0, 0.0
        self.commands: list[tuple] = []

    def accel(self, t: float, axial: float) -> None:
        self.axial = axial
        if self.state == "pad":
            self.above_since = (self.above_since or t) if axial > LIFTOFF_G * G else None
            if self.above_since is not None and t - self.above_since >= LIFTOFF_S:
                self.state = "boost"
            return
        self._predict(t, axial - G)  # near vertical in the climb: the axis is up
        if self.state == "boost" and axial < 0.0:
            self.state = "coast"

    def baro(self, t: float, pressure: float) -> None:
        if self.state == "pad" and len(self.pad) < PAD_SAMPLES:
            self.pad.append(pressure)
            self.ground = sum(self.pad) / len(self.pad)
        if self.ground is None:
            return
        z = altitude_of(pressure, self.ground)
        if self.state == "pad":
            self.h, self.v, self.t = z, 0.0, t
            return
        self._predict(t, -G if self.state not in ("boost", "coast") else self.axial - G)
        (a, b), (_, d) = self.P
        r = 1.0 if self.state not in ("boost",) else 25.0  # the boost's transonic port error
        k0, k1 = a / (a + r), b / (a + r)
        innovation = z - self.h
        self.h, self.v = self.h + k0 * innovation, self.v + k1 * innovation
        self.P = [[(1 - k0) * a, (1 - k0) * b], [(1 - k0) * b, d - k1 * b]]
        self._decide(t)

    def _predict(self, t: float, acceleration: float) -> None:
        if self.t is None or t <= self.t:
            self.t = t if self.t is None else self.t
            return
        dt = t - self.t
        if self.state in ("drogue", "main"):
            acceleration = 0.0  # under a canopy at its rate: the accelerometer reads the jolts, not the fall
        self.h += self.v * dt + 0.5 * acceleration * dt * dt
        self.v += acceleration * dt
        (a, b), (_, d) = self.P
        q = 2.0 * dt
        self.P = [[a + 2 * dt * b + dt * dt * d + q * dt * dt / 4, b + dt * d + q * dt / 2], [b + dt * d + q * dt / 2, d + q]]
        self.t = t

    def _decide(self, t: float) -> None:
        if self.state == "coast" and self.v <= APOGEE_SPEED:
            self.state = "drogue"
            self.commands.append(("deploy", t, "drogue"))
            if self.target:
                self.commands.append(("brakes", t, 0.0))
        elif self.state == "drogue" and self.h <= self.main_altitude:
            self.state = "main"
            self.commands.append(("deploy", t, "main"))
        elif self.state == "coast" and self.target:
            self._brake(t)

    def _brake(self, t: float) -> None:
        """The apogee the present drag would give (a = -g - k v^2: h + ln(1 + k v^2 / g) / 2k), and the
        brakes moved by a proportional-integral law to bring it to the target; from BRAKES_BELOW m/s
        (faster, the transonic drag falls as the rocket slows: the prediction is low)."""
        if not BRAKES_FROM < self.v < BRAKES_BELOW:
            return
        dt, self.brake_t = (0.0 if self.brake_t is None else t - self.brake_t), t
        k = max(-self.axial, 1e-6) / (self.v * self.v)
        predicted = self.h + math.log1p(k * self.v * self.v / G) / (2.0 * k)
        error = (predicted - self.target) / self.target
        self.integral = min(max(self.integral + self.ki * error * dt, 0.0), 1.0)
        wanted = min(max(self.gain * error + self.integral, 0.0), 1.0)
        if abs(wanted - self.brakes) >= 0.01:
            self.brakes = wanted
            self.commands.append(("brakes", t, wanted))


class AvionicsExample(Node):
    NAME = "avionics_example"

    def __init__(self):
        super().__init__(self.NAME)
        self.declare_parameter("main_altitude", 300.0)
        self.declare_parameter("target_apogee", 0.0)
        self.computer = FlightComputer(self.get_parameter("main_altitude").value,
                                       self.get_parameter("target_apogee").value)
        self.deploy = self.create_publisher(DeployCommand, "recovery/deploy", QOS)
        self.brakes = self.create_publisher(AirBrakesCommand, "air_brakes/command", QOS)
        self.ack = self.create_publisher(LoopAck, "sil/ack", QOS)
        self.readings: dict[tuple, object] = {}
        self.ticks: list[LoopTick] = []
        self.sent = 0
        self.create_subscription(FluidPressure, "pressure", lambda m: self._reading("/pressure", m), QOS)
        self.create_subscription(Imu, "imu/data", lambda m: self._reading("/imu/data", m), QOS)
        self.create_subscription(LoopTick, "sil/tick", self._on_tick, QOS)

    def _reading(self, topic, msg):
        self.readings[(topic, msg.header.stamp.sec, msg.header.stamp.nanosec)] = msg
        self._answer()

    def _on_tick(self, msg):
        self.ticks.append(msg)
        self._answer()

    def _answer(self):
        """Each tick, in order, once its readings are all here: the readings in a fixed order, then the
        commands, then the answer."""
        while self.ticks:
            tick = self.ticks[0]
            stamp = (tick.header.stamp.sec, tick.header.stamp.nanosec)
            keys = [(topic, *stamp) for topic in tick.topics if topic in ("/pressure", "/imu/data")]
            if any(k not in self.readings for k in keys):
                return
            t = stamp[0] + stamp[1] * 1e-9
            for key in sorted(keys, key=lambda k: k[0] != "/imu/data"):  # the accelerometer first
                msg = self.readings.pop(key)
                if key[0] == "/imu/data":
                    self.computer.accel(t, msg.linear_acceleration.z)
                else:
                    self.computer.baro(t, msg.fluid_pressure)
            for kind, _, value in self.computer.commands:
                self._command(kind, tick.header.stamp, value)
            self.computer.commands.clear()
            self.ack.publish(LoopAck(header=tick.header, step=tick.step, commands=self.sent))
            self.ticks.pop(0)

    def _command(self, kind, decided, value):
        """A command, stamped with the time of the tick it was decided at."""
        header = Header(stamp=decided)
        if kind == "deploy":
            self.deploy.publish(DeployCommand(header=header, device=value))
            self.get_logger().info(f"{value} deployed at {decided.sec + decided.nanosec * 1e-9:.2f} s")
        else:
            self.brakes.publish(AirBrakesCommand(header=header, fraction=float(value)))
        self.sent += 1


def main(args: list[str] | None = None) -> int:
    rclpy.init(args=args)
    node = AvionicsExample()
    try:
        # The events executor where rclpy has it: a tick's round trip in about a millisecond.
        from rclpy.experimental.events_executor import EventsExecutor
        executor = EventsExecutor()
    except ImportError:
        executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    try:
        # spin_once in a loop, not spin(): the events executor's spin() holds the interpreter until
        # the context shuts down, signals included.
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
