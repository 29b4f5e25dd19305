"""Adaptive Runge-Kutta-Fehlberg 4(5) integration with event location.

The integrator knows nothing of rockets: it takes a derivative function f(t, y) -> dy/dt, event
functions g(t, y) whose sign changes it locates, and an optional projection applied to every accepted
state (the rocket model uses it to renormalise its quaternion).

The step is advanced with the fifth-order solution (local extrapolation); the difference from the
embedded fourth-order solution estimates the error, measured as the RMS over components of
err / (atol + rtol |y|), the norm scipy's solvers use.
"""
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

# Fehlberg's coefficients (Fehlberg 1969; e.g. Hairer, Norsett and Wanner, Table II.5.1).
C = np.array([0.0, 1 / 4, 3 / 8, 12 / 13, 1.0, 1 / 2])
A = np.array([
    [0, 0, 0, 0, 0],
    [1 / 4, 0, 0, 0, 0],
    [3 / 32, 9 / 32, 0, 0, 0],
    [1932 / 2197, -7200 / 2197, 7296 / 2197, 0, 0],
    [439 / 216, -8, 3680 / 513, -845 / 4104, 0],
    [-8 / 27, 2, -3544 / 2565, 1859 / 4104, -11 / 40],
])
B5 = np.array([16 / 135, 0, 6656 / 12825, 28561 / 56430, -9 / 50, 2 / 55])
B4 = np.array([25 / 216, 0, 1408 / 2565, 2197 / 4104, -1 / 5, 0])
E = B5 - B4

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 5.0
ERROR_EXPONENT = -1 / 5  # the error estimate is O(h^5)


@dataclass
class Event:
    """A zero crossing of ``fun(t, y)`` to locate.

    direction > 0 triggers only on negative-to-positive crossings, < 0 only on positive-to-negative,
    0 on both. A terminal event ends the integration at the located state.
    """
    name: str
    fun: callable
    terminal: bool = True
    direction: int = 0

    def crossed(self, g0, g1):
        if self.direction >= 0 and g0 < 0.0 <= g1:
            return True
        return self.direction <= 0 and g0 > 0.0 >= g1


@dataclass
class EventRecord:
    name: str
    t: float
    y: np.ndarray


@dataclass
class Solution:
    """Accepted steps and located events of one integration.

    t : (n,) times, s.  y : (n, m) states.  ``status`` is the name of the terminal event that ended
    the integration, or ``"t_end"`` when it reached the final time.
    """
    t: np.ndarray
    y: np.ndarray
    events: list = field(default_factory=list)
    status: str = "t_end"
    nfev: int = 0
    nsteps: int = 0
    nrejected: int = 0


def hermite(y0, f0, y1, f1, h, s):
    """The cubic Hermite interpolant of a step of size h from (y0, f0) to (y1, f1), at the fraction s of
    the step (arrays broadcast): a state between accepted steps from their states and derivatives."""
    return ((2 * s**3 - 3 * s**2 + 1) * y0 + (s**3 - 2 * s**2 + s) * h * f0
            + (-2 * s**3 + 3 * s**2) * y1 + (s**3 - s**2) * h * f1)


def _rms(x):
    return float(np.sqrt(np.dot(x, x) / x.size))


