"""OpenRocket's component tree as this project's components: shells with their walls, fin sets, lugs and
buttons, inner parts and recovery devices as point masses, with a note on where each value came from.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from xml.etree import ElementTree

import numpy as np

from rocket_sim.aero.components import Shell
from rocket_sim.aero.descent import STREAMER_C_D
from rocket_sim.io.errors import InputError
from rocket_sim.io.openrocket.document import _float

SHELLS = ("nosecone", "bodytube", "transition")


FIN_SETS = ("trapezoidfinset", "ellipticalfinset", "freeformfinset")


POINT_PARTS = ("innertube", "tubecoupler", "centeringring", "bulkhead", "engineblock", "launchlug", "railbutton",
               "masscomponent", "parachute", "streamer", "shockcord")


REFUSED = {"podset": "pods", "tubefinset": "tube fins", "parallelstage": "parallel boosters",
           "boosterset": "parallel boosters"}


SHAPES = {"conical": "conical", "ogive": "ogive", "ellipsoid": "elliptical", "power": "power_series",
          "parabolic": "parabolic", "haack": "haack"}
"""OpenRocket's nose-cone and transition shapes -> this project's (the same shape parameters)."""


FINISHES = {"rough": 500e-6, "unfinished": 150e-6, "normal": 60e-6, "smooth": 20e-6, "polished": 2e-6, "mirror": 0.0}
"""OpenRocket's surface finishes -> their roughness heights (m), as OpenRocket takes them."""


ELLIPSE_POINTS = 24


@dataclass
class _Part:
    """A component placed: its element, fore end x0 (m from the nose tip) and length."""
    element: object
    x0: float
    length: float


