"""OpenRocket designs (.ork) as this project's components-form rocket description.

An .ork file is a zip holding ``rocket.ork`` (or that XML itself): the component tree, each component
with its material (OpenRocket's own densities) and mass or CG overrides, and stored simulations whose
``<flightdata>`` holds OpenRocket's summary and whose ``<databranch>`` holds its time series.

The import turns the tree into ``components`` (nose cone, body tubes and transitions as shells with
their wall mass and finish; fin sets with their cross-section; launch lugs and rail buttons; every inner
part, recovery device and mass component as a point mass at its centre), ``recovery`` (parachutes and
streamers) and ``launch`` (from the chosen simulation's conditions), and says for every value where it
came from. OpenRocket stores only a motor's designation: the thrust curve comes from a RASP file given,
or is rebuilt from the chosen simulation's Thrust and Motor mass series. Components this project cannot
model yet (pods, tube fins, parallel boosters, clusters) are refused with one line naming the component.
"""
from __future__ import annotations

import io
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import yaml

from rocket_sim.aero.components import Shell
from rocket_sim.aero.descent import STREAMER_C_D
from rocket_sim.core.atmosphere import ISA_LAYERS, Atmosphere, Profile, launch_day_isa
from rocket_sim.core.rocket import FlightConfig
from rocket_sim.io.errors import InputError, check_input_file

MAX_ORK_XML_BYTES = 100 * 1024 * 1024
"""The largest rocket.ork a design may unpack to (real ones with many simulations: a few MB)."""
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
class StoredSimulation:
    """One of the design's stored simulations: OpenRocket's summary (``flightdata`` attributes, SI),
    its conditions, the first data branch's series (name -> (n,) array) and events (type, time)."""
    name: str
    configid: str
    summary: dict
    conditions: dict
    series: dict
    events: list
    branches: list = field(default_factory=list)
    """Every data branch: (name, series) (a two-stage flight's booster after separation)."""


@dataclass
class Imported:
    """A design as this project's description: ``data`` (what load_rocket reads), ``notes`` (key path
    tuple -> where the value came from), ``warnings``, the chosen simulation and the wind it flew in."""
    source: str
    data: dict
    notes: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    simulation: StoredSimulation = None
    wind: tuple = None
    """(speed m/s, direction deg it blows from), the chosen simulation's average wind."""
    launch_air: tuple = None
    """(temperature K, pressure Pa) at the site of a simulation in OpenRocket's extended ISA, else None."""


def read_ork(path: str | Path) -> ElementTree.Element:
    """The root element of an .ork file (a zip holding rocket.ork, or the XML itself)."""
    path = check_input_file(path, "OpenRocket design")
    try:
        raw = path.read_bytes()
        if zipfile.is_zipfile(io.BytesIO(raw)):
            with zipfile.ZipFile(io.BytesIO(raw)) as z:
                names = [n for n in z.namelist() if n.endswith(".ork")]
                if not names:
                    raise InputError(path, "", "the zip holds no rocket.ork: not an OpenRocket design")
                info = z.getinfo(names[0])
                if info.file_size > MAX_ORK_XML_BYTES:
                    raise InputError(path, names[0], f"unpacks to {info.file_size:,} bytes, more than "
                                                     f"{MAX_ORK_XML_BYTES:,}")
                raw = z.read(names[0])
        root = ElementTree.fromstring(raw)
    except (zipfile.BadZipFile, OSError) as exc:
        raise InputError(path, "", f"cannot read the OpenRocket design ({exc})") from None
    except ElementTree.ParseError as exc:
        raise InputError(path, f"line {exc.position[0]}", f"not OpenRocket XML ({exc})") from None
    if root.tag != "openrocket" or root.find("rocket") is None:
        raise InputError(path, "", "not an OpenRocket design (no <openrocket><rocket>)")
    return root


def _float(text):
    """A number of OpenRocket's XML, or None for none and for "auto" (a radius OpenRocket takes from the
    neighbouring component; the number it may write after "auto" is the last one typed, not that)."""
    if text is None:
        return None
    parts = text.split()
    if not parts or parts[0] == "auto":
        return None
    value = float(parts[0])
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not a finite number")
    return value


def simulations(root: ElementTree.Element, path: str | Path = "<design>") -> list[StoredSimulation]:
    """The stored simulations that hold data; InputError naming ``path`` for one that holds a value that
    is not a number."""
    try:
        return _simulations(root)
    except ValueError as exc:  # a datapoint, an event's time or a summary figure
        raise InputError(path, "<simulations>", f"a stored simulation holds a value that is not a number ({exc})") \
            from None


