"""Rocket components as geometry: bodies of revolution (nose cones, tubes, transitions), fin sets,
launch lugs and rail buttons (drag only), and point masses. Positions are from the nose tip, aft
positive; lengths in m, masses in kg.

A nose cone is a transition from radius 0; every body of revolution has a normalised shape
f(xi), xi in [0, 1] from its fore to its aft end, with radius r = r_fore + (r_aft - r_fore) f(xi).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

SAMPLES = 401
"""Points along a body (odd, for Simpson's rule) for volumes, areas and inertias."""
DEFAULT_ROUGHNESS = 60e-6
"""Surface roughness height (m) of ordinary paint (OpenRocket's "regular paint" finish)."""
CROSS_SECTIONS = ("square", "rounded", "airfoil")


def _conical(xi, k, length, radius):
    return xi


def _ogive(xi, k, length, radius):
    # Secant ogive through the tip and the base (k = 1: tangent ogive): an arc of a circle of radius
    # rho whose centre lies y0 below the axis, over a chord of length length / k.
    if k < 1e-3 or radius == 0:
        return xi
    rho = math.sqrt((length**2 + radius**2) * ((2 - k) ** 2 * length**2 + k**2 * radius**2) / (4 * k**2 * radius**2))
    arc = length / k
    y0 = math.sqrt(max(rho**2 - arc**2, 0.0))
    return (np.sqrt(np.clip(rho**2 - (arc - xi * length) ** 2, 0, None)) - y0) / radius


def _parabolic(xi, k, length, radius):
    return (2 * xi - k * xi**2) / (2 - k)


def _elliptical(xi, k, length, radius):
    return np.sqrt(np.clip(1 - (1 - xi) ** 2, 0, None))


def _power(xi, k, length, radius):
    return xi**k


def _haack(xi, k, length, radius):
    theta = np.arccos(np.clip(1 - 2 * xi, -1, 1))
    return np.sqrt(np.clip(theta - np.sin(2 * theta) / 2 + k * np.sin(theta) ** 3, 0, None) / math.pi)


SHAPES = {
    "conical": (_conical, 0.0),
    "ogive": (_ogive, 1.0),
    "tangent_ogive": (_ogive, 1.0),
    "parabolic": (_parabolic, 1.0),
    "elliptical": (_elliptical, 0.0),
    "power_series": (_power, 0.5),
    "haack": (_haack, 0.0),
    "von_karman": (_haack, 0.0),
    "lv_haack": (_haack, 1 / 3),
}
"""Shape name -> (normalised profile f(xi, parameter, length, radius), default parameter)."""


class GeometryError(ValueError):
    """A component whose geometry is impossible; the message names the component."""


@dataclass(frozen=True)
class Shell:
    """A body of revolution: nose cone (fore_radius 0), body tube (equal radii) or transition.

    mass : kg, spread over the surface (a thin shell) unless ``x_cm`` places it.
    """
    name: str
    position: float
    length: float
    fore_radius: float
    aft_radius: float
    shape: str = "conical"
    parameter: float | None = None
    mass: float = 0.0
    x_cm: float | None = None
    roughness: float = DEFAULT_ROUGHNESS
    """Surface roughness height (m): the skin friction's floor at high Reynolds numbers."""

    def __post_init__(self):
        if not self.length > 0:
            raise GeometryError(f"{self.name}: length must be positive, got {self.length:g}")
        if self.fore_radius < 0 or self.aft_radius < 0 or max(self.fore_radius, self.aft_radius) <= 0:
            raise GeometryError(f"{self.name}: radii must be non-negative and not both zero")
        if self.shape not in SHAPES:
            raise GeometryError(f"{self.name}: unknown shape '{self.shape}' (known: {', '.join(SHAPES)})")
        if self.mass < 0:
            raise GeometryError(f"{self.name}: mass must not be negative")
        _check_roughness(self.name, self.roughness)

    @property
    def end(self) -> float:
        return self.position + self.length

    def radius(self, x: ArrayLike) -> np.ndarray:
        """Radius (m) at body stations x (m from the nose tip), zero outside the component."""
        x = np.asarray(x, dtype=float)
        xi = np.clip((x - self.position) / self.length, 0.0, 1.0)
        profile, default = SHAPES[self.shape]
        k = default if self.parameter is None else self.parameter
        f = profile(xi, k, self.length, abs(self.aft_radius - self.fore_radius))
        r = self.fore_radius + (self.aft_radius - self.fore_radius) * f
        return np.where((x >= self.position) & (x <= self.end), r, 0.0)

    def stations(self) -> tuple[np.ndarray, np.ndarray]:
        x = np.linspace(self.position, self.end, SAMPLES)
        return x, self.radius(x)

    def volume(self) -> float:
        """m^3 inside the surface (a solid body's volume)."""
        x, r = self.stations()
        return float(np.trapezoid(math.pi * r * r, x))

    def volume_centroid(self) -> float:
        """m from the nose tip: the centroid of the volume inside the surface (a solid body's CG)."""
        x, r = self.stations()
        return float(np.trapezoid(r * r * x, x) / np.trapezoid(r * r, x))

    def wall_volume(self, thickness: float) -> float:
        """m^3 of a wall of ``thickness`` m inside the surface: between the profile and the profile moved
        inwards by the thickness along its normal."""
        x, r = self.stations()
        inner = np.clip(r - thickness * np.sqrt(1 + np.gradient(r, x) ** 2), 0.0, None)
        return float(np.trapezoid(math.pi * (r * r - inner * inner), x))


@dataclass(frozen=True)
class FinSet:
    """``count`` identical flat fins. ``points``: the fin outline, (x aft from the root leading edge,
    y outwards from the body), starting at (0, 0) and returning to the root (y = 0) at the trailing edge.
    ``position`` is the root leading edge; ``cant`` in rad. ``cross_section``: the edges' profile
    (square, rounded, or airfoil: rounded leading and tapered trailing edge), for the drag."""
    name: str
    count: int
    points: tuple
    position: float
    body_radius: float
    thickness: float = 0.003
    cant: float = 0.0
    mass: float = 0.0
    cross_section: str = "square"
    roughness: float = DEFAULT_ROUGHNESS

    def __post_init__(self):
        pts = np.asarray(self.points, dtype=float)
        if self.count < 1:
            raise GeometryError(f"{self.name}: count must be at least 1")
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise GeometryError(f"{self.name}: the outline needs at least three (x, y) points")
        if np.any(pts[:, 1] < 0):
            raise GeometryError(f"{self.name}: outline points must not go inside the body (y < 0)")
        if self.span <= 0:
            raise GeometryError(f"{self.name}: span must be positive")
        if self.area <= 0:
            raise GeometryError(f"{self.name}: the outline encloses no area")
        if self.body_radius <= 0 or self.thickness < 0 or self.mass < 0:
            raise GeometryError(f"{self.name}: body radius must be positive, thickness and mass not negative")
        if self.cross_section not in CROSS_SECTIONS:
            raise GeometryError(f"{self.name}: unknown cross-section {self.cross_section!r} "
                                f"(known: {', '.join(CROSS_SECTIONS)})")
        _check_roughness(self.name, self.roughness)

    @classmethod
    def trapezoidal(cls, name: str, count: int, root_chord: float, tip_chord: float, span: float, sweep: float,
                    position: float, body_radius: float, **kw) -> FinSet:
        """``sweep``: distance (m) from the root to the tip leading edge, aft positive."""
        for label, value in (("root chord", root_chord), ("span", span)):
            if not value > 0:
                raise GeometryError(f"{name}: {label} must be positive, got {value:g}")
        if tip_chord < 0:
            raise GeometryError(f"{name}: tip chord must not be negative, got {tip_chord:g}")
        points = ((0.0, 0.0), (sweep, span), (sweep + tip_chord, span), (root_chord, 0.0))
        return cls(name, count, points, position, body_radius, **kw)

    @property
    def outline(self) -> np.ndarray:
        return np.asarray(self.points, dtype=float)

    @property
    def span(self) -> float:
        return float(self.outline[:, 1].max())

    @property
    def area(self) -> float:
        x, y = self.outline.T
        return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))

    @cached_property
    def chords(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Spanwise stations y and, at each, the leading-edge x and the chord (m)."""
        pts = self.outline
        ys = np.linspace(0.0, self.span, SAMPLES)
        lead, chord = np.empty(SAMPLES), np.empty(SAMPLES)
        closed = np.vstack([pts, pts[:1]])
        for i, yy in enumerate(ys):
            xs = []
            for (x0, y0), (x1, y1) in zip(closed[:-1], closed[1:]):
                if (y0 - yy) * (y1 - yy) <= 0 and y0 != y1:
                    xs.append(x0 + (yy - y0) * (x1 - x0) / (y1 - y0))
                elif y0 == y1 == yy:
                    xs += [x0, x1]
            lead[i], chord[i] = (min(xs), max(xs) - min(xs)) if xs else (0.0, 0.0)
        return ys, lead, chord

    @cached_property
    def planform(self) -> tuple[float, float, float, float]:
        """Mean aerodynamic chord (m), its spanwise station (m) and leading edge (m from the root LE),
        and the midchord sweep angle (rad)."""
        ys, lead, chord = self.chords
        area = np.trapezoid(chord, ys)
        mac = np.trapezoid(chord**2, ys) / area
        y_mac = np.trapezoid(ys * chord, ys) / area
        x_mac = np.trapezoid(lead * chord, ys) / area
        mid_root, mid_tip = lead[0] + chord[0] / 2, lead[-1] + chord[-1] / 2
        return mac, y_mac, x_mac, math.atan2(mid_tip - mid_root, self.span)

    @cached_property
    def centroid(self) -> tuple[float, float]:
        """Area centroid (x from the root LE, y from the root)."""
        ys, lead, chord = self.chords
        area = np.trapezoid(chord, ys)
        return np.trapezoid((lead + chord / 2) * chord, ys) / area, np.trapezoid(ys * chord, ys) / area


    @cached_property
    def leading_edge_cos2(self) -> float:
        """cos^2 of the leading edge's sweep, averaged over the span (the cross-flow principle: the
        edge feels the flow's component normal to it)."""
        ys, lead, _ = self.chords
        cos2 = 1.0 / (1.0 + np.gradient(lead, ys) ** 2)
        return float(np.trapezoid(cos2, ys) / self.span)


@dataclass(frozen=True)
class LaunchLug:
    """``count`` tubes on the body for a launch rod, fore end at ``position``: drag (and mass) only."""
    name: str
    position: float
    length: float
    radius: float
    inner_radius: float = 0.0
    count: int = 1
    mass: float = 0.0

    def __post_init__(self):
        if not (self.length >= 0 and self.radius > 0 and 0 <= self.inner_radius <= self.radius):
            raise GeometryError(f"{self.name}: needs length >= 0, radius > 0 and 0 <= inner_radius <= radius")
        _check_count_and_mass(self)

    @property
    def x_cm(self) -> float:
        return self.position + self.length / 2


@dataclass(frozen=True)
class RailButton:
    """``count`` rail buttons, the first at ``position``, then every ``separation`` m aft: cylinders of
    ``diameter`` standing ``height`` off the body, with an optional waist (``inner_diameter`` over
    ``inner_height``). Drag (and mass) only."""
    name: str
    position: float
    diameter: float
    height: float
    count: int = 1
    separation: float = 0.0
    inner_diameter: float | None = None
    inner_height: float = 0.0
    mass: float = 0.0

    def __post_init__(self):
        if not (self.diameter > 0 and self.height > 0 and self.separation >= 0 and 0 <= self.inner_height <= self.height):
            raise GeometryError(f"{self.name}: needs diameter > 0, height > 0, separation >= 0 and "
                                "0 <= inner_height <= height")
        if self.inner_diameter is not None and not 0 <= self.inner_diameter <= self.diameter:
            raise GeometryError(f"{self.name}: inner_diameter must be between 0 and the diameter")
        _check_count_and_mass(self)

    @property
    def stations(self) -> np.ndarray:
        return self.position + self.separation * np.arange(self.count)

    @property
    def frontal_area(self) -> float:
        """Frontal area of one button (m^2), its waist cut out."""
        inner = self.diameter if self.inner_diameter is None else self.inner_diameter
        return self.height * self.diameter - (self.diameter - inner) * self.inner_height

    @property
    def x_cm(self) -> float:
        return float(self.stations.mean())


def _check_count_and_mass(part):
    if not isinstance(part.count, int) or part.count < 1:
        raise GeometryError(f"{part.name}: count must be a whole number, at least 1")
    if part.mass < 0:
        raise GeometryError(f"{part.name}: mass must not be negative")


def _check_roughness(name, roughness):
    if not 0 <= roughness < 0.01:
        raise GeometryError(f"{name}: roughness must be a height between 0 and 0.01 m, got {roughness:g}")


@dataclass(frozen=True)
class PointMass:
    """A concentrated mass (avionics, parachute, ballast) at ``position``."""
    name: str
    mass: float
    position: float

    def __post_init__(self):
        if self.mass < 0:
            raise GeometryError(f"{self.name}: mass must not be negative")


@dataclass(frozen=True)
class Airframe:
    """The components of one rocket, bodies ordered from the nose."""
    bodies: tuple
    fins: tuple = ()
    masses: tuple = field(default_factory=tuple)
    protrusions: tuple = ()
    """Launch lugs and rail buttons."""

    def __post_init__(self):
        if not self.bodies:
            raise GeometryError("an airframe needs at least one body component (nose cone, tube, transition)")
        first = self.bodies[0]
        if abs(first.position) > 1e-9:
            raise GeometryError(f"{first.name}: the first body must start at the nose tip (position 0)")
        for prev, cur in zip(self.bodies[:-1], self.bodies[1:]):
            if cur.position < prev.end - 1e-6:
                raise GeometryError(f"{cur.name}: overlaps {prev.name} (starts at {cur.position:g} m, "
                                    f"{prev.name} ends at {prev.end:g} m)")
            if cur.position > prev.end + 1e-6:
                raise GeometryError(f"{cur.name}: leaves a gap after {prev.name} (starts at {cur.position:g} m, "
                                    f"{prev.name} ends at {prev.end:g} m)")
            if abs(cur.fore_radius - prev.aft_radius) > 1e-4:
                raise GeometryError(f"{cur.name}: fore radius {cur.fore_radius:g} m does not meet {prev.name}'s "
                                    f"aft radius {prev.aft_radius:g} m")
        for fin in self.fins:
            # The root must be on the body; a swept tip may overhang the tail (OpenRocket allows it).
            root = fin.outline[fin.outline[:, 1] <= 1e-9, 0]
            root_end = fin.position + root.max()
            if fin.position < 0 or root_end > self.length + 1e-6:
                raise GeometryError(f"{fin.name}: the fins' root ({fin.position:g} to {root_end:g} m) is not on the "
                                    f"airframe (0 to {self.length:g} m)")
        for part in self.protrusions:
            end = part.position + (part.length if isinstance(part, LaunchLug) else part.separation * (part.count - 1))
            if part.position < 0 or end > self.length + 1e-6:
                raise GeometryError(f"{part.name}: {part.position:g} to {end:g} m is not on the airframe "
                                    f"(0 to {self.length:g} m)")

    @property
    def length(self) -> float:
        return self.bodies[-1].end

    @property
    def reference_radius(self) -> float:
        return max(max(b.fore_radius, b.aft_radius) for b in self.bodies)

    @property
    def reference_area(self) -> float:
        return math.pi * self.reference_radius**2
