"""Where and how the flight starts: the site, the tower and its buttons, an air start, the weather file,
the integration's tolerances and limits.
"""
from __future__ import annotations

import math
from datetime import UTC, datetime
from pathlib import Path

from rocket_sim.core.constants import GRAVITY_MODELS
from rocket_sim.core.rocket import (
    InitialState,
    Integration,
    LaunchSite,
    LaunchTower,
)
from rocket_sim.io.config.section import Section, _numbers, _vector, _whole
from rocket_sim.io.errors import InputError


def _launch(sec, base):
    if sec is None:
        return LaunchTower(), LaunchSite(), None, GRAVITY_MODELS[0], None, False
    tower_sec, site_sec, initial_sec = sec.section("tower"), sec.section("site"), sec.section("initial")
    if initial_sec is not None and tower_sec is not None:
        raise sec.error("initial", "give either 'tower' (a flight from the pad) or 'initial' (one that starts in the "
                                   "air), not both")
    initial = _initial(initial_sec) if initial_sec is not None else None
    weather = sec.file("weather", base, "weather file")
    gravity = sec.raw("gravity", GRAVITY_MODELS[0])
    if gravity not in GRAVITY_MODELS:
        raise sec.error("gravity", f"expected one of {', '.join(GRAVITY_MODELS)}, got {gravity!r}")
    earth_rotation = sec.raw("earth_rotation", False)
    if not isinstance(earth_rotation, bool):
        raise sec.error("earth_rotation", f"expected true or false, got {earth_rotation!r}")
    when = sec.raw("time")
    if when is not None:
        try:
            when = when if isinstance(when, datetime) else datetime.fromisoformat(str(when).replace("Z", "+00:00"))
        except ValueError:
            raise sec.error("time", f"expected an ISO 8601 time such as 2020-02-23T16:00:00Z, got {when!r}") from None
        when = when if when.tzinfo else when.replace(tzinfo=UTC)
    sec.finish()
    tower = LaunchTower()
    if tower_sec:
        elevation = tower_sec.number("elevation_deg", default=90.0)
        if not 0 < elevation <= 90:
            raise tower_sec.error("elevation_deg", f"must be in (0, 90] degrees, got {elevation:g}")
        buttons = tuple(float(b) for b in _numbers(tower_sec, "buttons", tower_sec.raw("buttons", [])))
        tower = LaunchTower(tower_sec.number("length", default=0.0, minimum=0.0), math.radians(elevation),
                            math.radians(tower_sec.number("azimuth_deg", default=0.0)), buttons)
        tower_sec.finish()
    site = LaunchSite(time=when)
    if site_sec:
        lat = site_sec.number("latitude", default=0.0)
        if not -90 <= lat <= 90:
            raise site_sec.error("latitude", f"must be within [-90, 90] degrees, got {lat:g}")
        site = LaunchSite(lat, site_sec.number("longitude", default=0.0), site_sec.number("altitude", default=0.0),
                          when)
        site_sec.finish()
    return tower, site, (str(weather) if weather is not None else None), gravity, initial, earth_rotation


def launch_block(sec: Section, base: Path) -> tuple[LaunchSite, str | None]:
    """The site (with its launch time) and the weather file of a ``launch`` mapping read alone, as a fleet
    file gives it for a flight without a rocket description."""
    _, site, weather, *_ = _launch(sec, base)
    return site, weather


def _check_buttons(path, tower, body_length):
    where = "launch.tower.buttons"
    for b in tower.buttons:
        if not 0 <= b <= body_length:
            raise InputError(path, where, f"a button at {b:g} m is not on the {body_length:g} m rocket")
    if tower.buttons and tower.guided(body_length) <= 0:
        raise InputError(path, where, f"the last button is {body_length - max(tower.buttons):g} m from the tail: "
                                      f"more than the {tower.length:g} m rail, which would not guide the rocket")


def _initial(sec):
    elevation = sec.number("elevation_deg", default=90.0)
    if not -90 <= elevation <= 90:
        raise sec.error("elevation_deg", f"must be within [-90, 90] degrees, got {elevation:g}")
    initial = InitialState(time=sec.number("time", default=0.0, minimum=0.0), position=_vector(sec, "position"),
                           velocity=_vector(sec, "velocity"), elevation=math.radians(elevation),
                           azimuth=math.radians(sec.number("azimuth_deg", default=0.0)),
                           roll=math.radians(sec.number("roll_deg", default=0.0)), body_rates=_vector(sec, "body_rates"))
    if initial.position[2] < 0:
        raise sec.error("position", f"the start must not be below the pad (z = {initial.position[2]:g} m)")
    sec.finish()
    return initial


def _integration(sec):
    if sec is None:
        return Integration()
    d = Integration()
    integ = Integration(rtol=sec.number("rtol", d.rtol, positive=True), atol=sec.number("atol", d.atol, positive=True),
                        max_step=sec.number("max_step", d.max_step, positive=True),
                        max_time=sec.number("max_time", d.max_time, positive=True),
                        max_altitude=sec.number("max_altitude", d.max_altitude, positive=True),
                        max_steps=_whole(sec, "max_steps", d.max_steps, 100, 10_000_000))
    sec.finish()
    return integ
