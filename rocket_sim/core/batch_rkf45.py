"""Runge-Kutta-Fehlberg 4(5) over a batch of independent systems, each with its own time, step size
and events: the same method, error norm and step control as rocket_sim.core.rkf45, row by row.

The derivative takes the rows it is asked about: f(t (k,), y (k, m), rows (k,)) -> (k, m), so a model
can hold per-row parameters. Events are vectorised the same way, g(t, y, rows) -> (k,), and every
event is terminal: it stops its row, or resets it through ``on_event`` (a hybrid system's switch).
A crossing is located on the step's cubic Hermite interpolant (Illinois regula falsi); the row then
retakes the step with the located size, among the other rows of the next pass, so events cost no
evaluations of their own.

Every number a row computes depends on that row alone (no BLAS reductions, whose rounding varies with
the batch's length), so a system gives the same result in any batch.
"""
from dataclasses import dataclass

import numpy as np

from rocket_sim.core.rkf45 import B5, ERROR_EXPONENT, MAX_FACTOR, MIN_FACTOR, SAFETY, A, C, E, hermite


def _combine(weights, k):
    """sum_j weights[j] k[j], term by term: a BLAS product's rounding would depend on the batch's
    length, and the same flight must give the same numbers in any batch."""
    total = None
    for w, kj in zip(weights, k):
        if w:
            total = w * kj if total is None else total + w * kj
    return total


def _rms(x):
    """RMS of each row of x (k, m), summed column by column for the same reason."""
    total = x[:, 0] * x[:, 0]
    for j in range(1, x.shape[1]):
        total += x[:, j] * x[:, j]
    return np.sqrt(total / x.shape[1])


@dataclass
class BatchEvent:
    """A terminal zero crossing of ``fun``; direction > 0 only from negative to positive, < 0 only the
    other way. ``fun`` may return NaN for rows it does not apply to."""
    name: str
    fun: callable
    direction: int = 0

    def crossed(self, g0, g1):
        up = (g0 < 0.0) & (g1 >= 0.0)
        down = (g0 > 0.0) & (g1 <= 0.0)
        if self.direction > 0:
            return up
        if self.direction < 0:
            return down
        return up | down


@dataclass
class BatchSolution:
    """Final time and state of every row; ``status`` holds the index of the event that stopped the
    row, -1 for t_end, -2 for an integration failure. ``nsteps`` counts accepted steps, ``nfev``
    the derivative evaluations of all rows."""
    t: np.ndarray
    y: np.ndarray
    status: np.ndarray
    nsteps: np.ndarray
    nfev: int


class BatchRKF45:
    """The method as data: derivative, tolerances and the count of row evaluations; the step loop is
    integrate_batch."""

    def __init__(self, fun, rtol=1e-6, atol=1e-6):
        self.fun, self.rtol, self.atol = fun, rtol, atol
        self.nfev = 0

    def _eval(self, t, y, rows):
        self.nfev += rows.size
        return self.fun(t, y, rows)

    def trial(self, t, y, f, h, rows):
        """One Fehlberg step of sizes h (k,) for ``rows``: (y_new (k, m), error norm (k,))."""
        k = [f]
        hc = h[:, None]
        for i in range(1, 6):
            k.append(self._eval(t + C[i] * h, y + hc * _combine(A[i, :i], k), rows))
        y_new = y + hc * _combine(B5, k)
        scale = self.atol + self.rtol * np.maximum(np.abs(y), np.abs(y_new))
        err = hc * _combine(E, k) / scale
        return y_new, _rms(err)

    def initial_step(self, t, y, f, rows):
        scale = self.atol + self.rtol * np.abs(y)
        d0 = _rms(y / scale)
        d1 = _rms(f / scale)
        h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / np.maximum(d1, 1e-300))
        f1 = self._eval(t + h0, y + h0[:, None] * f, rows)
        d2 = _rms((f1 - f) / scale) / h0
        dm = np.maximum(d1, d2)
        h1 = np.where(dm <= 1e-15, np.maximum(1e-6, h0 * 1e-3), (0.01 / np.maximum(dm, 1e-300)) ** 0.2)
        return np.minimum(100 * h0, h1)

    @staticmethod
    def locate(event, t0, y0, f0, y1, f1, h, g0, g1, rows, tol, iterations=50):
        """Step sizes in (0, h] at which ``event`` crosses zero, per row: the Illinois variant of regula
        falsi on the cubic Hermite interpolant of the step (y0, f0, y1, f1), so locating costs event
        evaluations only; the caller then takes a real step of the located size."""
        lo, hi = np.zeros_like(h), h.copy()
        glo, ghi = g0.copy(), g1.copy()
        side = np.zeros(h.shape, dtype=int)
        x = hi.copy()
        for _ in range(iterations):
            denom = ghi - glo
            x_new = np.where(denom != 0, hi - ghi * (hi - lo) / np.where(denom != 0, denom, 1.0), 0.5 * (lo + hi))
            done = np.abs(x_new - x) < tol
            x = x_new
            if done.all():
                break
            gx = event.fun(t0 + x, hermite(y0, f0, y1, f1, h[:, None], (x / h)[:, None]), rows)
            low_side = np.sign(gx) == np.sign(glo)
            lo, glo = np.where(low_side, x, lo), np.where(low_side, gx, glo)
            ghi = np.where(low_side & (side == 1), 0.5 * ghi, ghi)
            hi, ghi = np.where(low_side, hi, x), np.where(low_side, ghi, gx)
            glo = np.where(~low_side & (side == -1), 0.5 * glo, glo)
            side = np.where(low_side, 1, -1)
        return np.clip(x, 1e-15, h)