class _Importer:
    def __init__(self, path, root, configid=None):
        self.path, self.root, self.configid = path, root, configid
        self.components, self.notes, self.warnings = [], {}, []
        self.chutes = []
        self.motor_mounts = []

    def error(self, element, problem):
        return InputError(self.path, f"<{element.tag}> {element.findtext('name', '')!r}", problem)

    def num(self, element, tag, default=None, required=False):
        try:
            value = _float(element.findtext(tag))
        except ValueError as exc:
            raise self.error(element, f"<{tag}>: {exc}") from None
        if value is None:
            if required and default is None:
                raise self.error(element, f"<{tag}> is missing")
            return default
        return value

    def finish(self, element):
        name = element.findtext("finish", "normal").strip()
        if name not in FINISHES:
            raise self.error(element, f"unknown <finish> {name!r} (known: {', '.join(FINISHES)})")
        return FINISHES[name], f"<finish> {name}"

    def density(self, element, tag="material"):
        m = element.find(tag)
        if m is None or m.get("density") is None:
            return 0.0, ""
        return float(m.get("density")), f"{(m.text or '').strip()} {float(m.get('density')):g} {_UNITS[m.get('type', 'bulk')]}"

    def add(self, entry, notes):
        k = len(self.components)
        self.components.append(entry)
        for key, note in notes.items():
            self.notes[("components", k, key)] = note

    # The tree.
    def stage(self, stage, x):
        bodies = [c for c in stage.findall("subcomponents/*")]
        for comp in bodies:
            if comp.tag in REFUSED:
                raise self.error(comp, f"{REFUSED[comp.tag]} are not supported yet; remove them or describe the "
                                       "rocket by hand")
            if comp.tag not in SHELLS:
                raise self.error(comp, "an unexpected component directly in a stage")
        radii = self.radii(bodies)
        previous = None
        for comp, (fore, aft) in zip(bodies, radii):
            length = self.num(comp, "length", required=True)
            # A stage's shells follow each other: "after" the previous unless the file says otherwise.
            method, shift, _ = self.placement(comp, default="after")
            x0 = shift if method == "absolute" else x + shift
            part = _Part(comp, x0, length)
            first = len(self.components)
            previous = self.shell(part, fore, aft)
            self.children(comp, part, previous)
            self.assembly(comp, first)
            x = x0 + length
        return x

    def assembly(self, comp, first):
        """A component whose <overridemass> covers its parts too: components[first:] scaled to it."""
        mass = self.num(comp, "overridemass")
        if mass is not None and covers_parts(comp, "mass"):
            _scale_subtree(self.components, first, mass, self.notes,
                           f"<overridemass> {mass:g} kg of {comp.findtext('name', comp.tag)} and its parts")

    def radii(self, bodies):
        """(fore, aft) radius of each body, "auto" ones from the neighbours as OpenRocket takes them: a
        fore radius from the previous body's aft, an aft radius from the next body's fore."""
        tags = {"nosecone": (None, "aftradius"), "bodytube": ("radius", "radius"),
                "transition": ("foreradius", "aftradius")}
        given = [[0.0 if f is None else self.num(c, f), self.num(c, a)] for c in bodies for f, a in [tags[c.tag]]]
        for _ in range(len(bodies)):
            for k, (c, r) in enumerate(zip(bodies, given)):
                if c.tag == "bodytube" and (r[0] is None) != (r[1] is None):
                    r[0] = r[1] = r[0] if r[0] is not None else r[1]
                if r[0] is None and k > 0 and given[k - 1][1] is not None:
                    r[0] = given[k - 1][1]
                if r[1] is None and k + 1 < len(bodies) and given[k + 1][0] is not None:
                    r[1] = given[k + 1][0]
        for c, r in zip(bodies, given):
            if r[0] is None or r[1] is None:
                raise self.error(c, "an 'auto' radius with no neighbour to take it from")
        return given

    def shell(self, part, fore, aft):
        comp = part.element
        name = comp.findtext("name", comp.tag)
        density, material = self.density(comp)
        filled = comp.findtext("thickness", "").strip() == "filled"
        thickness = 0.0 if filled else self.num(comp, "thickness", 0.0)
        notes = {"name": f"<{comp.tag}>", "length": "<length>", "position": "placed after the previous body"}
        if comp.tag == "nosecone":
            entry = {"type": "nose_cone", "name": name, "radius": aft}
            notes["radius"] = "<aftradius>"
        elif comp.tag == "bodytube":
            entry = {"type": "body_tube", "name": name, "radius": aft}
            notes["radius"] = "<radius>" if _float(comp.findtext("radius")) is not None else "auto: the neighbour's"
        else:
            entry = {"type": "transition", "name": name, "fore_radius": fore, "aft_radius": aft}
            notes["fore_radius"], notes["aft_radius"] = "<foreradius>", "<aftradius>"
        if comp.find("motormount") is not None:
            self.motor_mounts.append((comp, part))
        if comp.tag != "bodytube":
            shape = comp.findtext("shape", "conical")
            if shape not in SHAPES:
                raise self.error(comp, f"shape {shape!r} is not supported (known: {', '.join(SHAPES)})")
            entry["shape"] = SHAPES[shape]
            notes["shape"] = f"<shape> {shape}"
            if comp.find("shapeparameter") is not None and shape != "conical":
                entry["parameter"] = self.num(comp, "shapeparameter")
                notes["parameter"] = "<shapeparameter>"
            if comp.findtext("isflipped") == "true":
                raise self.error(comp, "a flipped (tail) cone is not supported yet")
        entry["length"], entry["position"] = part.length, part.x0
        entry["roughness"], notes["roughness"] = self.finish(comp)
        surface = Shell("s", part.x0, part.length, fore, aft, entry.get("shape", "conical"))
        if filled:
            entry["mass"], notes["mass"] = density * surface.volume(), f"{material}, solid"
            entry["x_cm"] = round(surface.volume_centroid(), 6)
            notes["x_cm"] = "its volume's centroid"
        else:
            entry["mass"] = density * surface.wall_volume(thickness)
            notes["mass"] = f"{material}, wall {thickness * 1000:.2f} mm"
        # Shoulders are tubes inside the next body: a point mass at their centre.
        for end, sign in (("aft", 1), ("fore", -1)):
            s_len = self.num(comp, f"{end}shoulderlength", 0.0)
            if s_len > 0:
                s_r, s_t = self.num(comp, f"{end}shoulderradius", 0.0), self.num(comp, f"{end}shoulderthickness", 0.0)
                s_mass = density * math.pi * (s_r**2 - max(s_r - s_t, 0.0) ** 2) * s_len
                at = part.x0 + part.length + s_len / 2 if sign > 0 else part.x0 - s_len / 2
                self.add({"type": "mass", "name": f"{name} {end} shoulder", "mass": s_mass, "position": at},
                         {"mass": f"{material}: its {end} shoulder, a tube", "position": "the shoulder's middle"})
                if comp.findtext(f"{end}shouldercapped") == "true":
                    # A capped shoulder ends in a disc of its radius and wall thickness.
                    cap = part.x0 + part.length + s_len - s_t / 2 if sign > 0 else part.x0 - s_len + s_t / 2
                    self.add({"type": "mass", "name": f"{name} {end} shoulder cap",
                              "mass": density * math.pi * s_r**2 * s_t, "position": cap},
                             {"mass": f"{material}: the disc capping its {end} shoulder",
                              "position": "the shoulder's end"})
        self.apply_overrides(comp, entry, notes, part)
        self.add(entry, notes)
        return {"aft": aft, "inner": max(aft - thickness, 0.0) if not filled else 0.0}

    def children(self, parent, part, body, inner=None):
        inner_radius = body["inner"] if inner is None else inner
        kids = parent.findall("subcomponents/*")
        tube_radius = max((self.num(k, "outerradius", 0.0) for k in kids if k.tag == "innertube"), default=0.0)
        for comp in kids:
            if comp.tag in REFUSED:
                raise self.error(comp, f"{REFUSED[comp.tag]} are not supported yet; remove them or describe the "
                                       "rocket by hand")
            if comp.tag in FIN_SETS:
                self.fins(comp, part, body)
            elif comp.tag in POINT_PARTS:
                self.point_part(comp, part, body, inner_radius, tube_radius)
            else:
                raise self.error(comp, "this component type is not supported yet")

    def placement(self, comp, default=None):
        """(method, offset m, the tag read) of a part's axial placement, in either form OpenRocket has
        written: ``<axialoffset method=...>`` (22.02 on) or ``<position type=...>`` (15.03's format 1.6
        and older). A part with neither is an error, unless ``default`` names the method to take."""
        for tag, attribute in (("axialoffset", "method"), ("position", "type")):
            element = comp.find(tag)
            if element is not None:
                shift = _float(element.text)
                return element.get(attribute, "top"), (shift or 0.0), f"<{tag} {attribute}={element.get(attribute, 'top')!r}>"
        if default is None:
            raise self.error(comp, "its placement cannot be read: no <axialoffset> nor <position>")
        return default, 0.0, f"following the previous part ({default})"

    def place(self, comp, parent, length):
        method, shift, _ = self.placement(comp)
        if method == "absolute":
            return shift
        if method == "middle":
            return parent.x0 + (parent.length - length) / 2 + shift
        if method == "bottom":
            return parent.x0 + parent.length - length + shift
        if method == "after":
            return parent.x0 + parent.length + shift
        return parent.x0 + shift

    def fins(self, comp, parent, body):
        name = comp.findtext("name", comp.tag)
        count = int(self.num(comp, "fincount", required=True))
        thickness = self.num(comp, "thickness", 0.003)
        density, material = self.density(comp)
        notes = {"count": "<fincount>", "thickness": "<thickness>", "cant_deg": "<cant>", "body_radius": "the body's radius"}
        entry = {"type": "fins", "name": name, "count": count}
        if comp.tag == "trapezoidfinset":
            root, tip = self.num(comp, "rootchord", required=True), self.num(comp, "tipchord", required=True)
            span, sweep = self.num(comp, "height", required=True), self.num(comp, "sweeplength", 0.0)
            entry.update(root_chord=root, tip_chord=tip, span=span, sweep=sweep)
            notes.update(root_chord="<rootchord>", tip_chord="<tipchord>", span="<height>", sweep="<sweeplength>")
            area, length = (root + tip) / 2 * span, root
        else:
            if comp.tag == "ellipticalfinset":
                root, span = self.num(comp, "rootchord", required=True), self.num(comp, "height", required=True)
                xs = root * (1 - np.cos(np.linspace(0, math.pi, ELLIPSE_POINTS))) / 2
                points = [(float(x), float(span * math.sqrt(max(0.0, 1 - (2 * x / root - 1) ** 2)))) for x in xs]
                notes["points"] = f"<rootchord> x <height> half ellipse, {ELLIPSE_POINTS} points"
            else:
                points = [(float(p.get("x")), float(p.get("y"))) for p in comp.findall("finpoints/point")]
                notes["points"] = "<finpoints>"
            pts = np.array(points)
            length = float(pts[:, 0].max() - pts[:, 0].min())
            area = float(abs(np.trapezoid(pts[:, 1], pts[:, 0])))
            entry["points"] = [[round(x, 9), round(y, 9)] for x, y in points]
        x0 = self.place(comp, parent, length)
        entry.update(position=x0, thickness=thickness, cant_deg=self.num(comp, "cant", 0.0),
                     body_radius=body["aft"])
        notes["position"] = self.placement(comp)[2]
        tab = self.num(comp, "tabheight", 0.0) * self.num(comp, "tablength", 0.0)
        entry["mass"] = density * thickness * (area + tab) * count
        notes["mass"] = f"{material}, {count} x ({area * 1e4:.1f} cm^2 + tab {tab * 1e4:.1f} cm^2) x {thickness * 1000:.2f} mm"
        entry["cross_section"] = comp.findtext("crosssection", "square").strip()
        notes["cross_section"] = "<crosssection>"
        entry["roughness"], notes["roughness"] = self.finish(comp)
        self.apply_overrides(comp, entry, notes, _Part(comp, x0, length))
        self.add(entry, notes)

    def point_part(self, comp, parent, body, inner_radius, tube_radius):
        name = comp.findtext("name", comp.tag)
        tag = comp.tag
        density, material = self.density(comp)
        length = self.num(comp, "length", 0.0)
        how = ""
        shape = {}
        if tag in ("innertube", "tubecoupler", "launchlug", "engineblock"):
            outer = self.num(comp, "outerradius", inner_radius) if tag != "launchlug" else self.num(comp, "radius", 0.0)
            wall = self.num(comp, "thickness", 0.0)
            mass = density * math.pi * (outer**2 - max(outer - wall, 0.0) ** 2) * length
            how = f"{material}, tube {outer * 2000:.1f} mm x {wall * 1000:.2f} mm x {length * 1000:.0f} mm"
            mass *= int(self.num(comp, "instancecount", 1))
            if tag == "launchlug":
                shape = {"type": "launch_lug", "length": length, "radius": outer,
                         "inner_radius": max(outer - wall, 0.0), "count": int(self.num(comp, "instancecount", 1))}
            cluster = comp.findtext("clusterconfiguration", "single")
            if tag == "innertube" and cluster != "single":
                raise self.error(comp, f"a motor cluster ({cluster}) is not supported yet")
            if tag == "innertube" and comp.find("motormount") is not None:
                self.motor_mounts.append((comp, _Part(comp, self.place(comp, parent, length), length)))
        elif tag in ("centeringring", "bulkhead"):
            outer = self.num(comp, "outerradius", inner_radius)
            inside = 0.0 if tag == "bulkhead" else self.num(comp, "innerradius", tube_radius)
            mass = density * math.pi * (outer**2 - inside**2) * length * int(self.num(comp, "instancecount", 1))
            how = f"{material}, disc {outer * 2000:.1f}/{inside * 2000:.1f} mm x {length * 1000:.1f} mm"
        elif tag == "railbutton":
            od, id_ = self.num(comp, "outerdiameter", 0.0), self.num(comp, "innerdiameter", 0.0)
            height, base, flange = (self.num(comp, k, 0.0) for k in ("height", "baseheight", "flangeheight"))
            one = math.pi / 4 * (od**2 * (base + flange) + id_**2 * max(height - base - flange, 0.0))
            n = int(self.num(comp, "instancecount", 1))
            mass, how = density * one * n, f"{material}, {n} buttons"
            length = self.num(comp, "instanceseparation", 0.0) * (n - 1)
            shape = {"type": "rail_button", "diameter": od, "height": height, "inner_diameter": id_,
                     "inner_height": max(height - base - flange, 0.0), "count": n,
                     "separation": self.num(comp, "instanceseparation", 0.0)}
        elif tag == "masscomponent":
            mass, how = self.num(comp, "mass", 0.0), "<mass>"
            length = self.num(comp, "packedlength", 0.0)
        elif tag == "shockcord":
            mass = density * self.num(comp, "cordlength", 0.0)
            how = f"{material} x <cordlength> {self.num(comp, 'cordlength', 0.0):g} m"
            length = self.num(comp, "packedlength", 0.0)
        else:  # parachute, streamer
            length = self.num(comp, "packedlength", 0.0)
            mass, how = self.recovery(comp, density, material)
        x0 = self.place(comp, parent, length)
        placed = _Part(comp, x0, length)
        if shape:
            entry = {"type": shape.pop("type"), "name": name, "mass": mass, "position": x0, **shape}
            notes = {"mass": how, "position": "its fore end" if tag == "launchlug" else "the first button"}
            notes.update({k: "from its dimensions" for k in shape})
        else:
            entry = {"type": "mass", "name": name, "mass": mass, "position": x0 + length / 2}
            notes = {"mass": how, "position": "the middle of it"}
        self.apply_overrides(comp, entry, notes, placed)
        first = len(self.components)
        self.add(entry, notes)
        if tag in ("tubecoupler", "innertube"):
            self.children(comp, placed, body, inner=max(self.num(comp, "outerradius", inner_radius)
                                                         - self.num(comp, "thickness", 0.0), 0.0))
        self.assembly(comp, first)

    def recovery(self, comp, density, material):
        name = comp.findtext("name", comp.tag)
        if comp.tag == "parachute":
            d = self.num(comp, "diameter", required=True)
            area = math.pi * d * d / 4
            line = self.density(comp, "linematerial")[0] * self.num(comp, "linecount", 0.0) * self.num(comp, "linelength", 0.0)
            mass, how = density * area + line, f"{material} canopy + shroud lines"
        else:
            area = self.num(comp, "striplength", required=True) * self.num(comp, "stripwidth", required=True)
            mass, how = density * area, f"{material} strip"
        c_d = self.num(comp, "cd")
        if c_d is None:
            c_d = STREAMER_C_D
            self.warnings.append(f"{name}: C_D is computed by OpenRocket ('auto'); {c_d} assumed")
        # The chosen flight configuration's deployment, where it sets its own.
        settings = next((d for d in comp.findall("deploymentconfiguration") if d.get("configid") == self.configid), comp)
        event = settings.findtext("deployevent", "apogee")
        delay = self.num(settings, "deploydelay", 0.0)
        if event == "altitude":
            trigger = {"altitude": self.num(settings, "deployaltitude", required=True)}
        elif event in ("apogee", "ejection", "lowerstageseparation"):
            trigger = event  # the ejection charge's delay, the separation's time: resolved with the motor, the stages
        elif event == "never":
            return mass, how
        else:
            raise self.error(comp, f"deploy event {event!r} is not supported yet (apogee, altitude, ejection, "
                                   "lowerstageseparation)")
        self.chutes.append({"name": name, "c_d": c_d, "area": area, "deploy": trigger, "delay": delay, "event": event})
        return mass, how

    def apply_overrides(self, comp, entry, notes, part):
        if covers_parts(comp, "mass"):
            return  # it covers the parts as well: applied once they are in (assembly)
        mass = self.num(comp, "overridemass")
        if mass is not None:
            entry["mass"], notes["mass"] = mass, "<overridemass>"
        cg = self.num(comp, "overridecg")
        if cg is not None and entry["type"] in ("launch_lug", "rail_button"):
            self.warnings.append(f"{entry['name']}: its CG override is not used (the part's own centre is)")
        elif cg is not None and not covers_parts(comp, "cg"):
            key = "x_cm" if entry["type"] != "mass" else "position"
            entry[key], notes[key] = part.x0 + cg, "<overridecg> from its fore end"


