"""Adaptive Runge-Kutta-Fehlberg 4(5) integration with event location, compiled (numba).

The integrator knows nothing of rockets. It integrates a ``model``, any value (a named tuple of
arrays) for whose type three functions are overloaded (numba.extending.overload), so that the
integrator is compiled once per model type and cached like any other function:

- ``rhs(model, t, y, dy)``: the derivative of y (m,) at t into dy;
- ``events(model, t, y, g)``: the values g (k,) of the event functions, whose sign changes are located;
- ``project(model, y)``: maps an accepted state onto the solution manifold in place (the rocket
  renormalises its quaternion);
- ``breakpoint(model, t)``: the first time after t at which the derivative is not smooth (a corner
  of a tabulated thrust curve), or inf. No step straddles one: an embedded pair's error estimate
  assumes a smooth derivative and misses the error of a step across a corner.

The step is advanced with the fifth-order solution (local extrapolation); the difference from the
embedded fourth-order solution estimates the error, measured in the max norm of
err_i / (atol + rtol max(|y_i|, |y_new_i|)): every component is held to the tolerance, so a quantity
that moves (the altitude) is not averaged with the many that stay still. After a rejected step the
next one does not grow.
"""
from __future__ import annotations

import numpy as np
from numba import njit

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
EVENT_TOL = 1e-10
"""Event times are located to this many seconds."""

def rhs(model: object, t: float, y: np.ndarray, dy: np.ndarray) -> None:
    """dy/dt of ``model`` at (t, y) into dy: overloaded for each model type."""
    raise NotImplementedError


def events(model: object, t: float, y: np.ndarray, g: np.ndarray) -> None:
    """The event functions of ``model`` at (t, y) into g: overloaded for each model type."""
    raise NotImplementedError


def project(model: object, y: np.ndarray) -> None:
    """Map the accepted state y of ``model`` onto its manifold, in place: overloaded for each model type."""
    raise NotImplementedError


def breakpoint(model: object, t: float) -> float:
    """The first time after t where ``model``'s derivative has a corner (or inf): overloaded per model type."""
    raise NotImplementedError


T_END, BUDGET, UNDERFLOW = -1, -2, -3
"""Statuses of integrate besides the index of the terminal event that ended it: reached t_end, took
``max_steps`` steps, the step size fell below 1e-12 |t| (or the state stopped being finite)."""


@njit(cache=True)
def work_arrays(m, n_events):
    """Scratch arrays of one integration of an m-component state (each thread its own): the stages,
    the trial state, the derivative, two of event values, the step's start state and derivative."""
    return (np.zeros((6, m)), np.zeros(m), np.zeros(m), np.zeros(n_events), np.zeros(n_events), np.zeros(m),
            np.zeros(m))


@njit(cache=True)
def trial(model, t, y, f, h, k, y_new):
    """One Fehlberg step of size h from (t, y) with f = f(t, y): the fifth-order state into y_new and
    the stages into k (6, m), from which error_norm estimates the error."""
    m = y.size
    k[0, :] = f
    for i in range(1, 6):
        for j in range(m):
            acc = 0.0
            for q in range(i):
                acc += A[i, q] * k[q, j]
            y_new[j] = y[j] + h * acc
        rhs(model, t + C[i] * h, y_new, k[i])
    for j in range(m):
        acc = 0.0
        for q in range(6):
            acc += B5[q] * k[q, j]
        y_new[j] = y[j] + h * acc


@njit(cache=True)
def error_norm(y, y_new, k, h, rtol, atol):
    """Max over components of |h (E k)_i| / (atol + rtol max(|y_i|, |y_new_i|)); inf if not finite."""
    worst = 0.0
    for j in range(y.size):
        acc = 0.0
        for q in range(6):
            acc += E[q] * k[q, j]
        scale = atol + rtol * max(abs(y[j]), abs(y_new[j]))
        e = abs(h * acc) / scale
        if not np.isfinite(e) or not np.isfinite(y_new[j]):
            return np.inf
        worst = max(worst, e)
    return worst