def _simulations(root):
    out = []
    for sim in root.findall("simulations/simulation"):
        data = sim.find("flightdata")
        if data is None:
            continue
        summary = {k: _float(v) for k, v in data.attrib.items()}
        conditions = {c.tag: (c.text or "").strip() for c in sim.find("conditions") or []}
        atmosphere = sim.find("conditions/atmosphere")
        conditions["atmosphere"] = atmosphere.get("model", "isa") if atmosphere is not None else "isa"
        for tag in ("basetemperature", "basepressure"):
            conditions[tag] = (atmosphere.findtext(tag) or "").strip() if atmosphere is not None else ""
        branches = []
        for branch in data.findall("databranch"):
            names = branch.get("types", "").split(",")
            rows = [[float(v) for v in p.text.split(",")] for p in branch.findall("datapoint")]
            values = np.array(rows) if rows else np.zeros((0, len(names)))
            branches.append((branch.get("name", ""), {n: values[:, k] for k, n in enumerate(names) if k < values.shape[1]}))
        first = data.find("databranch")
        events = [(e.get("type"), float(e.get("time"))) for e in first.findall("event")] if first is not None else []
        out.append(StoredSimulation(sim.findtext("name", ""), conditions.get("configid", ""), summary, conditions,
                                    branches[0][1] if branches else {}, events, branches))
    return out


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
            offset = comp.find("axialoffset")
            method = offset.get("method", "after") if offset is not None else "after"
            shift = _float(offset.text) if offset is not None else 0.0
            x0 = shift if method == "absolute" else x + (shift or 0.0)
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
        if mass is not None and comp.findtext("overridesubcomponentsmass") == "true":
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

    def place(self, comp, parent, length):
        offset = comp.find("axialoffset")
        method = offset.get("method", "top") if offset is not None else "top"
        shift = _float(offset.text) if offset is not None else 0.0
        shift = shift or 0.0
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
        notes["position"] = f"<axialoffset method={comp.find('axialoffset').get('method', 'top')!r}>"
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
        elif event in ("apogee", "ejection"):
            trigger = event  # the ejection charge's delay is the chosen motor's: resolved with it
        elif event == "never":
            return mass, how
        else:
            raise self.error(comp, f"deploy event {event!r} is not supported yet (apogee, altitude, ejection)")
        self.chutes.append({"name": name, "c_d": c_d, "area": area, "deploy": trigger, "delay": delay, "event": event})
        return mass, how

    def apply_overrides(self, comp, entry, notes, part):
        if comp.findtext("overridesubcomponentsmass") == "true":
            return  # it covers the parts as well: applied once they are in (assembly)
        mass = self.num(comp, "overridemass")
        if mass is not None:
            entry["mass"], notes["mass"] = mass, "<overridemass>"
        cg = self.num(comp, "overridecg")
        if cg is not None and entry["type"] in ("launch_lug", "rail_button"):
            self.warnings.append(f"{entry['name']}: its CG override is not used (the part's own centre is)")
        elif cg is not None and comp.findtext("overridesubcomponentscg") != "true":
            key = "x_cm" if entry["type"] != "mass" else "position"
            entry[key], notes[key] = part.x0 + cg, "<overridecg> from its fore end"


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
    if mass is not None and stage.findtext("overridesubcomponentsmass") == "true":
        _scale_subtree(imp.components, 0, mass, imp.notes, f"the stage's <overridemass> {mass:g} kg")
    for c in imp.components:
        c["mass"] = round(c["mass"], 9)
    return imp, end


def _motor(path, imp, chosen, motor_file, shift=0.0, window=(0.0, math.inf), mass_after=0.0):
    """(motor entry, notes, the motor element) of a stage's motor mount, its position from ``shift``."""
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
    if chosen is None or not {"Time", "Thrust", "Motor mass"} <= set(chosen.series):
        raise InputError(path, "motor", f"OpenRocket stores only the motor's designation ({designation}) and "
                                        "no simulation holds its Thrust and Motor mass: give --motor FILE.eng")
    entry = _motor_from_series(chosen.series, motor_el, *window, mass_after=mass_after)
    if entry is None:
        raise InputError(path, "motor", f"the simulation {chosen.name!r} records no thrust: give --motor FILE.eng")
    entry["position"] = position
    notes[("thrust",)] = f"{designation}: rebuilt from simulation {chosen.name!r}'s Thrust series (its time steps)"
    notes[("propellant_mass",)] = "its Motor mass series over the burn"
    imp.warnings.append(f"motor {designation}: thrust curve rebuilt from the stored simulation {chosen.name!r}")
    return entry, notes, motor_el


def _drag(path, chosen, drag, window=(0.0, math.inf), series=None):
    if drag != "openrocket":
        return {"estimate": True}, {("estimate",): "this project's drag estimate from the components"}
    on, off = drag_curves(chosen, start=window[0], stop=window[1], series=series) if chosen else (None, None)
    if on is None and off is None:
        raise InputError(path, "--drag", "no stored simulation holds OpenRocket's Axial drag coefficient")
    return ({"c_d": on or off, "c_d_power_off": off or on},
            {("c_d",): f"OpenRocket's Axial drag coefficient in {chosen.name!r}, powered (Mach bins of 0.01)",
             ("c_d_power_off",): "the same, coasting"})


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


