"""``weather``: serves the forecast and sampled wind profiles.

Publishes the forecast once on ``forecast`` (rocket_sim_msgs/WindProfile, transient_local: late
subscribers get it) and serves ``sample_wind_profiles`` (rocket_sim_msgs/SampleWindProfiles): for
flights first_index.. of a run with a seed, the forecast plus the same difference profiles the Monte
Carlo runner draws for those flights.
"""
from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node
from rocket_sim_msgs.msg import WindProfile
from rocket_sim_msgs.srv import SampleWindProfiles

from rocket_sim.core.rocket import LaunchSite
from rocket_sim.io.profile import default_forecast_path, load_forecast
from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model
from rocket_sim.ros.messages import LATCHED, wind_profile_message
from rocket_sim.ros.params import declare, integer, nonempty, number, run_node
from rocket_sim.stochastic.sampling import FlightDraw, forecast_wind, sample_wind, stochastic_wind, wind_grid


class Weather(Node):
    NAME = "weather"

    def __init__(self):
        super().__init__(self.NAME)
        p = declare(self, {
            "forecast": ("", "forecast profile file (CSV, YAML, sounding); empty: the embedded default"),
            "wind_model": ("", "wind uncertainty model JSON; empty: the shipped one (learned from the fleet)"),
            "site_altitude": (0.0, "launch site altitude above mean sea level, m", number(-500.0, 9000.0)),
            "frame_id": ("map", "frame of the wind components (ENU)", nonempty),
            "max_profiles": (10000, "largest number of profiles one request may ask for", integer(1, 1_000_000)),
            "wind_noise": (False, "add the model's white noise to sampled profiles"),
        })
        self.p = p
        self.site = LaunchSite(altitude=p["site_altitude"])
        forecast_path = p["forecast"] or default_forecast_path()
        self.forecast = load_forecast(forecast_path, self.site)
        self.model = load_wind_model(p["wind_model"] or default_wind_model_path())
        self.publisher = self.create_publisher(WindProfile, "forecast", LATCHED)
        f = self.forecast
        grid = f.altitude
        self.publisher.publish(wind_profile_message(grid, forecast_wind(f, grid), 0.0, p["frame_id"], str(forecast_path),
                                                    f.temperature, f.pressure))
        self.create_service(SampleWindProfiles, "sample_wind_profiles", self._on_sample)
        self.get_logger().info(f"forecast {forecast_path}, wind model lead time {self.model.lead_time_h:g} h")

    def profiles(self, seed: int, first: int, count: int) -> tuple[np.ndarray, list[np.ndarray]]:
        """(grid, [(G, 3) wind]) of flights first..first+count-1 of a run with ``seed``."""
        grid = wind_grid(self.forecast, self.site.altitude, self.model)
        winds = []
        for index in range(first, first + count):
            draw = FlightDraw(index, {}, False, sample_wind(seed, index, self.model, self.p["wind_noise"]))
            winds.append(stochastic_wind(self.forecast, self.site.altitude, self.model, draw)[1])
        return grid, winds

    def _on_sample(self, request, response):
        if request.count < 1 or request.count > self.p["max_profiles"]:
            response.success = False
            response.message = f"count must be between 1 and max_profiles = {self.p['max_profiles']}, got {request.count}"
            return response
        if request.lead_time_h >= 0 and abs(request.lead_time_h - self.model.lead_time_h) > 1e-9:
            response.success = False
            response.message = (f"the wind model is for a lead time of {self.model.lead_time_h:g} h, "
                                f"not {request.lead_time_h:g} h")
            return response
        grid, winds = self.profiles(request.seed, request.first_index, request.count)
        response.profiles = [wind_profile_message(grid, w, 0.0, self.p["frame_id"], f"sample {request.seed} {i}")
                             for i, w in enumerate(winds, start=request.first_index)]
        response.success, response.message = True, f"{request.count} profiles"
        return response


def main(args: list[str] | None = None) -> int:
    return run_node(Weather, None, args)


if __name__ == "__main__":
    sys.exit(main())
