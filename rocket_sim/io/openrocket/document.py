"""The .ork file read: its XML (zipped or not, bounded), the stored simulations' summaries, conditions and
series, and the Imported result the other modules fill.
"""
from __future__ import annotations

import io
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from rocket_sim.io.errors import InputError, check_input_file

MAX_ORK_XML_BYTES = 100 * 1024 * 1024
"""The largest rocket.ork a design may unpack to (real ones with many simulations: a few MB)."""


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
        if raw.startswith(b"PK\x03\x04") and not zipfile.is_zipfile(io.BytesIO(raw)):
            raise InputError(path, "", "the zip is damaged (cut short, or its directory lost): not readable")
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
