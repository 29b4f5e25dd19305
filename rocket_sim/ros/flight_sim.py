"""``flight_sim``: flies a rocket with the library and publishes its telemetry in simulation time.

Topics (relative, remappable): /clock, pose, twist, odom, imu/data, pressure, navsat/fix, flight_events.
Service ~/fly (std_srvs/Trigger) flies again. The forecast comes from the weather node's ``forecast``
topic when one is published within ``weather_timeout``; otherwise the ``wind`` file, or still air.
"""
from __future__ import annotations

import sys
import threading
import time
from dataclasses import replace

import numpy as np
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import ReliabilityPolicy
from rocket_sim_msgs.msg import FlightEvent, WindProfile
from std_srvs.srv import Trigger

from rocket_sim.core.atmosphere import Atmosphere, Profile
from rocket_sim.flight import sanity
from rocket_sim.flight.result import FlightResult
from rocket_sim.flight.scenarios import fly
from rocket_sim.flight.telemetry import MAX_RATE_HZ, sample
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.profile import load_atmosphere
from rocket_sim.io.sensors import load_sensors
from rocket_sim.ros.messages import (
    ACK_TIMEOUT,
    EVENTS_QOS,
    LATCHED,
    TELEMETRY_TYPES,
    TOPICS,
    event_message,
    geodetic,
    telemetry_qos,
    telemetry_streams,
    wait_for_acks,
)
from rocket_sim.ros.params import (
    SHARED,
    NodeParameterError,
    declare,
    fast_executor,
    integer,
    nonempty,
    number,
    run_node,
    shared_scenario,
    vector,
)
from rocket_sim.ros.sil import Loop, summary_line
from rocket_sim.stochastic.sensors import SensorSuite

MAX_REAL_TIME_FACTOR = 1000.0


class WeatherMissing(ValueError):
    """The weather node is required and did not answer."""
SUBSCRIBER_TIMEOUT_S = 10.0