class RKF45:
    """A Runge-Kutta-Fehlberg 4(5) solver as data: current (t, y, f) and its step size.

    Parameters
    ----------
    fun : callable, f(t, y) -> ndarray (m,)
    t0 : float
    y0 : ndarray (m,)
    rtol, atol : float
        Relative and absolute tolerance of the local error.
    first_step : float, optional
        Initial step size; chosen from the derivative's scale if omitted.
    max_step : float
        Upper bound of the step size, s.
    project : callable, optional
        Maps an accepted state onto the solution manifold, y -> y.
    """

    def __init__(self, fun, t0, y0, rtol=1e-6, atol=1e-6, first_step=None, max_step=np.inf, project=None):
        if not (rtol > 0 and atol > 0):
            raise ValueError(f"tolerances must be positive, got rtol={rtol}, atol={atol}")
        self.fun = fun
        self.rtol, self.atol = float(rtol), float(atol)
        self.max_step = float(max_step)
        self.project = project
        self.t = float(t0)
        self.y = np.array(y0, dtype=float)
        self.nfev = 0
        self.f = self._eval(self.t, self.y)
        self.h = min(first_step or self._initial_step(), self.max_step)
        self.nrejected = 0

    def _eval(self, t, y):
        self.nfev += 1
        return np.asarray(self.fun(t, y), dtype=float)

    def _scale(self, *ys):
        return self.atol + self.rtol * np.max(np.abs(ys), axis=0)

    def _initial_step(self):
        # Hairer, Norsett and Wanner (II.4): first guess from the size of y and f, refined with a
        # second derivative estimate from one Euler step.
        scale = self._scale(self.y)
        d0, d1 = _rms(self.y / scale), _rms(self.f / scale)
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        f1 = self._eval(self.t + h0, self.y + h0 * self.f)
        d2 = _rms((f1 - self.f) / scale) / h0
        h1 = max(1e-6, h0 * 1e-3) if max(d1, d2) <= 1e-15 else (0.01 / max(d1, d2)) ** (1 / 5)
        return min(100 * h0, h1)

    def trial(self, t, y, f, h):
        """One Fehlberg step of size h from (t, y) with f = f(t, y): (y_new, error_norm)."""
        k = np.empty((6, y.size))
        k[0] = f
        for i in range(1, 6):
            k[i] = self._eval(t + C[i] * h, y + h * (A[i, :i] @ k[:i]))
        y_new = y + h * (B5 @ k)
        return y_new, _rms(h * (E @ k) / self._scale(y, y_new))

    def step(self, t_bound=np.inf):
        """Take one accepted step, not past t_bound; returns the step size taken."""
        while True:
            h = min(self.h, self.max_step, t_bound - self.t)
            y_new, err = self.trial(self.t, self.y, self.f, h)
            factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * err ** ERROR_EXPONENT))
            if err <= 1.0 and np.all(np.isfinite(y_new)):
                break
            if not np.isfinite(err):
                factor = MIN_FACTOR
            self.nrejected += 1
            self.h = h * factor
            if self.h < 1e-12 * max(1.0, abs(self.t)):
                raise FloatingPointError(f"step size underflow at t = {self.t:.6g}")
        self.t = self.t + h if h < t_bound - self.t else t_bound
        self.y = self.project(y_new) if self.project else y_new
        self.f = self._eval(self.t, self.y)
        self.h = h * factor
        return h


def integrate(fun, t0, y0, t_end, events=(), rtol=1e-6, atol=1e-6, first_step=None, max_step=np.inf,
              project=None, event_tol=1e-10):
    """Integrate dy/dt = fun(t, y) from t0 until a terminal event or t_end.

    Events are located by Brent's method on the step size, each candidate evaluated with a real
    Fehlberg step, so a located state is as accurate as any accepted step and its time is found to
    ``event_tol`` seconds.

    Returns
    -------
    Solution
    """
    solver = RKF45(fun, t0, y0, rtol, atol, first_step, max_step, project)
    ts, ys = [solver.t], [solver.y]
    g_prev = [ev.fun(solver.t, solver.y) for ev in events]
    records, status, nsteps = [], "t_end", 0
    while solver.t < t_end:
        t_old, y_old, f_old = solver.t, solver.y, solver.f
        solver.step(t_end)
        nsteps += 1
        g_new = [ev.fun(solver.t, solver.y) for ev in events]
        hits = []
        for ev, g0, g1 in zip(events, g_prev, g_new):
            if ev.crossed(g0, g1):
                h_star = _locate(solver, ev, t_old, y_old, f_old, solver.t - t_old, g0, event_tol)
                hits.append((h_star, ev))
        hits.sort(key=lambda hit: hit[0])
        terminal = None
        for h_star, ev in hits:
            y_star = solver.trial(t_old, y_old, f_old, h_star)[0] if h_star > 0 else y_old
            y_star = project(y_star) if project else y_star
            records.append(EventRecord(ev.name, t_old + h_star, y_star))
            if ev.terminal:
                terminal = (ev, t_old + h_star, y_star)
                break
        if terminal:
            ev, t_star, y_star = terminal
            ts.append(t_star)
            ys.append(y_star)
            status = ev.name
            break
        ts.append(solver.t)
        ys.append(solver.y)
        g_prev = g_new
    return Solution(np.array(ts), np.array(ys), records, status, solver.nfev, nsteps, solver.nrejected)


def _locate(solver, event, t0, y0, f0, h, g0, tol):
    def g(hh):
        return event.fun(t0 + hh, solver.trial(t0, y0, f0, hh)[0]) if hh > 0 else g0
    g_end = g(h)
    if g_end == 0.0:
        return h
    if g0 * g_end > 0:
        # The accepted and the re-stepped end state differ only by the projection; take the end.
        return h
    return brentq(g, 0.0, h, xtol=tol, rtol=4 * np.finfo(float).eps)
