"""Recovery as described: parachutes (C_D and area or diameter, the airframe's drag under them, the
trigger, the delay) and drag devices (air brakes: their window, or their actuator when a flight computer
commands them, and their drag area).
"""
from __future__ import annotations

import math

from rocket_sim.core.rocket import (
    DragDevice,
    Parachute,
    Recovery,
)
from rocket_sim.io.config.section import Section


def _drag_devices(sec):
    devices = []
    for k, item in enumerate(sec.raw("drag_devices", []) or []):
        c = Section(sec.path, f"{sec.where('drag_devices')}[{k}]", item)
        name = str(c.raw("name", f"device_{k + 1}"))
        cda = c.number("c_d", required=True, positive=True) * c.number("area", required=True, positive=True)
        times = {}
        commanded = c.section("commanded")
        if commanded is not None:
            if c.has("open") or c.has("close"):
                raise c.error("commanded", "a commanded device has no open or close of its own")
            # The rate: deployment fraction per second (none given: the actuator is as fast as the commands).
            rate = commanded.number("rate", positive=True)
            times = {"commanded": True, "rate": math.inf if rate is None else rate,
                     "latency": commanded.number("latency", default=0.0, minimum=0.0)}
            commanded.finish()
        for when in ("open", "close"):
            sub = c.section(when)
            if sub is None:
                continue
            given = [key for key in ("time", "after_burnout") if sub.has(key)]
            if len(given) != 1:
                raise c.error(when, "expected {time: s} or {after_burnout: s}")
            times[f"{when}_{given[0]}"] = sub.number(given[0], minimum=0.0)
            sub.finish()
        c.finish()
        device = DragDevice(name, cda, **times)
        opens, closes = device.window(0.0)
        if device.open_after_burnout is None and device.close_after_burnout is None and closes <= opens:
            raise c.error("close", f"closes at {closes:g} s, before it opens at {opens:g} s")
        devices.append(device)
    return tuple(devices)


DEPLOY_TRIGGERS = {"altitude": "deploy_altitude", "time": "deploy_time", "after_burnout": "after_burnout",
                   "descent_rate": "descent_rate"}
"""A parachute's ``deploy`` mapping key -> the Parachute field it sets."""


def _recovery(sec):
    if sec is None:
        return Recovery()
    p_fail = sec.number("failure_probability", default=0.0, minimum=0.0)
    if p_fail > 1:
        raise sec.error("failure_probability", f"must be between 0 and 1, got {p_fail:g}")
    chutes = []
    for k, item in enumerate(sec.list("parachutes")):
        c = Section(sec.path, f"{sec.where('parachutes')}[{k}]", item)
        name = str(c.raw("name", f"parachute_{k + 1}"))
        c_d = c.number("c_d", required=True, positive=True)
        if c.has("diameter") == c.has("area"):
            raise c.error("area", "give exactly one of 'area' and 'diameter'")
        area = c.number("area", positive=True) if c.has("area") else math.pi * c.number("diameter", positive=True) ** 2 / 4
        deploy = c.raw("deploy", "apogee")
        trigger = {}
        if isinstance(deploy, dict) and len(deploy) == 1 and set(deploy) <= set(DEPLOY_TRIGGERS):
            (key, field_name), = ((k, DEPLOY_TRIGGERS[k]) for k in deploy)
            trigger[field_name] = Section(c.path, c.where("deploy"), deploy).number(key, minimum=0.0)
        elif deploy == "previous" and k == 0:
            raise c.error("deploy", "previous on the first parachute: there is no previous one to follow (apogee?)")
        elif deploy not in ("apogee", "previous"):
            raise c.error("deploy", "expected apogee, previous (the delay after the previous parachute), "
                                    f"{{altitude: m}}, {{time: s}}, {{after_burnout: s}} or {{descent_rate: m/s}}, "
                                    f"got {deploy!r}")
        chutes.append(Parachute(name, c_d, area, delay=c.number("delay", default=0.0, minimum=0.0),
                                inflation=c.number("inflation", default=0.0, minimum=0.0),
                                body_cda=c.number("body_cda", default=None, minimum=0.0), **trigger))
        c.finish()
    sec.finish()
    altitudes = [c.deploy_altitude for c in chutes if c.deploy_altitude is not None]
    if altitudes != sorted(altitudes, reverse=True):
        raise sec.error("parachutes", "altitude-triggered parachutes must be listed from the highest down")
    return Recovery(tuple(chutes), p_fail)
