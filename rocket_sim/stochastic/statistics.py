"""Landing statistics: mean, covariance, Gaussian ellipses and area probabilities.

A 2-D Gaussian holds 1 - exp(-k^2 / 2) of its probability within its k-sigma ellipse: 39.3 % for
k = 1 and 86.5 % for k = 2 (not the 68 % and 95 % of one dimension).
"""
from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

Z95 = 1.959963984540054


def ellipse_content(k: float) -> float:
    """Probability inside the k-sigma ellipse of a 2-D Gaussian."""
    return 1.0 - math.exp(-k * k / 2.0)


def ellipse(cov: np.ndarray, k: float) -> tuple[float, float, float]:
    """(semi-major m, semi-minor m, azimuth of the major axis in degrees clockwise from north)."""
    values, vectors = np.linalg.eigh(np.asarray(cov, dtype=float))
    major = vectors[:, 1]
    azimuth = math.degrees(math.atan2(major[0], major[1])) % 180.0
    return k * math.sqrt(max(values[1], 0.0)), k * math.sqrt(max(values[0], 0.0)), azimuth


def ellipse_outline(mean: ArrayLike, cov: np.ndarray, k: float, points: int = 73) -> np.ndarray:
    """(points, 2) east/north outline of the k-sigma ellipse."""
    values, vectors = np.linalg.eigh(np.asarray(cov, dtype=float))
    theta = np.linspace(0, 2 * np.pi, points)
    circle = np.stack([np.cos(theta), np.sin(theta)], axis=1) * k * np.sqrt(np.maximum(values, 0.0))
    return np.asarray(mean) + circle @ vectors.T


def mahalanobis_squared(points: np.ndarray, mean: ArrayLike, cov: np.ndarray) -> np.ndarray:
    """Squared Mahalanobis distances of (n, 2) points. A direction without variance (all landings on
    a line, or at one point) holds only the points on it: distance 0 along it, infinite off it."""
    values, vectors = np.linalg.eigh(np.asarray(cov, dtype=float))
    projected = (np.asarray(points, dtype=float) - np.asarray(mean, dtype=float)) @ vectors
    d2 = np.zeros(projected.shape[0])
    for k, spread in enumerate(_spreads(values)):
        if spread:
            d2 += projected[:, k] ** 2 / values[k]
        else:
            d2[np.abs(projected[:, k]) > MIN_SD_M] = math.inf
    return d2


MIN_SD_M = 1e-6
"""A landing spread below a micrometre is integration round-off, not dispersion."""


def _spreads(values):
    """Which eigenvalues of a covariance are a real spread (above round-off, absolute and relative)."""
    largest = max(float(values[-1]), 0.0)
    return [bool(v > MIN_SD_M**2 and v > 1e-12 * largest) for v in values]


def covariance_note(cov: np.ndarray, n_landed: int) -> str | None:
    """What a reader must know about a degenerate covariance, or None."""
    if n_landed == 1:
        return "one landing: no spread to estimate (zero covariance, zero-area ellipses)"
    spreads = _spreads(np.linalg.eigvalsh(np.asarray(cov, dtype=float)))
    if not any(spreads):
        return "all landings at one point: zero covariance, zero-area ellipses"
    if not all(spreads):
        return "all landings on one line: rank-1 covariance, the ellipses are line segments"
    return None


def wilson_interval(hits: int, n: int, z: float = Z95) -> tuple[float, float, float]:
    """Proportion and its Wilson score interval (95 % by default)."""
    if n == 0:
        return math.nan, math.nan, math.nan
    p = hits / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return p, max(0.0, centre - half), min(1.0, centre + half)


