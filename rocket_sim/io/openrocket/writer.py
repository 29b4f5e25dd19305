"""The imported description written as commented YAML, each value with where it came from."""
from __future__ import annotations

from pathlib import Path

import yaml

from rocket_sim.io.openrocket.document import Imported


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