def covers_parts(comp: ElementTree.Element, kind: str) -> bool:
    """Whether a component's ``kind`` ("mass", "cg") override covers its parts as well: OpenRocket
    from 22.02 writes <overridesubcomponentsmass> and <overridesubcomponentscg>, 15.03 one
    <overridesubcomponents> for both."""
    flag = comp.findtext(f"overridesubcomponents{kind}")
    return (flag if flag is not None else comp.findtext("overridesubcomponents")) == "true"


_UNITS = {"bulk": "kg/m^3", "surface": "kg/m^2", "line": "kg/m"}


def _scale_subtree(components, first, mass, notes, why):
    """Scale the masses of components[first:] so that they sum to ``mass`` (a stage or an assembly
    whose mass OpenRocket overrides: its CG stays where its parts put it)."""
    total = sum(c["mass"] for c in components[first:])
    if total <= 0:
        return
    for k in range(first, len(components)):
        components[k]["mass"] *= mass / total
        notes[("components", k, "mass")] = f"{notes.get(('components', k, 'mass'), '')}; scaled by {mass / total:.4f}: {why}"


def _buttons_on(entry, end, warnings):
    """Keep the rail buttons that are on the body (0 to ``end`` m): OpenRocket centres a group placed
    "middle" on its parent, so on a short interstage the first button can sit on the other stage.
    Returns a point mass for the buttons left out (their mass stays where it was), or None."""
    stations = entry["position"] + entry["separation"] * np.arange(entry["count"])
    on = (stations >= 0) & (stations <= end)
    if on.all():
        return None
    warnings.append(f"{entry['name']}: {int((~on).sum())} of its {len(stations)} buttons are not on this stage's "
                    f"body (0 to {end:g} m); their drag is left out, their mass kept")
    off_mass = entry["mass"] * (~on).sum() / len(stations)
    left_out = {"type": "mass", "name": f"{entry['name']} (off this stage)", "mass": off_mass,
                "position": round(float(stations[~on].mean()), 9)}
    if not on.any():
        entry.update(type="mass", position=left_out["position"])
        for key in ("diameter", "height", "inner_diameter", "inner_height", "count", "separation"):
            entry.pop(key)
        return None
    entry.update(position=round(float(stations[on][0]), 9), count=int(on.sum()), mass=entry["mass"] - off_mass)
    return left_out


