"""``montecarlo``: runs Monte Carlo batches on request (action ``run_montecarlo``).

The wind of every flight comes from the weather node's ``sample_wind_profiles`` service; the rest is
the library's runner. Publishes feedback (flights completed), and when done ``landing_statistics``
(latched), ``landing_points`` (PoseArray) and ``landing_markers`` (MarkerArray: points and ellipses).
A goal out of bounds (n above max_flights, an unknown parameter, a negative or non-finite sigma) is
rejected with its reason, and the node goes on serving.
"""
import sys
import tempfile
import time

import numpy as np
from geometry_msgs.msg import PoseArray
from rclpy.action import ActionServer, GoalResponse
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from rocket_sim.flight.scenarios import SCENARIOS
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.ros.messages import LATCHED, landing_markers, landing_poses, statistics_message
from rocket_sim.ros.params import declare, integer, nonempty, number, run_node
from rocket_sim.stochastic import montecarlo as mc
from rocket_sim.stochastic.sampling import SigmaError, parse_sigmas
from rocket_sim_msgs.action import RunMonteCarlo
from rocket_sim_msgs.msg import LandingStatistics
from rocket_sim_msgs.srv import SampleWindProfiles

SERVICE_CHUNK = 1000


class MonteCarlo(Node):
    NAME = "montecarlo"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            "rocket": ("", "rocket description YAML; empty: the embedded demonstration rocket"),
            "scenario": ("", "default scenario of a goal that names none; empty: the description's",
                         lambda v: None if not v or v in SCENARIOS else f"must be one of {', '.join(SCENARIOS)}"),
            "max_flights": (20000, "largest n a goal may ask for", integer(1, 10_000_000)),
            "workers": (2, "worker processes", integer(1, 256)),
            "rtol": (mc.MC_TOLERANCE, "integration tolerance of the flights (rtol = atol)", number(1e-12, 0.1)),
            "frame_id": ("map", "frame of the landing points (ENU at the pad)", nonempty),
            "weather_timeout": (10.0, "seconds to wait for the weather node's service", number(0.0, 600.0)),
        })
        self.p = p
        self.config = mc.with_tolerance(load_rocket(p["rocket"] or default_rocket_path()), p["rtol"])
        self.weather = self.create_client(SampleWindProfiles, "sample_wind_profiles")
        self.statistics = self.create_publisher(LandingStatistics, "landing_statistics", LATCHED)
        self.points = self.create_publisher(PoseArray, "landing_points", LATCHED)
        self.markers = self.create_publisher(MarkerArray, "landing_markers", LATCHED)
        ActionServer(self, RunMonteCarlo, "run_montecarlo", self._execute, goal_callback=self._check)

    def _check(self, goal):
        problem = self.problem(goal)
        if problem:
            self.get_logger().warn(f"goal rejected: {problem}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def problem(self, goal):
        if not 1 <= goal.n <= self.p["max_flights"]:
            return f"n must be between 1 and max_flights = {self.p['max_flights']}, got {goal.n}"
        if goal.scenario and goal.scenario not in SCENARIOS:
            return f"unknown scenario '{goal.scenario}'"
        try:
            parse_sigmas(list(goal.sigma))
        except SigmaError as exc:
            return str(exc)
        return None

    def winds(self, seed, n):
        if not self.weather.wait_for_service(timeout_sec=self.p["weather_timeout"]):
            raise RuntimeError("the weather node's sample_wind_profiles service is not available")
        grid, winds = None, {}
        for first in range(0, n, SERVICE_CHUNK):
            request = SampleWindProfiles.Request(count=min(SERVICE_CHUNK, n - first), seed=seed, first_index=first,
                                                 lead_time_h=-1.0)
            future = self.weather.call_async(request)
            while not future.done():
                time.sleep(0.01)
            response = future.result()
            if not response.success:
                raise RuntimeError(f"weather service: {response.message}")
            for k, profile in enumerate(response.profiles):
                grid = np.array(profile.altitude)
                winds[first + k] = np.stack([profile.east, profile.north, profile.up], axis=1)
        return grid, winds

    def _execute(self, handle):
        goal = handle.request
        result = RunMonteCarlo.Result()
        try:
            spec = mc.MonteCarloSpec(self.config, goal.n, goal.seed, parse_sigmas(list(goal.sigma)), None, None,
                                     goal.scenario or self.p["scenario"] or None, winds=self.winds(goal.seed, goal.n))

            def feedback(done, total):
                handle.publish_feedback(RunMonteCarlo.Feedback(completed=done, total=total))

            with tempfile.TemporaryDirectory() as tmp:
                run = mc.run(spec, tmp, workers=self.p["workers"], on_chunk=feedback)
                points = np.vstack(list(mc.iter_landings(run.flights_csv)) or [np.zeros((0, 2))])
        except (RuntimeError, ValueError) as exc:
            handle.abort()
            result.success, result.message = False, str(exc)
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
        return result


def main(args=None):
    return run_node(MonteCarlo, None, args)


if __name__ == "__main__":
    sys.exit(main())