@njit(cache=True)
def initial_step(model, t, y, f, rtol, atol, work):
    """Hairer, Norsett and Wanner (II.4): a first step from the size of y and f, refined with a second
    derivative estimate from one Euler step (max norm, as the error control)."""
    k, y1 = work[0], work[1]
    d0 = d1 = 0.0
    for j in range(y.size):
        scale = atol + rtol * abs(y[j])
        d0, d1 = max(d0, abs(y[j]) / scale), max(d1, abs(f[j]) / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    for j in range(y.size):
        y1[j] = y[j] + h0 * f[j]
    rhs(model, t + h0, y1, k[1])
    d2 = 0.0
    for j in range(y.size):
        d2 = max(d2, abs(k[1, j] - f[j]) / (atol + rtol * abs(y[j])) / h0)
    h1 = max(1e-6, h0 * 1e-3) if max(d1, d2) <= 1e-15 else (0.01 / max(d1, d2)) ** (1 / 5)
    return min(100 * h0, h1)


@njit(cache=True)
def _crossed(direction, g0, g1):
    if direction >= 0 and g0 < 0.0 <= g1:
        return True
    return direction <= 0 and g0 > 0.0 >= g1


@njit(cache=True)
def _g_after(model, t, y, f, hh, e, k, y_new, g):
    """The value of event e after a trial step of hh from (t, y)."""
    if hh > 0:
        trial(model, t, y, f, hh, k, y_new)
        project(model, y_new)
    else:
        y_new[:] = y
    events(model, t + hh, y_new, g)
    return g[e]


@njit(cache=True)
def locate(model, t, y, f, h, e, g0, work):
    """The step size in (0, h] at which event e changes sign, every candidate a real Fehlberg step:
    the Illinois variant of regula falsi, to EVENT_TOL seconds."""
    k, y_new, g = work[0], work[1], work[3]
    a, b, ga = 0.0, h, g0
    gb = _g_after(model, t, y, f, b, e, k, y_new, g)
    if gb == 0.0 or ga * gb > 0:
        # The accepted and the re-stepped end state differ only by the projection: take the end.
        return h
    for _ in range(200):
        lo, hi = min(a, b), max(a, b)
        if hi - lo <= EVENT_TOL:
            break
        c = b - gb * (b - a) / (gb - ga)
        if not (lo < c < hi):
            c = 0.5 * (lo + hi)
        gc = _g_after(model, t, y, f, c, e, k, y_new, g)
        if gc == 0.0:
            return c
        if gc * gb < 0:
            a, ga = b, gb
        else:
            ga *= 0.5
        b, gb = c, gc
    # The end past the crossing, so that the located state is one at which the event has happened.
    return b if gb * g0 <= 0 else a


@njit(cache=True, inline="always")  # a part of its caller, split for reading: no call in the loop
def _accepted_step(model, t, y, f, h, max_step, stop_at, rtol, atol, k, y_new):
    """Trial steps from (t, y), shrinking until the error is within the tolerances (eq. 4.9's
    controller): (step taken or -1 on underflow, the factor for the next, the last h tried, evaluations).
    y_new holds the accepted step's state."""
    rejected = False
    nfev = 0
    while True:
        step = min(h, max_step, stop_at - t)
        trial(model, t, y, f, step, k, y_new)
        nfev += 5
        err = error_norm(y, y_new, k, step, rtol, atol)
        factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * err ** ERROR_EXPONENT))
        if rejected:
            factor = min(factor, 1.0)
        if err <= 1.0:
            return step, factor, h, nfev
        if not np.isfinite(err):
            factor = MIN_FACTOR
        rejected = True
        h = step * factor
        if h < 1e-12 * max(1.0, abs(t)):
            return -1.0, factor, h, nfev


