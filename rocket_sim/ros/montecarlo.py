"""``montecarlo``: runs Monte Carlo batches on request (action ``run_montecarlo``).

The wind of every flight comes from the weather node's ``sample_wind_profiles`` service (every call
with a timeout); the rest is the library's runner. Feedback (completed, total, elapsed, ETA) at least
every 0.5 s; when done ``landing_statistics`` (latched), ``landing_points`` (PoseArray) and
``landing_markers`` (MarkerArray: points and ellipses). A goal out of bounds (n above max_flights, an
unknown parameter, a negative or non-finite sigma) is rejected when it arrives (the reason in the
node's log), and the node goes on serving. A cancel stops the threads within a second (each ends the
flight it is in) and the goal ends CANCELED with the statistics of the flights completed. SIGINT or
SIGTERM stop a running goal the same way and shut the node down.
"""
from __future__ import annotations

import math
import sys
import threading
import time
from collections.abc import Callable

import numpy as np
from geometry_msgs.msg import PoseArray
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rocket_sim_msgs.action import RunMonteCarlo
from rocket_sim_msgs.msg import LandingStatistics
from rocket_sim_msgs.srv import SampleWindProfiles
from visualization_msgs.msg import MarkerArray

from rocket_sim.flight.scenarios import SCENARIOS
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.uncertainty import resolve_uncertainty
from rocket_sim.ros.messages import LATCHED, landing_markers, landing_poses, statistics_message
from rocket_sim.ros.params import SHARED, declare, integer, nonempty, number, run_node, shared_scenario
from rocket_sim.stochastic import montecarlo as mc
from rocket_sim.stochastic.sampling import SigmaError, parse_sigmas
from rocket_sim.stochastic.sinks import MemorySink

SERVICE_CHUNK = 1000
STOP_CHECK_S = 0.05
"""s: how often a wait for the weather service looks whether the goal was cancelled."""
FEEDBACK_PERIOD_S = 0.5


