"""The launch conditions of a stored simulation: the site, the rail, the wind and OpenRocket's extended
ISA as a profile.
"""
from __future__ import annotations

import math

import numpy as np

from rocket_sim.core.atmosphere import ISA_LAYERS, Atmosphere, Profile, launch_day_isa
from rocket_sim.io.openrocket.document import Imported, StoredSimulation, _float


def _launch_air(sim, warnings):
    """(temperature K, pressure Pa) at the site when ``sim`` flew in OpenRocket's extended ISA (the
    launch temperature and pressure its user gave), None in its plain ISA."""
    model, c = sim.conditions["atmosphere"], sim.conditions
    if model == "isa":
        return None
    temperature, pressure = _float(c.get("basetemperature")), _float(c.get("basepressure"))
    if model != "extendedisa" or temperature is None or pressure is None or temperature <= 0 or pressure <= 0:
        warnings.append(f"simulation {sim.name!r}: OpenRocket's {model!r} atmosphere without a usable launch "
                        "temperature and pressure: flown in the standard atmosphere")
        return None
    return temperature, pressure


def weather_profile(imported: Imported, top: float = 100000.0) -> tuple[Profile | None, str | None]:
    """A Profile of the chosen simulation's weather: its steady average wind and, for a launch
    temperature and pressure (OpenRocket's extended ISA, rocket_sim.core.atmosphere.launch_day_isa),
    the temperature and pressure every 100 m up to 51 km; with the same as CSV text (heights above
    the site). None for still standard air."""
    speed, direction = imported.wind or (0.0, 0.0)
    if not speed and imported.launch_air is None:
        return None, None
    east, north = -speed * math.sin(math.radians(direction)), -speed * math.cos(math.radians(direction))
    site = imported.data["launch"]["site"]["altitude"]
    name = f"{imported.source}: simulation {imported.simulation.name!r}"
    if imported.launch_air is None:
        profile = Profile(np.array([site - 1000.0, site + top]), np.full(2, east), np.full(2, north),
                          source=f"{name} wind")
        return profile, f"height,wind_east,wind_north\n0,{east:.6f},{north:.6f}\n{top:g},{east:.6f},{north:.6f}\n"
    # To 51 km (where the pressure is still within a profile file's bounds); above, Atmosphere keeps the
    # profile's last deviation from the standard.
    heights = np.union1d(np.arange(0.0, ISA_LAYERS[5] - site, 100.0), ISA_LAYERS[1:6] - site)
    temperature, pressure = launch_day_isa(site + heights, site, *imported.launch_air)
    profile = Profile(site + heights, np.full(heights.size, east), np.full(heights.size, north),
                      temperature=temperature, pressure=pressure, source=f"{name} weather (extended ISA)")
    rows = "".join(f"{h:g},{east:.6f},{north:.6f},{t:.4f},{p:.3f}\n" for h, t, p in zip(heights, temperature, pressure))
    return profile, "height,wind_east,wind_north,temperature,pressure\n" + rows


def atmosphere(imported: Imported) -> Atmosphere:
    """The atmosphere over the launch site the chosen simulation flew in: its wind, and its launch
    temperature and pressure if it gave them, else the standard atmosphere."""
    return Atmosphere(imported.data["launch"].get("site", {}).get("altitude", 0.0), weather_profile(imported)[0])


OPENROCKET_DEFAULTS = {"launchrodlength": 1.0, "launchrodangle": 0.0, "launchroddirection": 90.0,
                       "winddirection": math.pi / 2, "windaverage": 0.0, "launchaltitude": 0.0,
                       "launchlatitude": 28.61, "launchlongitude": -80.60}
"""What OpenRocket flies a simulation with when its file leaves a condition out (its SimulationOptions,
PinkNoiseWindModel and ApplicationPreferences): a 1 m vertical rod, aimed at azimuth 90 degrees, the
wind from the east (pi/2 rad), its default site at Cape Canaveral. The file's units: the rod's angle and
direction in degrees, the wind's direction in radians."""


def condition(sim: StoredSimulation, key: str, taken: list[str]) -> float:
    """A stored simulation's condition ``key`` as a number, OpenRocket's default (noted in ``taken``)
    where the file has none."""
    value = _float(sim.conditions.get(key))
    if value is None:
        taken.append(f"{key} {OPENROCKET_DEFAULTS[key]:g}")
        return OPENROCKET_DEFAULTS[key]
    return value


def _launch(sim, notes, taken):
    c = sim.conditions
    rod, angle = condition(sim, "launchrodlength", taken), condition(sim, "launchrodangle", taken)
    direction = condition(sim, "launchroddirection", taken)
    if c.get("launchintowind") == "true" and angle > 0:
        direction = math.degrees(condition(sim, "winddirection", taken))
    tower = {"length": rod, "elevation_deg": round(90.0 - angle, 6), "azimuth_deg": round(direction % 360, 6)}
    site = {key: condition(sim, f"launch{key}", taken) for key in ("latitude", "longitude", "altitude")}
    for key, tag in (("length", "launchrodlength"), ("elevation_deg", "90 - launchrodangle"),
                     ("azimuth_deg", "launchroddirection")):
        notes[("launch", "tower", key)] = f"simulation {sim.name!r}: <{tag}>"
    for key in site:
        notes[("launch", "site", key)] = f"simulation {sim.name!r}: <launch{key}>"
    return {"tower": tower, "site": site}