class FlightSim(Node):
    NAME = "flight_sim"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            **SHARED,
            "scenario": shared_scenario("simple, dual_deploy, parachute_failure or two_stage; empty: the "
                                        "description's"),
            "wind": ("", "profile file used when no weather node answers; empty: still air"),
            "publish_rate": (100.0, f"telemetry rate, Hz (simulation time), at most {MAX_RATE_HZ:g}",
                             number(0.0, MAX_RATE_HZ, above=True)),
            "real_time_factor": (1.0, "simulation seconds per wall second; 0: as fast as possible",
                                 number(0.0, MAX_REAL_TIME_FACTOR)),
            "child_frame_id": ("base_link", "rocket body frame", nonempty),
            "imu_frame_id": ("base_link", "frame of the accelerometer and gyro", nonempty),
            "accel_noise": (0.0, "accelerometer white noise standard deviation, m/s^2", number(0.0, 1000.0)),
            "accel_bias": ([0.0, 0.0, 0.0], "accelerometer bias, m/s^2, body axes", vector(3)),
            "gyro_noise": (0.0, "gyro white noise standard deviation, rad/s", number(0.0, 100.0)),
            "noise_seed": (0, "seed of the sensor noise, >= 0", integer(0)),
            "pad_time": (1.0, "seconds of telemetry at rest on the pad before ignition", number(0.0, 600.0)),
            "weather_timeout": (2.0, "seconds to wait for the weather node's forecast; 0: do not wait",
                                number(0.0, 600.0)),
            "require_weather": (False, "fly only in the weather node's forecast: no forecast within "
                                       "weather_timeout is an error, not a fallback"),
            "autostart": (True, "fly once at start"),
            "exit_when_done": (True, "shut the node down when the autostarted flight has landed"),
            "wait_for_subscribers": (0, "before publishing, wait (up to 10 s) until every topic has this many "
                                        "reliable subscribers (a recorder that must miss nothing)", integer(0, 1000)),
            "ack_timeout": (*ACK_TIMEOUT, number(0.0, 3600.0)),
            "in_the_loop": (False, "fly one control period at a time, obeying recovery/deploy and air_brakes/command "
                                   "(rocket_sim.ros.sil); lockstep and external_recovery imply it"),
            "lockstep": (False, "advance each control period only once sil/ack has answered it"),
            "external_recovery": (False, "the description's parachute triggers off: only commands open them"),
            "control_rate": (100.0, "control ticks per second of simulation time, in the loop", number(1.0, 2000.0)),
            "sensors": ("", "sensors file (YAML) of the loop's sensor models; empty: the defaults"),
            "lockstep_timeout": (5.0, "s (wall) the flight computer has to answer a tick in lockstep",
                                 number(0.0, 3600.0, above=True)),
            "bag": ("", "in the loop: write every message published and received to this bag directory"),
        }, dynamic=("scenario", "real_time_factor", "accel_noise", "accel_bias", "gyro_noise", "noise_seed",
                    "pad_time", "weather_timeout", "wait_for_subscribers", "ack_timeout"),
            refuse={"use_sim_time": "flight_sim publishes /clock itself and runs on the wall clock"})
        if self.get_parameter("use_sim_time").value:
            raise NodeParameterError("parameter 'use_sim_time': flight_sim publishes /clock itself and runs on "
                                     "the wall clock")
        self.p = p
        self.config = load_rocket(p["rocket"] or default_rocket_path())
        self.loop = None
        if p["in_the_loop"] or p["lockstep"] or p["external_recovery"]:
            suite = load_sensors(p["sensors"]) if p["sensors"] else SensorSuite()
            self.loop = Loop(self, self.config, suite, p)
        else:
            qos = telemetry_qos(p["publish_rate"])
            self.streams = {key: self.create_publisher(kind, TOPICS[key], qos) for key, kind in TELEMETRY_TYPES.items()}
            self.events = self.create_publisher(FlightEvent, TOPICS["events"], EVENTS_QOS)
        self.forecast = None
        self._forecast_arrived = threading.Event()
        self.create_subscription(WindProfile, "forecast", self._on_forecast, LATCHED)
        self.create_service(Trigger, "~/fly", self._on_fly)
        self._busy = threading.Lock()
        self.stopping = threading.Event()
        self.jitter = []

    def wait_idle(self, timeout: float) -> None:
        """Wait for a flight being published to stop (it does at the next sample once ``stopping``)."""
        if self._busy.acquire(timeout=timeout):
            self._busy.release()

    def _on_forecast(self, msg):
        self.forecast = msg
        self._forecast_arrived.set()

    def atmosphere(self) -> Atmosphere:
        timeout = self.p["weather_timeout"]
        self._forecast_arrived.wait(timeout)
        site = self.config.site
        if self.forecast is not None:
            f = self.forecast
            profile = Profile(np.array(f.altitude), np.array(f.east), np.array(f.north), np.array(f.up),
                              temperature=np.array(f.temperature) if len(f.temperature) else None,
                              pressure=np.array(f.pressure) if len(f.pressure) else None, source=f.source)
            self.get_logger().info(f"forecast from the weather node ({f.source})")
            return Atmosphere(site.altitude, profile)
        if self.p["require_weather"]:
            raise WeatherMissing(f"no forecast from the weather node within weather_timeout = {timeout:g} s "
                                 "(require_weather is set): not flying in other weather")
        source = self.p["wind"] or self.config.weather
        self.get_logger().warn(f"no weather node within {timeout:g} s: flying in "
                               f"{source or 'still air (standard atmosphere)'}")
        return load_atmosphere(source, site)

    def fly_in_the_loop(self) -> dict:
        with self._busy:
            measured = self.loop.run(self.atmosphere(), self.stopping)
            self.get_logger().info(f"in the loop: {summary_line(measured)}")
            return measured

    def fly_and_publish(self) -> FlightResult:
        with self._busy:
            result = fly(self.config, self.atmosphere(), scenario=self.p["scenario"] or None)
            for key, message in sanity.after_flight(self.config, result):
                self.get_logger().warn(f"{key}: {message}")
            self._wait_for_subscribers()
            s = result.summary()
            self.get_logger().info(f"flown: apogee {s['apogee_m']:.1f} m at {s['time_to_apogee_s']:.2f} s, "
                                   f"landing [{s['landing_east_m']:.1f}, {s['landing_north_m']:.1f}] m; publishing")
            self._publish(result)
            return result

    def _reliable_subscribers(self, topic):
        # Best-effort subscribers are promised nothing, and one is no recorder: a node with
        # use_sim_time listens to /clock best effort before any recorder has subscribed.
        return sum(e.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                   for e in self.get_subscriptions_info_by_topic(topic))

    def _wait_for_subscribers(self):
        wanted, deadline = self.p["wait_for_subscribers"], time.monotonic() + SUBSCRIBER_TIMEOUT_S
        topics = [pub.topic_name for pub in [*self.streams.values(), self.events]]
        missing = topics
        # rclpy offers no wait on graph changes (ros2/rclpy#929; its own wait_for_node polls too): poll,
        # ending at once on a stop.
        while wanted and missing and time.monotonic() < deadline and not self.stopping.wait(0.02):
            missing = [t for t in topics if self._reliable_subscribers(t) < wanted]
        if wanted and missing:
            self.get_logger().warn(f"publishing although {', '.join(missing)} had fewer than {wanted} reliable "
                                   f"subscribers after {SUBSCRIBER_TIMEOUT_S:g} s: their first messages may be lost")

    def _publish(self, result):
        p = self.p
        frames = (p["frame_id"], p["child_frame_id"], p["imu_frame_id"])
        noise = None
        if p["accel_noise"] > 0 or p["gyro_noise"] > 0 or any(p["accel_bias"]):
            noise = (np.random.default_rng(p["noise_seed"]), p["accel_noise"], np.asarray(p["accel_bias"], float),
                     p["gyro_noise"])
        samples = list(sample(result, p["publish_rate"], pad_time=p["pad_time"]))
        # ROS time 0 is the first pad sample: a ROS time is never negative.
        origin = samples[0].t
        # Serialised once, before the clock starts: publishing is then a byte copy per message.
        streams = telemetry_streams(samples, geodetic([s.position for s in samples], self.config.site), frames, noise,
                                    origin)
        times = [s.t - origin for s in samples]
        events = [replace(e, t=e.t - origin) for e in sorted(result.bodies[result.main].events, key=lambda e: e.t)]
        rtf, k = p["real_time_factor"], 0
        start_wall, t0 = time.monotonic(), times[0]
        last = None
        for i, t in enumerate(times):
            if self.stopping.is_set():
                return
            if rtf > 0:
                delay = start_wall + (t - t0) / rtf - time.monotonic()
                if delay > 0 and self.stopping.wait(delay):
                    return
                now = time.monotonic()
                if last is not None:
                    self.jitter.append(now - last - 1.0 / (p["publish_rate"] * rtf))
                last = now
            while k < len(events) and events[k].t <= t:
                self.events.publish(event_message(events[k], frames[0]))
                k += 1
            for key, publisher in self.streams.items():
                publisher.publish(streams[key][i])
        for event in events[k:]:
            self.events.publish(event_message(event, frames[0]))
        wall = time.monotonic() - start_wall
        reached = (times[-1] - t0) / wall if wall > 0 else float("inf")
        if rtf > 0 and reached < 0.95 * rtf:
            self.get_logger().warn(f"real_time_factor {rtf:g} asked, {reached:.1f} reached: this machine cannot "
                                   f"publish {len(self.streams)} topics at {p['publish_rate']:g} Hz that fast")
        self.get_logger().info(f"published {len(times)} samples of {times[-1] - t0:.1f} s in {wall:.2f} s "
                               f"({reached:.1f}x real time)")
        wait_for_acks(self, [*self.streams.values(), self.events], p["ack_timeout"])

    def _on_fly(self, request, response):
        if self._busy.locked():
            response.success, response.message = False, "a flight is being published"
            return response
        threading.Thread(target=self.fly_and_publish if self.loop is None else self.fly_in_the_loop, daemon=True).start()
        response.success, response.message = True, "flying"
        return response


def main(args: list[str] | None = None) -> int:
    def work(node):
        if node.p["autostart"] and node.loop is not None:
            node.fly_in_the_loop()
            return node.p["exit_when_done"]
        if node.p["autostart"]:
            node.fly_and_publish()
            if node.jitter:
                j = np.abs(np.array(node.jitter)) * 1e3
                node.get_logger().info(f"publish period jitter: p50 {np.percentile(j, 50):.3f} ms, "
                                       f"p99 {np.percentile(j, 99):.3f} ms over {j.size} periods")
            return node.p["exit_when_done"]
        return False
    # In the loop every tick waits on a round trip through the executor: the events executor's (the
    # multi-threaded one's dispatch starved the loop's thread of the GIL, 30 ms a tick).
    return run_node(FlightSim, work, args,
                    executor=lambda node: fast_executor() if node.loop is not None else MultiThreadedExecutor(num_threads=4))


if __name__ == "__main__":
    sys.exit(main())
