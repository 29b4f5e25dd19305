"""Interpolation tables of the parameter database (the paper's Table 3).

Tables are validated once when built. The description objects evaluate them in Python (describe,
the static margin); the compiled dynamics read them packed into flat arrays (Packer, table_value,
column_value), with the same interpolation and clamping.
"""
from __future__ import annotations

from bisect import bisect_right

import numpy as np
from numba import njit
from numpy.typing import ArrayLike


class TableError(ValueError):
    """A table whose axes or values cannot be interpolated; the message names the axis."""


def check_axis(name: str, axis: ArrayLike) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    if axis.ndim != 1 or axis.size == 0:
        raise TableError(f"axis '{name}' must be a non-empty list of numbers")
    if not np.all(np.isfinite(axis)):
        raise TableError(f"axis '{name}' contains NaN or infinite values")
    if axis.size > 1 and not np.all(np.diff(axis) > 0):
        raise TableError(f"axis '{name}' must be strictly increasing")
    return axis


def _bracket(axis, x):
    """Index i and weight w with value = (1 - w) v[i] + w v[i + 1], clamped at the edges."""
    n = len(axis)
    if n == 1 or x <= axis[0]:
        return 0, 0.0
    if x >= axis[-1]:
        return n - 2, 1.0
    i = bisect_right(axis, x) - 1
    return i, (x - axis[i]) / (axis[i + 1] - axis[i])


