"""What the stored simulations flew: the motor rebuilt from their Thrust and Motor mass series, the drag
curve from their axial drag coefficient, the stages of a two-stage design.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from rocket_sim.io.errors import InputError
from rocket_sim.io.openrocket.document import StoredSimulation, _float
from rocket_sim.io.openrocket.tree import _buttons_on, _ejection, _Importer, _parachutes, _put, _scale_subtree, covers_parts
from rocket_sim.io.openrocket.weather import _launch_air, condition


def _motor_from_series(series, motor_el, start=0.0, stop=math.inf, mass_after=0.0):
    """A thrust table and masses rebuilt from a simulation's Thrust and Motor mass series, over its
    flight times [start, stop) (a stage's motor), its time from ``start``; ``mass_after``: the mass
    of the motors still aboard after this one (an upper stage's, in a booster's series)."""
    t, thrust, motor_mass = series["Time"], series["Thrust"], series["Motor mass"]
    pick = np.isfinite(t) & np.isfinite(thrust) & (t >= start - 1e-9) & (t < stop)
    t, thrust, motor_mass = t[pick] - start, thrust[pick], motor_mass[pick]
    burning = np.flatnonzero(thrust > 0)
    if burning.size < 2:
        return None
    last = min(burning[-1] + 1, t.size - 1)
    times, values = t[: last + 1].copy(), thrust[: last + 1].copy()
    values[-1] = 0.0
    keep = np.r_[True, np.diff(times) > 0]
    total = float(motor_mass[0]) - mass_after
    burnt = float(motor_mass[0] - np.nanmin(motor_mass))
    return {"name": motor_el.findtext("designation", "motor"), "thrust": {"t": times[keep].round(6).tolist(),
                                                                          "values": values[keep].round(4).tolist()},
            "propellant_mass": round(min(burnt, total), 6), "total_mass": round(total, 6),
            "length": _float(motor_el.findtext("length")), "diameter": _float(motor_el.findtext("diameter"))}


def drag_curves(sim: StoredSimulation, bin_width: float = 0.01, start: float = 0.0, stop: float = math.inf,
                series: dict[str, np.ndarray] | None = None) -> tuple[dict | None, dict | None]:
    """OpenRocket's axial drag coefficient of a stored simulation over Mach, powered and coasting,
    as drag tables ({mach, values}; None where the ascent has no such samples): the median of each
    Mach bin of the ascent between flight times ``start`` and ``stop`` (its samples rounded to 3
    decimals as OpenRocket stores them). ``series``: another data branch (a booster's)."""
    s = sim.series if series is None else series
    if not {"Time", "Mach number", "Axial drag coefficient", "Thrust"} <= set(s):
        return None, None
    t, mach, c_a, thrust = s["Time"], s["Mach number"], s["Axial drag coefficient"], s["Thrust"]
    if series is None:
        ascent = t <= min(stop, next((time for kind, time in sim.events if kind == "apogee"), t[-1]))
    else:  # a booster's branch: its whole flight up to its own apogee
        ascent = s.get("Vertical velocity", np.ones_like(t)) > 0
    ok = ascent & (t > start) & np.isfinite(mach) & np.isfinite(c_a) & (c_a > 0) & (mach > 0.02)
    out = []
    for powered in (True, False):
        pick = ok & ((thrust > 0) if powered else (thrust <= 0))
        if pick.sum() < 2:
            out.append(None)
            continue
        bins = np.round(mach[pick] / bin_width).astype(int)
        grid = np.unique(bins)
        values = [float(np.median(c_a[pick][bins == b])) for b in grid]
        out.append({"mach": (grid * bin_width).round(4).tolist(), "values": np.round(values, 4).tolist()})
    return tuple(out)


def _choose(path, sims, simulation):
    if simulation is not None:
        chosen = next((s for s in sims if s.name == simulation), None)
        if chosen is None:
            raise InputError(path, "--simulation", f"no stored simulation {simulation!r} (stored: "
                                                  f"{', '.join(repr(s.name) for s in sims) or 'none'})")
        return chosen
    return sims[0] if sims else None


def _stage(path, root, stage, x, configid=None):
    """The importer of one stage, its components placed from x (m from the nose tip)."""
    imp = _Importer(path, root, configid)
    end = imp.stage(stage, x)
    if end <= x:
        raise InputError(path, f"<stage> {stage.findtext('name', '')!r}", "the stage has no body")
    mass = imp.num(stage, "overridemass")
    if mass is not None and covers_parts(stage, "mass"):
        _scale_subtree(imp.components, 0, mass, imp.notes, f"the stage's <overridemass> {mass:g} kg")
    for c in imp.components:
        c["mass"] = round(c["mass"], 9)
    return imp, end


def _with_motor_mass(series, imp, designation, aboard=None):
    """``series`` with "Motor mass" where OpenRocket 15.03 stored only "Propellant mass": the propellant plus
    the motor's case, the case being the simulation's launch mass less the parts ``aboard`` (the
    design's, by default) and the propellant (said in a warning); the series unchanged where that
    cannot be done."""
    if "Motor mass" in series or not {"Propellant mass", "Mass"} <= set(series):
        return series
    propellant, total = series["Propellant mass"], series["Mass"]
    case = float(total[0] - propellant[0] - sum(c["mass"] for c in (imp.components if aboard is None else aboard)))
    if not (np.isfinite(case) and case >= 0.0):
        return series
    imp.warnings.append(f"motor {designation}: OpenRocket 15.03 stored its propellant, not its total mass: the case "
                        f"({case * 1000:.0f} g) is the simulation's launch mass less the parts and the propellant")
    return {**series, "Motor mass": propellant + case}


def _impulse_class_floor(designation):
    """N s: the least total impulse of a designation's class ('L730' -> L: above 2560 N s), or None."""
    match = re.search(r"(?:^|\s)(1/[248])?([A-O])\d", designation)
    if match is None:
        return None
    fraction = int(match.group(1)[2]) if match.group(1) else 1  # 1/2A: half an A's floor
    return 1.25 * 2 ** (ord(match.group(2)) - ord("A")) / fraction


def _cut_short(chosen, entry, designation, window):
    """Why a motor rebuilt from ``chosen``'s series cannot be what flew, or None: series that end before
    the simulation's own burnout event, or less impulse than the designation's class holds."""
    t_end = float(np.nanmax(chosen.series["Time"]))
    burnouts = [t for kind, t in chosen.events if kind == "burnout" and window[0] <= t < window[1]]
    if window == (0.0, math.inf) and burnouts and t_end < burnouts[0] - 1e-6:
        return (f"its series end at {t_end:g} s, before the motor's burnout at {burnouts[0]:g} s: the stored "
                "simulation is cut short (run it again in OpenRocket, or give --motor FILE.eng)")
    floor = _impulse_class_floor(designation)
    impulse = float(np.trapezoid(entry["thrust"]["values"], entry["thrust"]["t"]))
    if floor is not None and impulse < 0.9 * floor:
        return (f"the rebuilt {designation} gives {impulse:.0f} N s, less than its class's {floor:g} N s: the "
                "stored simulation is cut short (run it again in OpenRocket, or give --motor FILE.eng)")
    return None


def _motor(path, imp, chosen, motor_file, shift=0.0, window=(0.0, math.inf), mass_after=0.0, aboard=None):
    """(motor entry, notes, the motor element) of a stage's motor mount, its position from ``shift``;
    ``aboard``: the parts the stored launch mass holds besides the motors (a stack's: both stages')."""
    if not imp.motor_mounts:
        raise InputError(path, "<innertube>", "no motor mount in the stage")
    mount_el, mount = imp.motor_mounts[0]
    motors = mount_el.findall("motormount/motor")
    configid = chosen.configid if chosen else (motors[0].get("configid") if motors else None)
    motor_el = next((m for m in motors if m.get("configid") == configid), motors[0] if motors else None)
    if motor_el is None:
        raise InputError(path, "<motormount>", "no motor in the motor mount")
    designation = f"{motor_el.findtext('manufacturer', '')} {motor_el.findtext('designation', '')}".strip()
    overhang = imp.num(mount_el.find("motormount"), "overhang", 0.0)
    length = _float(motor_el.findtext("length")) or 0.0
    position = round(mount.x0 + mount.length + overhang - length - shift, 6)
    notes = {("position",): "forward end: the motor mount's aft end + <overhang> - the motor's <length>"}
    if motor_file is not None:
        notes[("file",)] = f"given for {designation}"
        return {"file": str(Path(motor_file).resolve()), "position": position}, notes, motor_el
    series = {} if chosen is None else _with_motor_mass(chosen.series, imp, designation, aboard)
    if not {"Time", "Thrust", "Motor mass"} <= set(series):
        raise InputError(path, "motor", f"OpenRocket stores only the motor's designation ({designation}) and "
                                        "no simulation holds its Thrust and Motor mass: give --motor FILE.eng")
    entry = _motor_from_series(series, motor_el, *window, mass_after=mass_after)
    if entry is None:
        raise InputError(path, "motor", f"the simulation {chosen.name!r} records no thrust: give --motor FILE.eng")
    problem = _cut_short(chosen, entry, designation, window)
    if problem:
        raise InputError(path, f"simulation {chosen.name!r}", problem)
    entry["position"] = position
    notes[("thrust",)] = f"{designation}: rebuilt from simulation {chosen.name!r}'s Thrust series (its time steps)"
    notes[("propellant_mass",)] = "its Motor mass series over the burn"
    imp.warnings.append(f"motor {designation}: thrust curve rebuilt from the stored simulation {chosen.name!r}")
    return entry, notes, motor_el


def _drag(path, chosen, drag, window=(0.0, math.inf), series=None):
    if drag != "openrocket":
        return {"estimate": True}, {("estimate",): "this project's drag estimate from the components"}
    on, off = drag_curves(chosen, start=window[0], stop=window[1], series=series) if chosen else (None, None)
    whose = "powered (Mach bins of 0.01)"
    if on is None and off is None and chosen is not None and (window[0] > 0 or series is not None):
        # A stage parted after the apogee has no climb of its own to take a curve from: the stack's.
        on, off = drag_curves(chosen)
        whose = "the complete rocket's climb (the stages parted after the apogee)"
    if on is None and off is None:
        raise InputError(path, "--drag", "no stored simulation holds OpenRocket's Axial drag coefficient")
    return ({"c_d": on or off, "c_d_power_off": off or on},
            {("c_d",): f"OpenRocket's Axial drag coefficient in {chosen.name!r}, {whose}",
             ("c_d_power_off",): "the same, coasting"})


def _deployment(path, chute, motor_el, separation, warnings):
    """A device's trigger with the ejection charge's delay and the stage separation's time resolved."""
    if chute["deploy"] == "ejection":
        return _ejection(chute, motor_el, warnings)
    if chute["deploy"] == "lowerstageseparation":
        if separation is None:
            raise InputError(path, chute["name"], "opens at the lower stage's separation, and there is none")
        return {"time": round(separation, 6)}
    return chute["deploy"]


def _configuration(imp, path, chosen, motor_file, drag, shift=0.0, window=(0.0, math.inf), mass_after=0.0,
                   series=None, prefix=(), unpowered=False, aboard=None, separation=None):
    """One configuration of the description (components, motor unless ``unpowered``, drag, recovery)
    and its notes; ``separation``: the stage separation's time (s), for a device opened by it."""
    notes = {}
    components = [dict(c) for c in imp.components]
    for c in components:
        for key in ("position", "x_cm"):
            if key in c:
                c[key] = round(c[key] - shift, 9)
    end = max(c["position"] + c["length"] for c in components if c["type"] in ("nose_cone", "body_tube", "transition"))
    components += [extra for c in list(components) if c["type"] == "rail_button"
                   for extra in [_buttons_on(c, end, imp.warnings)] if extra]
    _put(notes, prefix, {k: v for k, v in imp.notes.items()})
    motor, motor_notes, motor_el = (None, {}, None) if unpowered else _motor(path, imp, chosen, motor_file, shift,
                                                                               window, mass_after, aboard)
    _put(notes, prefix + ("motor",), motor_notes)
    drag_entry, drag_notes = _drag(path, chosen, drag, window, series)
    _put(notes, prefix + ("drag",), drag_notes)
    recovery_notes = {}
    chutes = [{**c, "deploy": _deployment(path, c, motor_el, separation, imp.warnings)} for c in imp.chutes]
    data = {"components": components, **({"motor": motor} if motor else {}), "drag": drag_entry,
            "recovery": {"parachutes": _parachutes(chutes, recovery_notes)}}
    _put(notes, prefix, recovery_notes)
    return data, notes, motor_el


def _flown_in(sim, imported, taken):
    """The weather ``sim`` flew in, onto ``imported``: its average wind, its launch temperature and
    pressure, and warnings for what of it is not modelled; OpenRocket's defaults taken go to ``taken``."""
    c = sim.conditions
    speed = condition(sim, "windaverage", taken)
    imported.wind = (speed, math.degrees(condition(sim, "winddirection", taken)))
    if c.get("windmodeltype", "Average").lower() != "average" and speed:
        imported.warnings.append(f"simulation {sim.name!r}: OpenRocket's {c['windmodeltype']} wind model; flown in "
                                 f"its average wind, {speed:g} m/s")
    imported.launch_air = _launch_air(sim, imported.warnings)
    turbulence = _float(c.get("windturbulence")) or 0.0
    if turbulence > 0 and speed:
        imported.warnings.append(f"simulation {sim.name!r}: wind turbulence {turbulence:g} is not modelled (steady wind)")


def _two_stage(path, root, stages, chosen, motor_file, drag, name):
    if motor_file is not None:
        raise InputError(path, "--motor", "a two-stage design's motors come from its stored simulation")
    if chosen is None or not chosen.branches or len(chosen.branches) < 2:
        raise InputError(path, "<simulations>", "a two-stage design needs a stored simulation of both stages")
    upper_imp, x_sep = _stage(path, root, stages[0], 0.0, chosen.configid)
    booster_imp, _ = _stage(path, root, stages[1], x_sep, chosen.configid)
    events = dict(reversed(chosen.events))  # the first of each kind
    ignitions = sorted(t for kind, t in chosen.events if kind == "ignition")
    # A dart: an upper stage with no motor, coasting from the separation.
    dart = not any(mount.findall("motormount/motor") for mount, _ in upper_imp.motor_mounts)
    if "stageseparation" not in events or (len(ignitions) < 2 and not dart):
        raise InputError(path, f"simulation {chosen.name!r}", "records no stage separation and second ignition")
    t_sep = events["stageseparation"]
    t_ign = t_sep if dart else ignitions[1]
    if dart:
        after = 0.0  # no motor aboard the upper stage
    elif "Motor mass" in chosen.series:
        after = chosen.series["Motor mass"][np.searchsorted(chosen.series["Time"], t_sep, side="right")]
    else:
        raise InputError(path, f"simulation {chosen.name!r}", "stores no Motor mass (OpenRocket 15.03 stored the "
                                                              "propellant's only): the upper stage's motor cannot be told "
                                                              "from the booster's")
    both = upper_imp.components + booster_imp.components
    upper, upper_notes, upper_motor = _configuration(upper_imp, path, chosen, None, drag, window=(t_ign, math.inf),
                                                     prefix=("stages", "upper"), unpowered=dart, separation=t_sep)
    booster, booster_notes, booster_motor = _configuration(booster_imp, path, chosen, None, drag, shift=x_sep,
                                                           window=(0.0, t_sep), mass_after=float(after),
                                                           series=chosen.branches[1][1], prefix=("stages", "booster"),
                                                           aboard=both, separation=t_sep)
    notes = {**upper_notes, **booster_notes}
    # The stack: both stages' components, the booster's motor, the upper motor as a mass aboard.
    stack = [dict(c) for c in both]
    for k, _ in enumerate(upper_imp.components):
        for key in ("mass", "position", "length"):
            if ("stages", "upper", "components", k, key) in notes:
                notes[("components", k, key)] = notes[("stages", "upper", "components", k, key)]
    if not dart:
        um = upper["motor"]
        stack.append({"type": "mass", "name": f"upper stage motor {um['name']}", "mass": um["total_mass"],
                      "position": round(um["position"] + um["length"] / 2, 6)})
        notes[("components", len(stack) - 1, "mass")] = "the upper stage's motor, loaded, until it ignites"
    stack_motor, motor_notes, _ = _motor(path, booster_imp, chosen, None, window=(0.0, t_sep), mass_after=float(after),
                                         aboard=both)
    _put(notes, ("motor",), motor_notes)
    stack_drag, drag_notes = _drag(path, chosen, drag, (0.0, t_sep))
    _put(notes, ("drag",), drag_notes)
    upper["name"], booster["name"] = stages[0].findtext("name", "upper"), stages[1].findtext("name", "booster")
    data = {"name": name, "components": stack, "motor": stack_motor, "drag": stack_drag,
            "stages": {"separation_time": round(t_sep, 6), "upper_ignition_delay": round(max(t_ign - t_sep, 0.0), 6),
                       "upper": upper, "booster": booster}}
    notes[("stages", "separation_time")] = f"simulation {chosen.name!r}: its stageseparation event"
    notes[("stages", "upper_ignition_delay")] = ("its second ignition event, after the separation" if not dart else
                                                 "none: the upper stage has no motor (a dart)")
    if dart:
        upper_imp.warnings.append(f"{upper['name']}: no motor of its own: it flies on unpowered from the separation")
    booster_imp.warnings.append(f"booster: flown from the separation with its own components, the positions "
                                f"from its fore end ({x_sep:g} m from the nose tip)")
    return data, notes, upper_imp.warnings + booster_imp.warnings