@njit(cache=True, inline="always")  # a part of its caller, split for reading: no call in the loop
def _events_in(model, t_old, y_old, f_old, dt, direction, terminal, g_prev, g_new, work, k, y_new, log_e, log_t,
               log_y, n_log):
    """The crossings within the step of length ``dt`` from (t_old, y_old), located and logged in time
    order, the non-terminal ones passed over: (the terminal event's index or -1, its time after t_old,
    n_log, evaluations). At a terminal one, y_new holds the state there."""
    nfev = 0
    while True:
        first, first_h = -1, np.inf
        for e in range(direction.size):
            if direction[e] == 2 or not _crossed(direction[e], g_prev[e], g_new[e]):
                continue
            hh = locate(model, t_old, y_old, f_old, dt, e, g_prev[e], work)
            nfev += 10
            if hh < first_h:
                first, first_h = e, hh
        if first < 0:
            return -1, 0.0, n_log, nfev
        _g_after(model, t_old, y_old, f_old, first_h, first, k, y_new, work[3])
        if n_log < log_e.size:
            log_e[n_log], log_t[n_log] = first, t_old + first_h
            log_y[n_log, :] = y_new
        n_log += 1
        if terminal[first]:
            return first, first_h, n_log, nfev
        # A non-terminal event: look for later crossings of the others only.
        g_prev[first] = g_new[first]


@njit(cache=True)
def integrate(model, t0, y0, t_end, h, rtol, atol, max_step, max_steps, direction, terminal, work, hist_t, hist_y,
              n_hist, log_e, log_t, log_y, n_log):
    """Integrate dy/dt = rhs(model) from (t0, y0) until a terminal event, t_end or max_steps steps.

    ``h``: the first step (<= 0: chosen here). ``direction`` (k,) of each event: > 0 only rising,
    < 0 only falling, 0 both; ``terminal`` (k,) True to end there; events with direction 2 are not
    armed. Accepted states go to hist_t / hist_y from row n_hist while there is room; located events
    (their index, time and state) to log_e / log_t / log_y from n_log.

    Returns (status, t, y, next step size, n_hist, n_log, steps taken, derivative evaluations):
    status is the terminal event's index or T_END, BUDGET, UNDERFLOW; y is a new array.
    """
    k, y_new, f, y_old, f_old = work[0], work[1], work[2], work[5], work[6]
    g_prev, g_new = work[3].copy(), work[4]
    y = y0.copy()
    t = t0
    rhs(model, t, y, f)
    nfev = 1
    if h <= 0:
        h = initial_step(model, t, y, f, rtol, atol, work)
        nfev += 1
    events(model, t, y, g_prev)
    steps = 0
    while t < t_end:
        if steps >= max_steps:
            return BUDGET, t, y, h, n_hist, n_log, steps, nfev
        stop_at = min(t_end, breakpoint(model, t))
        step, factor, h, evaluations = _accepted_step(model, t, y, f, h, max_step, stop_at, rtol, atol, k, y_new)
        nfev += evaluations
        if step < 0.0:
            return UNDERFLOW, t, y, h, n_hist, n_log, steps, nfev
        t_old = t
        y_old[:] = y  # into scratch: no allocation in the step loop
        f_old[:] = f
        t = t + step if step < stop_at - t else stop_at
        project(model, y_new)
        y[:] = y_new
        rhs(model, t, y, f)
        nfev += 1
        h = step * factor
        steps += 1
        events(model, t, y, g_new)
        stop, at, n_log, evaluations = _events_in(model, t_old, y_old, f_old, t - t_old, direction, terminal, g_prev,
                                                 g_new, work, k, y_new, log_e, log_t, log_y, n_log)
        nfev += evaluations
        if stop >= 0:
            t = t_old + at
            y[:] = y_new
        if n_hist < hist_t.size:
            hist_t[n_hist] = t
            hist_y[n_hist, :] = y
        n_hist += 1
        if stop >= 0:
            return stop, t, y, h, n_hist, n_log, steps, nfev
        g_prev[:] = g_new
    return T_END, t, y, h, n_hist, n_log, steps, nfev