def _put(notes, prefix, entries):
    for key, note in entries.items():
        notes[prefix + key] = note


def _ejection(chute, motor_el, warnings):
    """The deployment of a device opened by the motor's ejection charge: its delay after burnout."""
    try:
        delay = _float(motor_el.findtext("delay")) if motor_el is not None else None
    except ValueError:  # "none": a plugged motor
        delay = None
    if delay is None:
        warnings.append(f"{chute['name']}: opened by the motor's ejection charge, but the motor has no delay "
                        "(a plugged motor): imported as opening at apogee")
        return "apogee"
    return {"after_burnout": delay}


def _parachutes(chutes, notes):
    """Deployment order (apogee or ejection first, then altitudes from the highest): OpenRocket keeps every
    deployed device open, this project's next parachute replaces the previous one's C_D A, so each
    carries the sum of those open."""
    ordered = sorted(chutes, key=lambda c: (1, -c["deploy"]["altitude"]) if isinstance(c["deploy"], dict)
                     and "altitude" in c["deploy"] else (0, 0.0))
    out, open_cda, names = [], 0.0, []
    for c in ordered:
        open_cda += c["c_d"] * c["area"]
        names.append(f"{c['name']} ({c['c_d']:g} x {c['area']:.4f} m^2)")
        if out and out[-1]["deploy"] == c["deploy"] and out[-1]["delay"] == c["delay"]:
            out[-1]["area"] = round(open_cda, 6)
            out[-1]["name"] += " + " + c["name"]
        else:
            out.append({"name": c["name"], "c_d": 1.0, "area": round(open_cda, 6), "deploy": c["deploy"],
                        "delay": c["delay"]})
        notes[("recovery", "parachutes", len(out) - 1, "area")] = "C_D A open: " + " + ".join(names)
    return out