def _configuration(imp, path, chosen, motor_file, drag, shift=0.0, window=(0.0, math.inf), mass_after=0.0,
                   series=None, prefix=()):
    """One configuration of the description (components, motor, drag, recovery) and its notes."""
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
    motor, motor_notes, motor_el = _motor(path, imp, chosen, motor_file, shift, window, mass_after)
    _put(notes, prefix + ("motor",), motor_notes)
    drag_entry, drag_notes = _drag(path, chosen, drag, window, series)
    _put(notes, prefix + ("drag",), drag_notes)
    recovery_notes = {}
    chutes = [{**c, "deploy": _ejection(c, motor_el, imp.warnings)} if c["deploy"] == "ejection" else c
              for c in imp.chutes]
    data = {"components": components, "motor": motor, "drag": drag_entry,
            "recovery": {"parachutes": _parachutes(chutes, recovery_notes)}}
    _put(notes, prefix, recovery_notes)
    return data, notes, motor_el


def import_ork(path: str | Path, motor_file: str | Path | None = None, simulation: str | None = None,
               drag: str = "estimate") -> Imported:
    """An OpenRocket design as an Imported description. ``motor_file``: a RASP .eng file for the
    motor (single-stage designs); else each motor is rebuilt from the chosen simulation
    (``simulation``: its name; default the first that holds data). ``drag``: "estimate" (this
    project's, from the components) or "openrocket" (the chosen simulation's axial drag coefficient
    over Mach). Two stages become this project's stages: the complete stack, the upper stage and the
    booster, separated and ignited when the simulation did."""
    path = Path(path)
    root = read_ork(path)
    rocket = root.find("rocket")
    stages = rocket.findall("subcomponents/stage")
    if not 1 <= len(stages) <= 2:
        raise InputError(path, "<stage>", f"{len(stages)} stages: designs of one or two stages are imported")
    chosen = _choose(path, simulations(root, path), simulation)
    name = rocket.findtext("name", path.stem)
    if len(stages) == 1:
        imp, _ = _stage(path, root, stages[0], 0.0, chosen.configid if chosen else None)
        described, notes, _ = _configuration(imp, path, chosen, motor_file, drag)
        data, warnings = {"name": name, **described}, imp.warnings
    else:
        data, notes, warnings = _two_stage(path, root, stages, chosen, motor_file, drag, name)
    notes[("name",)] = "<rocket><name>"
    imported = Imported(str(path), data, notes, list(dict.fromkeys(warnings)), chosen)
    data["launch"] = {}
    if chosen:
        try:
            data["launch"] = _launch(chosen, notes)
            _flown_in(chosen, imported)
        except ValueError as exc:
            raise InputError(path, f"simulation {chosen.name!r} <conditions>", f"not a number ({exc})") from None
    return imported


def _flown_in(sim, imported):
    """The weather ``sim`` flew in, onto ``imported``: its average wind, its launch temperature and
    pressure, and warnings for what of it is not modelled."""
    c = sim.conditions
    speed = _float(c.get("windaverage")) or 0.0
    imported.wind = (speed, math.degrees(_float(c.get("winddirection")) or 0.0))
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
    if "stageseparation" not in events or len(ignitions) < 2:
        raise InputError(path, f"simulation {chosen.name!r}", "records no stage separation and second ignition")
    t_sep, t_ign = events["stageseparation"], ignitions[1]
    after = chosen.series["Motor mass"][np.searchsorted(chosen.series["Time"], t_sep, side="right")]
    upper, upper_notes, upper_motor = _configuration(upper_imp, path, chosen, None, drag, window=(t_ign, math.inf),
                                                     prefix=("stages", "upper"))
    booster, booster_notes, booster_motor = _configuration(booster_imp, path, chosen, None, drag, shift=x_sep,
                                                           window=(0.0, t_sep), mass_after=float(after),
                                                           series=chosen.branches[1][1], prefix=("stages", "booster"))
    notes = {**upper_notes, **booster_notes}
    # The stack: both stages' components, the booster's motor, the upper motor as a mass aboard.
    stack = [dict(c) for c in upper_imp.components + booster_imp.components]
    um = upper["motor"]
    stack.append({"type": "mass", "name": f"upper stage motor {um['name']}", "mass": um["total_mass"],
                  "position": round(um["position"] + um["length"] / 2, 6)})
    for k, _ in enumerate(upper_imp.components):
        for key in ("mass", "position", "length"):
            if ("stages", "upper", "components", k, key) in notes:
                notes[("components", k, key)] = notes[("stages", "upper", "components", k, key)]
    notes[("components", len(stack) - 1, "mass")] = "the upper stage's motor, loaded, until it ignites"
    stack_motor, motor_notes, _ = _motor(path, booster_imp, chosen, None, window=(0.0, t_sep), mass_after=float(after))
    _put(notes, ("motor",), motor_notes)
    stack_drag, drag_notes = _drag(path, chosen, drag, (0.0, t_sep))
    _put(notes, ("drag",), drag_notes)
    upper["name"], booster["name"] = stages[0].findtext("name", "upper"), stages[1].findtext("name", "booster")
    data = {"name": name, "components": stack, "motor": stack_motor, "drag": stack_drag,
            "stages": {"separation_time": round(t_sep, 6), "upper_ignition_delay": round(max(t_ign - t_sep, 0.0), 6),
                       "upper": upper, "booster": booster}}
    notes[("stages", "separation_time")] = f"simulation {chosen.name!r}: its stageseparation event"
    notes[("stages", "upper_ignition_delay")] = "its second ignition event, after the separation"
    booster_imp.warnings.append(f"booster: flown from the separation with its own components, the positions "
                                f"from its fore end ({x_sep:g} m from the nose tip)")
    return data, notes, upper_imp.warnings + booster_imp.warnings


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


