"""A Monte Carlo run's flights as a CSV file (flights.csv): one row per flight, the columns of
rocket_sim.stochastic.montecarlo.fields. CsvSink is the runner's sink for it: rows are written as
chunks arrive to a partial file of the run's own (.flights.csv.PID.part), renamed to flights.csv
only when the run is complete, and removed (with the directory, if the run made it) when it is not."""
from __future__ import annotations

import csv
import os
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np


class CsvSink:
    """Streams a run to ``out_dir``/flights.csv (``path`` once committed)."""

    def __init__(self, out_dir):
        self.out_dir = Path(out_dir)
        self.path = self.out_dir / "flights.csv"
        # The run's own partial file: a run that died (SIGKILL) leaves its name to no one else.
        self._part = self.path.with_name(f".{self.path.name}.{os.getpid()}.part")
        self._fh = self._writer = None
        self._made = False

    def begin(self, columns: Sequence[str]) -> None:
        self._made = not self.out_dir.exists()
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.columns = tuple(columns)
        self._fh = open(self._part, "w", newline="")
        self._writer = csv.writer(self._fh)
        self._writer.writerow(self.columns)

    def write(self, block: Mapping[str, np.ndarray]) -> None:
        self._writer.writerows(zip(*[[f"{v:.10g}" for v in block[name]] for name in self.columns]))

    def commit(self) -> None:
        self._fh.close()
        self._part.replace(self.path)

    def abort(self) -> None:
        if self._fh is not None:
            self._fh.close()
        self._part.unlink(missing_ok=True)
        if self._made and self.out_dir.exists() and not any(self.out_dir.iterdir()):
            self.out_dir.rmdir()

    def rows(self, columns: Sequence[str], status: str = "status", landed_only: bool = True) -> Iterator[np.ndarray]:
        return iter_landings(self.path, columns=columns, landed_only=landed_only, status=status)


def iter_landings(path: str | Path, chunk: int = 20000, columns: Sequence[str] = ("landing_east_m", "landing_north_m"),
                  landed_only: bool = True, status: str = "status") -> Iterator[np.ndarray]:
    """(k, len(columns)) arrays of the landed flights of a flights.csv (those whose ``status`` column
    is 0, unless ``landed_only`` is False), ``chunk`` rows at a time."""
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        cols = [header.index(c) for c in columns]
        status_col = header.index(status)
        block = []
        for row in reader:
            if landed_only and float(row[status_col]) != 0:
                continue
            block.append([float(row[c]) for c in cols])
            if len(block) >= chunk:
                yield np.array(block)
                block = []
        if block:
            yield np.array(block)


__all__ = ["CsvSink", "iter_landings"]