class MonteCarlo(Node):
    NAME = "montecarlo"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            **SHARED,
            "scenario": shared_scenario("default scenario of a goal that names none; empty: the description's"),
            "max_flights": (20000, "largest n a goal may ask for", integer(1, 10_000_000)),
            "workers": (2, "threads flying the flights", integer(1, 256)),
            "rtol": (mc.MC_TOLERANCE, "integration tolerance of the flights (rtol = atol)", number(1e-12, 0.1)),
            "weather_timeout": (10.0, "seconds to wait for the weather node's service", number(0.0, 600.0)),
            "uncertainty": ("fleet", "parameter means and sigmas: 'fleet' (learned from the shipped fleet), 'paper' "
                                     "(Table 7) or a rocket-sim calibrate file; a goal's sigmas override them", nonempty),
        })
        self.p = p
        self.uncertainty, _ = resolve_uncertainty(p["uncertainty"])
        self.config = mc.with_tolerance(load_rocket(p["rocket"] or default_rocket_path()), p["rtol"])
        self.weather = self.create_client(SampleWindProfiles, "sample_wind_profiles")
        self.statistics = self.create_publisher(LandingStatistics, "landing_statistics", LATCHED)
        self.points = self.create_publisher(PoseArray, "landing_points", LATCHED)
        self.markers = self.create_publisher(MarkerArray, "landing_markers", LATCHED)
        self.stopping = threading.Event()
        self._idle = threading.Event()
        self._idle.set()
        # Reentrant: a cancel request and the feedback timer are served while a goal runs.
        self.group = ReentrantCallbackGroup()
        ActionServer(self, RunMonteCarlo, "run_montecarlo", self._execute, goal_callback=self._on_goal,
                     cancel_callback=lambda handle: CancelResponse.ACCEPT, callback_group=self.group)

    def _on_goal(self, goal: RunMonteCarlo.Goal) -> GoalResponse:
        problem = self.problem(goal)
        if problem:
            self.get_logger().warn(f"goal rejected: {problem}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def problem(self, goal: RunMonteCarlo.Goal) -> str | None:
        if not 1 <= goal.n <= self.p["max_flights"]:
            return f"n must be between 1 and max_flights = {self.p['max_flights']}, got {goal.n}"
        if goal.scenario and goal.scenario not in SCENARIOS:
            return f"unknown scenario '{goal.scenario}'"
        try:
            parse_sigmas(list(goal.sigma), self.uncertainty.sigmas)
        except SigmaError as exc:
            return str(exc)
        return None

    def winds(self, seed: int, n: int, stop: Callable[[], bool]) -> tuple[np.ndarray, np.ndarray]:
        timeout = self.p["weather_timeout"]
        if not self.weather.wait_for_service(timeout_sec=timeout):
            raise RuntimeError(f"the weather node's sample_wind_profiles service is not available within {timeout:g} s")
        grid, winds = None, {}
        for first in range(0, n, SERVICE_CHUNK):
            if stop():
                raise mc.Cancelled
            request = SampleWindProfiles.Request(count=min(SERVICE_CHUNK, n - first), seed=seed, first_index=first,
                                                 lead_time_h=-1.0)
            response = self._answer(self.weather.call_async(request), timeout, stop)
            if not response.success:
                raise RuntimeError(f"weather service: {response.message}")
            for k, profile in enumerate(response.profiles):
                grid = np.array(profile.altitude)
                winds[first + k] = np.stack([profile.east, profile.north, profile.up], axis=1)
        return grid, winds

    @staticmethod
    def _answer(future, timeout, stop):
        """The service's response, woken by the future itself; a cancel is looked at every STOP_CHECK_S."""
        answered = threading.Event()
        future.add_done_callback(lambda _: answered.set())
        deadline = time.monotonic() + timeout
        while not answered.wait(min(STOP_CHECK_S, max(0.0, deadline - time.monotonic()))):
            if stop():
                future.cancel()
                raise mc.Cancelled
            if time.monotonic() >= deadline:
                future.cancel()
                raise RuntimeError(f"the weather node did not answer sample_wind_profiles within {timeout:g} s")
        return future.result()

    def wait_idle(self, timeout: float) -> None:
        """Wait for a running goal to finish (it stops when the node shuts down)."""
        self._idle.wait(timeout)

    def _execute(self, handle):
        self._idle.clear()
        try:
            return self._run_goal(handle)
        finally:
            self._idle.set()

    def _run_goal(self, handle):
        goal = handle.request
        result = RunMonteCarlo.Result()
        started, progress = time.monotonic(), [0, goal.n]

        def stop():
            return handle.is_cancel_requested or self.stopping.is_set()

        def send_feedback():
            done, total = progress
            elapsed = time.monotonic() - started
            eta = elapsed * (total - done) / done if done else math.nan
            handle.publish_feedback(RunMonteCarlo.Feedback(completed=done, total=total, elapsed_s=elapsed, eta_s=eta))

        timer = self.create_timer(FEEDBACK_PERIOD_S, send_feedback, callback_group=self.group)
        try:
            spec = mc.MonteCarloSpec(self.config, goal.n, goal.seed, parse_sigmas(list(goal.sigma), self.uncertainty.sigmas),
                                     None, None, goal.scenario or self.p["scenario"] or None,
                                     winds=self.winds(goal.seed, goal.n, stop), means=dict(self.uncertainty.means))

            def on_chunk(done, total):
                progress[:] = [done, total]
                send_feedback()

            run = mc.run(spec, MemorySink(), workers=self.p["workers"], progress=on_chunk, should_stop=stop)
            points = np.vstack(list(run.sink.rows(("landing_east_m", "landing_north_m"))) or [np.zeros((0, 2))])
        except mc.Cancelled:
            run, points = None, np.zeros((0, 2))
        except (RuntimeError, ValueError) as exc:
            handle.abort()
            result.success, result.message = False, str(exc)
            return result
        finally:
            self.destroy_timer(timer)
        if run is None or run.summary["cancelled"]:
            summary = run.summary if run else {"n": 0, "n_failed": 0, "n_parachute_failures": 0, "seed": goal.seed,
                                               "scenario": goal.scenario}
            result.statistics = statistics_message(summary, self.config.site, 0.0, self.p["frame_id"])
            result.landings = landing_poses(points, 0.0, self.p["frame_id"])
            result.success = False
            result.message = f"canceled after {summary['n']} of {goal.n} flights"
            if handle.is_cancel_requested:
                handle.canceled()
            else:
                handle.abort()
                result.message += " (the node is shutting down)"
            return result
        now = self.get_clock().now().nanoseconds * 1e-9
        stats = statistics_message(run.summary, self.config.site, now, self.p["frame_id"])
        result.statistics, result.landings = stats, landing_poses(points, now, self.p["frame_id"])
        self.statistics.publish(stats)
        self.points.publish(result.landings)
        if "landing_cov" in run.summary:
            mean = [run.summary["landing_mean_east_m"], run.summary["landing_mean_north_m"]]
            self.markers.publish(landing_markers(points, mean, np.array(run.summary["landing_cov"]), now,
                                                 self.p["frame_id"]))
        handle.succeed()
        result.success, result.message = True, f"{run.summary['n']} flights, {run.summary['n_failed']} failed"
        notes = run.summary.get("notes", [])
        if notes:
            result.message += "; " + "; ".join(notes)
        return result


def main(args: list[str] | None = None) -> int:
    return run_node(MonteCarlo, None, args)


if __name__ == "__main__":
    sys.exit(main())