def integrate_batch(fun, t0, y0, t_end, events=(), rtol=1e-6, atol=1e-6, max_step=np.inf, project=None,
                    event_tol=1e-9, on_event=None):
    """Integrate every row of y0 (n, m) from t0 (n,) until its first event or t_end (n,).

    ``on_event(k, rows, t, y) -> (y, keep)``, if given, is called when event k stops ``rows`` at
    (t, y): rows with ``keep`` continue from the returned state with the step size they had before
    the event, watching all events from the new state on; the others stop, in the returned state.
    Rows are passed to ``fun`` and the events as indices 0..n-1.
    """
    solver = BatchRKF45(fun, rtol, atol)
    n = y0.shape[0]
    t = np.array(t0, dtype=float).copy()
    t_end = np.broadcast_to(np.asarray(t_end, dtype=float), (n,)).copy()
    y = np.array(y0, dtype=float).copy()
    status = np.full(n, -1)
    nsteps = np.zeros(n, dtype=int)
    active = t < t_end
    f = np.zeros_like(y)
    g = np.full((len(events), n), np.nan)
    h = np.full(n, np.nan)  # NaN: no step size yet
    target = np.full(n, -1)  # the event a row's next step is sized to reach
    resume = np.zeros(n)  # the step size to go on with after that event
    fresh = active.copy()  # rows at a start or a reset, waiting for their derivative
    while active.any():
        idx = np.flatnonzero(active & ~fresh)
        hh = np.minimum(np.minimum(h[idx], max_step), t_end[idx] - t[idx])
        y_new, err = solver.trial(t[idx], y[idx], f[idx], hh, idx) if idx.size else (y[:0], t[:0])
        finite = np.all(np.isfinite(y_new), axis=1) & np.isfinite(err)
        ok = finite & (err <= 1.0)
        with np.errstate(divide="ignore"):
            factor = np.where(err == 0, MAX_FACTOR, np.clip(SAFETY * err**ERROR_EXPONENT, MIN_FACTOR, MAX_FACTOR))
        h[idx] = hh * np.where(finite, factor, MIN_FACTOR)
        target[idx[~ok]] = -1
        dead = idx[(~ok) & (h[idx] < 1e-12 * np.maximum(1.0, np.abs(t[idx])))]
        status[dead], active[dead] = -2, False
        acc, ha, ya = idx[ok], hh[ok], y_new[ok]
        if project and acc.size:
            ya = project(ya)
        ta = np.where(ha < t_end[acc] - t[acc], t[acc] + ha, t_end[acc])
        arrived = target[acc] >= 0
        moving, tm, ym, hm = acc[~arrived], ta[~arrived], ya[~arrived], ha[~arrived]

        # One evaluation serves the moved rows' step ends and the fresh rows' starts.
        due = np.flatnonzero(fresh)
        fm = f[:0]
        if moving.size or due.size:
            f_all = solver._eval(np.concatenate([tm, t[due]]), np.concatenate([ym, y[due]]),
                                 np.concatenate([moving, due]))
            fm, f[due] = f_all[:moving.size], f_all[moving.size:]
        new = due[np.isnan(h[due])]
        if new.size:
            h[new] = np.minimum(solver.initial_step(t[new], y[new], f[new], new), max_step)
        for k, ev in enumerate(events):
            g[k, due] = ev.fun(t[due], y[due], due)
        fresh[due] = False

        first_time = np.full(moving.size, np.inf)
        first_event = np.full(moving.size, -1)
        g_new = np.empty((len(events), moving.size))
        for k, ev in enumerate(events):
            g_new[k] = ev.fun(tm, ym, moving)
            hit = np.flatnonzero(ev.crossed(g[k, moving], g_new[k]))
            if hit.size:
                src = moving[hit]
                h_star = solver.locate(ev, t[src], y[src], f[src], ym[hit], fm[hit], hm[hit], g[k, src],
                                       g_new[k, hit], src, event_tol)
                earlier = h_star < first_time[hit]
                first_time[hit[earlier]], first_event[hit[earlier]] = h_star[earlier], k
        # A row that crossed an event stays where it was and retakes the step, sized to reach it.
        crossing = first_event >= 0
        back = moving[crossing]
        resume[back], h[back], target[back] = h[back], first_time[crossing], first_event[crossing]
        go = moving[~crossing]
        t[go], y[go], f[go] = tm[~crossing], ym[~crossing], fm[~crossing]
        g[:, go] = g_new[:, ~crossing]
        active[go] = t[go] < t_end[go]

        stop = acc[arrived]
        nsteps[go] += 1
        nsteps[stop] += 1
        if stop.size:
            t[stop], y[stop] = ta[arrived], ya[arrived]
            kinds = target[stop]
            status[stop], active[stop], target[stop] = kinds, False, -1
            for k in np.unique(kinds) if on_event is not None else ():
                hit = stop[kinds == k]
                y[hit], keep = on_event(int(k), hit, t[hit], y[hit])
                again = hit[keep & (t[hit] < t_end[hit])]
                status[again], active[again], fresh[again], h[again] = -1, True, True, resume[again]
    return BatchSolution(t, y, status, nsteps, solver.nfev)