def bracket_many(grid: np.ndarray, x: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Segment indices i and weights w in [0, 1] of the points x on an increasing grid (clamped)."""
    i = np.searchsorted(grid, x, side="right") - 1
    np.minimum(np.maximum(i, 0, out=i), grid.size - 2, out=i)
    w = (x - grid[i]) / (grid[i + 1] - grid[i])
    return i, np.minimum(np.maximum(w, 0.0, out=w), 1.0, out=w)


class Table:
    """Multilinear interpolation over named axes, clamped at the table edges.

    Parameters
    ----------
    axes : dict of str -> sequence of float
        Axis name to strictly increasing grid; the order of the dict is the order of the
        dimensions of ``values``. An empty dict makes a constant.
    values : array_like, shape (len(axis_1), ..., len(axis_k))
    """

    def __init__(self, axes, values):
        self.axis_names = tuple(axes)
        grids = [check_axis(name, axis) for name, axis in axes.items()]
        values = np.asarray(values, dtype=float)
        shape = tuple(g.size for g in grids)
        if values.shape != shape:
            raise TableError(f"values have shape {values.shape}, the axes {self.axis_names} need {shape}")
        if not np.all(np.isfinite(values)):
            raise TableError("values contain NaN or infinite entries")
        self.grids = [g.tolist() for g in grids]
        self._np_grids = grids
        self.values = values
        self._flat = values.ravel().tolist()
        self._strides = [int(np.prod(shape[k + 1:])) for k in range(len(shape))]

    @classmethod
    def constant(cls, value: float) -> Table:
        return cls({}, float(value))

    def __call__(self, point):
        """Value at ``point``, a mapping from axis name to coordinate (extra names are ignored)."""
        if not self.axis_names:
            return self._flat[0]
        corners = [(0, 1.0)]
        for name, grid, stride in zip(self.axis_names, self.grids, self._strides):
            i, w = _bracket(grid, point[name])
            step = stride if len(grid) > 1 else 0
            corners = [(off + i * stride, cw * (1.0 - w)) for off, cw in corners] + \
                      [(off + i * stride + step, cw * w) for off, cw in corners if w > 0.0]
        flat = self._flat
        return sum(flat[off] * cw for off, cw in corners)

    def many(self, point: dict[str, np.ndarray]) -> np.ndarray:
        """Values at arrays of coordinates: ``point`` maps axis name to an (n,) array; returns (n,)."""
        if not self.axis_names:
            return np.full(np.shape(next(iter(point.values()))), self._flat[0])
        if len(self.axis_names) == 1:
            grid = self._np_grids[0]
            x = point[self.axis_names[0]]
            return np.interp(x, grid, self.values) if grid.size > 1 else np.full(np.shape(x), self._flat[0])
        offsets, weights = None, None
        for name, grid, stride in zip(self.axis_names, self._np_grids, self._strides):
            if grid.size == 1:
                continue
            i, w = bracket_many(grid, point[name])
            lo, hi = i * stride, i * stride + stride
            if offsets is None:
                offsets, weights = [lo, hi], [1.0 - w, w]
            else:
                offsets = [o + lo for o in offsets] + [o + hi for o in offsets]
                weights = [c * (1.0 - w) for c in weights] + [c * w for c in weights]
        flat = self.values.ravel()
        return sum(flat[o] * c for o, c in zip(offsets, weights))

    def scaled(self, factor: float) -> Table:
        """The same table with every value multiplied by ``factor``."""
        return Table(dict(zip(self.axis_names, self.grids)), self.values * factor)


class ColumnTable:
    """Several quantities tabulated on one increasing axis, linearly interpolated, clamped.

    Evaluating returns every column at once and, for each, the slope of the segment the point
    lies in (zero beyond the ends), so mass rates come from the same table as the masses.
    """

    def __init__(self, axis, columns, axis_name="t"):
        grid = check_axis(axis_name, axis)
        if grid.size < 2:
            raise TableError(f"axis '{axis_name}' needs at least two points")
        self.names = tuple(columns)
        data = np.empty((grid.size, len(self.names)))
        for k, (name, col) in enumerate(columns.items()):
            col = np.asarray(col, dtype=float)
            if col.shape != grid.shape:
                raise TableError(f"column '{name}' has {col.size} values, axis '{axis_name}' has {grid.size}")
            if not np.all(np.isfinite(col)):
                raise TableError(f"column '{name}' contains NaN or infinite values")
            data[:, k] = col
        self.axis = grid
        self.data = data
        self._grid = grid.tolist()
        self._rows = data.tolist()
        slopes = np.diff(data, axis=0) / np.diff(grid)[:, None]
        self._slopes = slopes.tolist()
        self._np_slopes = slopes
        self._zero = [0.0] * len(self.names)

    def __call__(self, x):
        """(values, slopes) at x: two lists ordered as ``names``."""
        grid = self._grid
        if x < grid[0]:
            return self._rows[0], self._zero
        if x > grid[-1]:
            return self._rows[-1], self._zero
        i = min(bisect_right(grid, x) - 1, len(grid) - 2)
        w = (x - grid[i]) / (grid[i + 1] - grid[i])
        a, b = self._rows[i], self._rows[i + 1]
        return [ai + w * (bi - ai) for ai, bi in zip(a, b)], self._slopes[i]

    def many(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(values (n, k), slopes (n, k)) at an (n,) array, clamped (slope zero beyond the ends)."""
        if x.size and x.min() > self.axis[-1]:  # all past the end (a motor after burnout): no lookup
            return np.broadcast_to(self.data[-1], (x.size, self.data.shape[1])), np.zeros((x.size, self.data.shape[1]))
        i, w = bracket_many(self.axis, x)
        lo = self.data[i]
        slopes = self._np_slopes[i]
        values = lo + w[:, None] * (self.data[i + 1] - lo)
        slopes[(x < self.axis[0]) | (x > self.axis[-1])] = 0.0  # fancy indexing made slopes a copy
        return values, slopes

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.names.index(name)]


# -- The tables as the compiled dynamics read them ----------------------------------------------------
# One float array holds every grid and value of a rocket's tables; each table is a header of HEADER
# ints in an int array. A multilinear Table: [ndim, var_0..2, n_0..2, grid_0..2, values]; a column
# table: [COLUMNS, 0, 0, 0, n, ncols, 0, grid, 0, 0, values] with the values row-major (n, ncols).
HEADER = 11
COLUMNS = -1
VARIABLES = ("re", "alpha", "mach", "alpha_f")
"""The coordinates a coefficient Table may use, in the order of the kernel's point array."""


class Packer:
    """Collects tables into (floats, headers) for the kernel."""

    def __init__(self):
        self.floats, self.headers = [], []

    def _put(self, values):
        offset = len(self.floats)
        self.floats.extend(np.asarray(values, dtype=float).ravel().tolist())
        return offset

    def table(self, table: Table) -> int:
        if len(table.axis_names) > 3:
            raise TableError(f"a table has at most three axes, got {table.axis_names}")
        header = [len(table.axis_names), 0, 0, 0, 1, 1, 1, 0, 0, 0, 0]
        for d, (name, grid) in enumerate(zip(table.axis_names, table.grids)):
            header[1 + d], header[4 + d], header[7 + d] = VARIABLES.index(name), len(grid), self._put(grid)
        header[10] = self._put(table.values)
        self.headers.extend(header)
        return len(self.headers) // HEADER - 1

    def columns(self, table: ColumnTable) -> int:
        self.headers.extend([COLUMNS, 0, 0, 0, table.axis.size, table.data.shape[1], 0, self._put(table.axis), 0, 0,
                             self._put(table.data)])
        return len(self.headers) // HEADER - 1

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.floats, dtype=float), np.array(self.headers, dtype=np.int64)