def inside_polygon(points: np.ndarray, polygon: ArrayLike) -> np.ndarray:
    """(n,) bool: which of the (n, 2) ``points`` lie inside ``polygon`` ((m, 2) vertices, in order, not
    repeated), by the even-odd rule: a ray towards +x from the point crosses its edges an odd number
    of times."""
    x, y = np.asarray(points, dtype=float).T[:, :, None]
    v = np.asarray(polygon, dtype=float)
    x0, y0 = v[:, 0], v[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    straddles = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return np.count_nonzero(straddles & (x < crossing), axis=1) % 2 == 1


OUTCOMES = ("nominal", "parachute_failed")
"""Landed flights by outcome; flights that did not land at all are counted in ``n_failed``."""
ADDED = ("status", "failed", "landing_east_m", "landing_north_m", "apogee_m")


class LandingAccumulator:
    """Streaming sums over chunks of flights, so that statistics need no list of all flights."""

    def __init__(self, polygon=None, keep_out=None, by_outcome=True):
        self.polygon, self.keep_out = polygon, keep_out
        # A run whose parachutes fail now and then lands in two clusters: one ellipse between them
        # describes neither, so each outcome gets statistics of its own.
        self.outcomes = {name: LandingAccumulator(polygon, keep_out, by_outcome=False) for name in OUTCOMES} \
            if by_outcome else None
        self.n = self.n_failed = self.n_parachute_failed = 0
        self.sum = np.zeros(2)
        self.outer = np.zeros((2, 2))
        self.apogee = np.zeros(2)  # sum, sum of squares
        self.apogee_minmax = [math.inf, -math.inf]
        self.in_polygon = self.outside_keep_out = 0
        self._shift = None

    def add(self, outcome: Mapping[str, np.ndarray]) -> None:
        if self.outcomes is not None:
            landed = outcome["status"] == 0
            chute_failed = np.nan_to_num(outcome["failed"]) > 0
            for name, rows in (("nominal", landed & ~chute_failed), ("parachute_failed", landed & chute_failed)):
                if rows.any():
                    self.outcomes[name].add({key: outcome[key][rows] for key in ADDED})
        ok = outcome["status"] == 0
        self.n += ok.size
        self.n_failed += int((~ok).sum())
        self.n_parachute_failed += int(np.nansum(outcome["failed"][ok]))
        points = np.stack([outcome["landing_east_m"][ok], outcome["landing_north_m"][ok]], axis=1)
        if points.size == 0:
            return
        if self._shift is None:
            self._shift = points.mean(axis=0)  # centring keeps the sums well conditioned
        centred = points - self._shift
        self.sum += centred.sum(axis=0)
        self.outer += centred.T @ centred
        apogee = outcome["apogee_m"][ok]
        self.apogee += [apogee.sum(), (apogee**2).sum()]
        self.apogee_minmax = [min(self.apogee_minmax[0], apogee.min()), max(self.apogee_minmax[1], apogee.max())]
        if self.polygon is not None:
            self.in_polygon += int(inside_polygon(points, self.polygon).sum())
        if self.keep_out is not None:
            east, north, radius = self.keep_out
            self.outside_keep_out += int((np.hypot(points[:, 0] - east, points[:, 1] - north) > radius).sum())

    @property
    def n_landed(self) -> int:
        return self.n - self.n_failed

    def mean_cov(self) -> tuple[np.ndarray, np.ndarray]:
        m = self.n_landed
        mean_c = self.sum / m
        cov = (self.outer - m * np.outer(mean_c, mean_c)) / max(m - 1, 1)
        return mean_c + self._shift, cov

    def summary(self, inside_fraction: float | None = None) -> dict:
        m = self.n_landed
        result = {"n": self.n, "n_failed": self.n_failed, "n_landed": m,
                  "n_parachute_failures": self.n_parachute_failed}
        if m < 1:
            return result
        mean, cov = self.mean_cov()
        a_mean = self.apogee[0] / m
        a_std = math.sqrt(max(self.apogee[1] / m - a_mean**2, 0.0) * m / (m - 1)) if m > 1 else 0.0
        result.update({
            "landing_mean_east_m": float(mean[0]), "landing_mean_north_m": float(mean[1]),
            "landing_cov": cov.tolist(),
            "ellipse_1sigma": list(ellipse(cov, 1.0)), "ellipse_2sigma": list(ellipse(cov, 2.0)),
            "ellipse_content_gaussian": {"1sigma": ellipse_content(1.0), "2sigma": ellipse_content(2.0)},
            "apogee_mean_m": a_mean, "apogee_std_m": a_std,
            "apogee_min_m": float(self.apogee_minmax[0]), "apogee_max_m": float(self.apogee_minmax[1]),
        })
        if self.outcomes is not None and self.n_parachute_failed:
            result["by_outcome"] = {name: acc.summary() for name, acc in self.outcomes.items() if acc.n}
        note = covariance_note(cov, m)
        if note:
            result["notes"] = [note]
        if inside_fraction is not None:
            result["ellipse_content_empirical"] = inside_fraction
        if self.polygon is not None:
            result["p_inside_polygon"] = self._probability(self.in_polygon)
        if self.keep_out is not None:
            result["p_outside_keep_out"] = self._probability(self.outside_keep_out)
        return result

    def _probability(self, hits):
        """P of an event over the landed flights, and over all flights with the failed ones (whose
        landing is unknown) counted as neither: the true share lies between ``lower`` (none of them
        hit) and ``upper`` (all of them did), each with its 95 % interval."""
        p, lo, hi = wilson_interval(hits, self.n_landed)
        low, low_lo, _ = wilson_interval(hits, self.n)
        up, _, up_hi = wilson_interval(hits + self.n_failed, self.n)
        return {"p": p, "ci95": [lo, hi], "over_all_flights": {
            "lower": low, "upper": up, "ci95": [low_lo, up_hi], "n": self.n, "outcome_unknown": self.n_failed}}
