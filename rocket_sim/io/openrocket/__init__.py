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

from pathlib import Path

from rocket_sim.core.rocket import FlightConfig
from rocket_sim.io.errors import InputError
from rocket_sim.io.openrocket.document import Imported, StoredSimulation, read_ork, simulations
from rocket_sim.io.openrocket.flights import _choose, _configuration, _flown_in, _stage, _two_stage, drag_curves
from rocket_sim.io.openrocket.weather import _launch, atmosphere, weather_profile
from rocket_sim.io.openrocket.writer import to_yaml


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
            taken = []
            data["launch"] = _launch(chosen, notes, taken)
            _flown_in(chosen, imported, taken)
            if taken:
                imported.warnings.append(f"simulation {chosen.name!r} leaves out {', '.join(dict.fromkeys(taken))}: "
                                         "OpenRocket's defaults taken")
        except ValueError as exc:
            raise InputError(path, f"simulation {chosen.name!r} <conditions>", f"not a number ({exc})") from None
    return imported


def load_ork(path: str | Path, motor_file: str | Path | None = None, simulation: str | None = None,
             drag: str = "estimate") -> tuple[FlightConfig, Imported]:
    """(FlightConfig, Imported) of an OpenRocket design, through the same validation as a YAML file."""
    from rocket_sim.io.config import rocket_from_data
    imported = import_ork(path, motor_file, simulation, drag)
    return rocket_from_data(imported.data, Path(path), Path(path).resolve().parent), imported


__all__ = ["Imported", "StoredSimulation", "atmosphere", "drag_curves", "import_ork", "load_ork", "read_ork",
           "simulations", "to_yaml", "weather_profile"]
