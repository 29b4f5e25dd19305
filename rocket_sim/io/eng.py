"""RASP .eng motor files: a header line 'name diameter_mm length_mm delays propellant_kg total_kg
maker' followed by 'time thrust' lines; ';' starts a comment."""
from pathlib import Path

from rocket_sim.core.motor import Motor
from rocket_sim.io.errors import InputError, read_input


def load_eng(path):
    """Read a RASP file into a Motor (lengths in m, masses in kg)."""
    path = Path(path)
    text = read_input(path, "motor file", errors="replace")
    header, times, thrusts = None, [], []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        fields = line.split()
        if header is None:
            if len(fields) < 7:
                raise InputError(path, f"line {number}", "the header needs 7 fields: name diameter(mm) "
                                 f"length(mm) delays propellant(kg) total(kg) manufacturer; found {len(fields)}")
            try:
                header = (fields[0], float(fields[1]) / 1000, float(fields[2]) / 1000, float(fields[4]),
                          float(fields[5]))
            except ValueError:
                raise InputError(path, f"line {number}", f"header field is not a number in '{line}'") from None
            continue
        try:
            t, f = (float(v) for v in fields)
        except ValueError:
            raise InputError(path, f"line {number}", f"expected 'time thrust', got '{line}'") from None
        times.append(t)
        thrusts.append(f)
    if header is None:
        raise InputError(path, "", "no RASP header line found")
    if len(times) < 2:
        raise InputError(path, "", f"needs at least two thrust points, found {len(times)}")
    name, diameter, length, propellant, total = header
    try:
        return Motor(name, times, thrusts, propellant, total, length, diameter)
    except ValueError as exc:
        raise InputError(path, "", str(exc)) from None
