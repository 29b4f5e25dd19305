"""CDR bytes of many messages of one type at once, for telemetry streams fast enough for 50x real time.

A telemetry stream's messages differ only in fixed-size numeric fields (the frame ids and every other
string are the same in all of them), so every message has the template's length and each numeric
field sits at one byte offset. The offsets are not computed from a layout written here: they are found
by asking rclpy's own serializer where a probe value lands, and the encoder refuses a field whose
probe does not land exactly once. Serialising 17,000 samples of seven topics then costs tens of
milliseconds instead of two seconds of message construction.
"""
from __future__ import annotations

from collections.abc import Mapping
from functools import reduce

import numpy as np
from rclpy.serialization import serialize_message

KINDS = {float: ("<f8", 8), int: ("<u4", 4)}


def _set(msg, path, value):
    *parents, leaf = path.split(".")
    owner = reduce(getattr, parents, msg)
    if "[" in leaf:
        name, index = leaf[:-1].split("[")
        array = getattr(owner, name)
        array[int(index)] = value
        setattr(owner, name, array)
    else:
        setattr(owner, leaf, value)


def _get(msg, path):
    *parents, leaf = path.split(".")
    owner = reduce(getattr, parents, msg)
    if "[" in leaf:
        name, index = leaf[:-1].split("[")
        return getattr(owner, name)[int(index)]
    return getattr(owner, leaf)


class Encoder:
    """Serialise messages equal to ``template`` except in ``fields`` (dotted paths such as
    ``pose.position.x`` or ``orientation_covariance[0]``; float64 or uint32/int32 fields)."""

    def __init__(self, template, fields):
        self.template = np.frombuffer(serialize_message(template), dtype=np.uint8)
        self.fields = []
        for path in fields:
            original = _get(template, path)
            kind = float if isinstance(original, float) else int
            dtype, size = KINDS[kind]
            probe = 1.2345678901234567e-299 if kind is float else 0x5A3C_96E1
            _set(template, path, probe)
            probed = serialize_message(template)
            _set(template, path, original)
            pattern = np.array([probe], dtype=dtype).tobytes()
            at = probed.find(pattern)
            if len(probed) != self.template.size or at < 0 or probed.find(pattern, at + 1) >= 0:
                raise ValueError(f"{type(template).__name__}.{path}: not a fixed-size numeric field of this message")
            self.fields.append((path, at, dtype, size))

    def encode(self, columns: Mapping[str, np.ndarray]) -> list[bytes]:
        """[bytes] of n messages; ``columns`` maps every field path to an array of n values."""
        n = len(next(iter(columns.values())))
        buffer = np.tile(self.template, (n, 1))
        for path, at, dtype, size in self.fields:
            values = np.asarray(columns[path])
            if dtype == "<u4" and values.size and (values.min() < 0 or values.max() >= 2**32):
                raise ValueError(f"{path}: integer values outside 0..2^32-1")
            values = np.ascontiguousarray(values.astype(dtype))
            buffer[:, at:at + size] = values.view(np.uint8).reshape(n, size)
        return [row.tobytes() for row in buffer]