def _launch(sim, notes):
    c = sim.conditions
    rod = _float(c.get("launchrodlength")) or 0.0
    angle = _float(c.get("launchrodangle")) or 0.0
    direction = _float(c.get("launchroddirection")) or 0.0
    if c.get("launchintowind") == "true" and angle > 0:
        direction = math.degrees(_float(c.get("winddirection")) or 0.0)
    tower = {"length": rod, "elevation_deg": round(90.0 - angle, 6), "azimuth_deg": round(direction % 360, 6)}
    site = {"latitude": _float(c.get("launchlatitude")) or 0.0, "longitude": _float(c.get("launchlongitude")) or 0.0,
            "altitude": _float(c.get("launchaltitude")) or 0.0}
    for key, tag in (("length", "launchrodlength"), ("elevation_deg", "90 - launchrodangle"),
                     ("azimuth_deg", "launchroddirection")):
        notes[("launch", "tower", key)] = f"simulation {sim.name!r}: <{tag}>"
    for key in site:
        notes[("launch", "site", key)] = f"simulation {sim.name!r}: <launch{key}>"
    return {"tower": tower, "site": site}


def to_yaml(imported: Imported) -> str:
    """The description as YAML, each value with a comment saying where it came from."""
    lines = [f"# Imported from the OpenRocket design {Path(imported.source).name} by rocket-sim import.",
             "# Each value's comment says where it came from; masses come from OpenRocket's materials."]
    if imported.simulation:
        lines.append(f"# Launch conditions and (unless --motor) the motor from its simulation {imported.simulation.name!r}.")
    lines += [f"# warning: {w}" for w in imported.warnings]
    _emit(imported.data, (), 0, lines, imported.notes)
    return "\n".join(lines) + "\n"


def _scalar(value):
    if isinstance(value, float):
        value = round(value, 9)  # 0.33301000000000003 is 0.33301
    return yaml.safe_dump(value, default_flow_style=True, width=10_000).strip().removesuffix("...").strip()


def _emit(value, key_path, indent, lines, notes, prefix=""):
    pad = " " * indent
    if isinstance(value, dict):
        first = True
        for key, item in value.items():
            lead = prefix if first else " " * len(prefix)
            first = False
            here = key_path + (key,)
            if isinstance(item, dict) or (isinstance(item, list) and item and isinstance(item[0], dict)):
                lines.append(f"{pad}{lead}{key}:")
                _emit(item, here, indent + len(prefix) + 2, lines, notes)
            else:
                note = notes.get(here)
                text = f"{pad}{lead}{key}: {_scalar(item)}"
                lines.append(f"{text}  # {note}" if note else text)
    else:
        for k, item in enumerate(value):
            _emit(item, key_path + (k,), indent, lines, notes, prefix="- ")


def load_ork(path: str | Path, motor_file: str | Path | None = None, simulation: str | None = None,
             drag: str = "estimate") -> tuple[FlightConfig, Imported]:
    """(FlightConfig, Imported) of an OpenRocket design, through the same validation as a YAML file."""
    from rocket_sim.io.config import rocket_from_data
    imported = import_ork(path, motor_file, simulation, drag)
    return rocket_from_data(imported.data, Path(path), Path(path).resolve().parent), imported


__all__ = ["Imported", "StoredSimulation", "atmosphere", "drag_curves", "import_ork", "load_ork", "read_ork",
           "simulations", "to_yaml", "weather_profile"]