@njit(cache=True, error_model="numpy")
def bracket(floats, grid, n, x):
    """(i, w) with value = (1 - w) v[i] + w v[i + 1] on the increasing grid at floats[grid:grid + n],
    clamped at its ends (w = 0 below, i = n - 2 and w = 1 above)."""
    if n == 1 or x <= floats[grid]:
        return 0, 0.0
    if x >= floats[grid + n - 1]:
        return n - 2, 1.0
    # A uniform grid (C_N over alpha every 2 degrees) has the segment at once; others are bisected.
    u = (x - floats[grid]) / (floats[grid + n - 1] - floats[grid]) * (n - 1)
    if 0.0 <= u < n - 1:  # False for NaN, which the bisection below takes to the first segment
        lo = int(u)
        if floats[grid + lo] <= x < floats[grid + lo + 1]:
            return lo, (x - floats[grid + lo]) / (floats[grid + lo + 1] - floats[grid + lo])
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if floats[grid + mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - floats[grid + lo]) / (floats[grid + lo + 1] - floats[grid + lo])


@njit(cache=True, error_model="numpy")
def table_value(floats, headers, k, point):
    """Multilinear value of Table k at ``point`` (coordinates in the order of VARIABLES)."""
    h = k * HEADER
    ndim = headers[h]
    values = headers[h + 10]
    if ndim == 0:
        return floats[values]
    i0, w0 = bracket(floats, headers[h + 7], headers[h + 4], point[headers[h + 1]])
    if ndim == 1:  # most tables: the corner loop's two terms, the same bits without the loop
        s0 = headers[h + 5] * headers[h + 6]
        lo = floats[values + i0 * s0]
        return (1.0 - w0) * lo if w0 == 0.0 else (1.0 - w0) * lo + w0 * floats[values + (i0 + 1) * s0]
    i1, w1, i2, w2 = 0, 0.0, 0, 0.0
    if ndim > 1:
        i1, w1 = bracket(floats, headers[h + 8], headers[h + 5], point[headers[h + 2]])
    if ndim > 2:
        i2, w2 = bracket(floats, headers[h + 9], headers[h + 6], point[headers[h + 3]])
    n1, n2 = headers[h + 5], headers[h + 6]
    s0, s1 = n1 * n2, n2
    total = 0.0
    for corner in range(1 << ndim):
        b0, b1, b2 = corner & 1, (corner >> 1) & 1, (corner >> 2) & 1
        weight = (w0 if b0 else 1.0 - w0) * (w1 if b1 else 1.0 - w1) * (w2 if b2 else 1.0 - w2)
        if weight == 0.0:
            continue
        total += weight * floats[values + (i0 + b0) * s0 + (i1 + b1) * s1 + i2 + b2]
    return total


@njit(cache=True, error_model="numpy")
def column_bracket(floats, headers, k, x):
    """(i, w, inside) of column table k at x: below the axis row 0, above it the last row, and there
    the slopes are zero (inside False)."""
    h = k * HEADER
    grid, n = headers[h + 7], headers[h + 4]
    if x < floats[grid]:
        return 0, 0.0, False
    if x > floats[grid + n - 1]:
        return n - 2, 1.0, False
    i, w = bracket(floats, grid, n, x)
    return min(i, n - 2), w, True


@njit(cache=True, error_model="numpy")
def column_value(floats, headers, k, i, w, inside, c):
    """(value, slope) of column c of column table k at a bracket from column_bracket."""
    h = k * HEADER
    grid, ncols, values = headers[h + 7], headers[h + 5], headers[h + 10]
    a, b = floats[values + i * ncols + c], floats[values + (i + 1) * ncols + c]
    slope = (b - a) / (floats[grid + i + 1] - floats[grid + i]) if inside else 0.0
    return a + w * (b - a), slope
