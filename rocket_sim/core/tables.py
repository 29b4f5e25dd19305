"""Interpolation tables of the parameter database (the paper's Table 3).

Tables are validated once when built and then evaluated on Python floats, since the dynamics
query them thousands of times per flight on scalars.
"""
from bisect import bisect_right

import numpy as np


class TableError(ValueError):
    """A table whose axes or values cannot be interpolated; the message names the axis."""


def check_axis(name, axis):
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


def bracket_many(grid, x):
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
    def constant(cls, value):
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

    def many(self, point):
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

    def scaled(self, factor):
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

    def many(self, x):
        """(values (n, k), slopes (n, k)) at an (n,) array, clamped (slope zero beyond the ends)."""
        if x.size and x.min() > self.axis[-1]:  # all past the end (a motor after burnout): no lookup
            return np.broadcast_to(self.data[-1], (x.size, self.data.shape[1])), np.zeros((x.size, self.data.shape[1]))
        i, w = bracket_many(self.axis, x)
        lo = self.data[i]
        slopes = self._np_slopes[i]
        values = lo + w[:, None] * (self.data[i + 1] - lo)
        slopes[(x < self.axis[0]) | (x > self.axis[-1])] = 0.0  # fancy indexing made slopes a copy
        return values, slopes

    def column(self, name):
        return self.data[:, self.names.index(name)]
