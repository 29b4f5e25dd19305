"""Where a Monte Carlo run's flights go. The runner (rocket_sim.stochastic.montecarlo) writes each
chunk of flights through the sink it is given, as columns (name -> (k,) array), and reads the landings
back through it for its second pass. A sink:

- ``begin(columns)``: the run's columns, before any flight;
- ``write(block)``: one chunk, a dict over those columns;
- ``rows(columns, status="status", landed_only=True)``: the written flights again, as (k, len(columns))
  arrays, only those whose ``status`` column is 0 unless ``landed_only`` is False;
- ``commit()``: the run is complete; ``abort()``: it is not, and nothing of it may look complete.

MemorySink keeps the flights in memory (the Python API, the ROS node); rocket_sim.io.flights.CsvSink
streams them to a flights.csv file.
"""
from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from typing import Protocol

import numpy as np


class Sink(Protocol):
    """What the runner writes a run's flights through (the calls as the module says)."""

    def begin(self, columns: Sequence[str]) -> None: ...

    def write(self, block: Mapping[str, np.ndarray]) -> None: ...

    def rows(self, columns: Sequence[str], status: str = "status", landed_only: bool = True) -> Iterator[np.ndarray]: ...

    def commit(self) -> None: ...

    def abort(self) -> None: ...


class MemorySink:
    """The flights of a run in memory: ``arrays()`` gives them as name -> (n,) array."""

    def __init__(self):
        self.columns, self._blocks, self.complete = (), [], False

    def begin(self, columns: Sequence[str]) -> None:
        self.columns, self._blocks, self.complete = tuple(columns), [], False

    def write(self, block: Mapping[str, np.ndarray]) -> None:
        self._blocks.append({name: np.asarray(block[name], dtype=float) for name in self.columns})

    def commit(self) -> None:
        self.complete = True

    def abort(self) -> None:
        self._blocks, self.complete = [], False

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: np.concatenate([b[name] for b in self._blocks]) if self._blocks else np.zeros(0)
                for name in self.columns}

    def rows(self, columns: Sequence[str], status: str = "status", landed_only: bool = True) -> Iterator[np.ndarray]:
        table = self.arrays()
        keep = table[status] == 0 if landed_only else np.ones(len(table[status]), dtype=bool)
        if keep.any():
            yield np.column_stack([table[c][keep] for c in columns])


__all__ = ["MemorySink"]
