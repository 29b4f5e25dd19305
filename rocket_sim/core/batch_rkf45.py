"""Runge-Kutta-Fehlberg 4(5) over a batch of independent systems, each with its own time, step size
and events: the same method, error norm and step control as rocket_sim.core.rkf45, row by row, so a
system integrated in a batch follows the steps it would take alone.

The derivative takes the rows it is asked about: f(t (k,), y (k, m), rows (k,)) -> (k, m), so a model
can hold per-row parameters. Events are vectorised the same way: g(t, y, rows) -> (k,). Crossings are
located on the step's cubic Hermite interpolant (Illinois regula falsi), then reached by a real
Fehlberg step of the located size.
"""
from dataclasses import dataclass

import numpy as np

from rocket_sim.core.rkf45 import A, B5, C, E, ERROR_EXPONENT, MAX_FACTOR, MIN_FACTOR, SAFETY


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
    name: str
    fun: callable
    terminal: bool = True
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
    """Final (or terminal-event) time and state of every row; ``status`` holds the index of the
    terminal event that stopped the row, -1 for t_end, -2 for an integration failure.
    ``records`` lists the non-terminal events as (event index, rows, times, states)."""
    t: np.ndarray
    y: np.ndarray
    status: np.ndarray
    records: list
    nsteps: np.ndarray
    nfev: int
    rows: np.ndarray = None


class BatchRKF45:
    def __init__(self, fun, rtol=1e-6, atol=1e-6, max_step=np.inf, project=None):
        self.fun, self.rtol, self.atol, self.max_step, self.project = fun, rtol, atol, max_step, project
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
            th = (x / h)[:, None]
            h00, h10, h01, h11 = 2 * th**3 - 3 * th**2 + 1, th**3 - 2 * th**2 + th, -2 * th**3 + 3 * th**2, th**3 - th**2
            y_mid = h00 * y0 + h10 * h[:, None] * f0 + h01 * y1 + h11 * h[:, None] * f1
            gx = event.fun(t0 + x, y_mid, rows)
            low_side = np.sign(gx) == np.sign(glo)
            lo, glo = np.where(low_side, x, lo), np.where(low_side, gx, glo)
            ghi = np.where(low_side & (side == 1), 0.5 * ghi, ghi)
            hi, ghi = np.where(low_side, hi, x), np.where(low_side, ghi, gx)
            glo = np.where(~low_side & (side == -1), 0.5 * glo, glo)
            side = np.where(low_side, 1, -1)
        return np.clip(x, 1e-15, h)


def integrate_batch(fun, t0, y0, t_end, events=(), rtol=1e-6, atol=1e-6, max_step=np.inf, project=None,
                    event_tol=1e-9, rows=None, on_event=None):
    """Integrate every row of y0 (n, m) from t0 (n,) until its first terminal event or t_end (n,).

    ``rows`` (n,) are the indices passed to ``fun`` and the events (default 0..n-1). An event function
    may return NaN for rows it does not apply to. ``on_event(k, ids, t, y) -> (ids, t, y, keep)``, if
    given, is called when terminal event k stops the rows with indices ``ids`` at (t, y): rows with
    ``keep`` continue from the returned time and state, under the returned indices, with a fresh step
    size (a hybrid system's reset, or a slot handed to a new system); the others stop.
    """
    solver = BatchRKF45(fun, rtol, atol, max_step, project)
    n = y0.shape[0]
    rows = np.arange(n) if rows is None else np.array(rows)
    t = np.array(t0, dtype=float).copy()
    t_end = np.broadcast_to(np.asarray(t_end, dtype=float), (n,)).copy()
    y = np.array(y0, dtype=float).copy()
    status = np.full(n, -1)
    nsteps = np.zeros(n, dtype=int)
    records = []
    active = t < t_end
    if not active.any():
        return BatchSolution(t, y, status, records, nsteps, 0, rows)
    f = np.empty_like(y)
    f[active] = solver._eval(t[active], y[active], rows[active])
    h = np.zeros(n)
    h[active] = np.minimum(solver.initial_step(t[active], y[active], f[active], rows[active]), max_step)
    g_prev = [np.zeros(n) for _ in events]
    for k, ev in enumerate(events):
        g_prev[k][active] = ev.fun(t[active], y[active], rows[active])
    while active.any():
        idx = np.flatnonzero(active)
        hh = np.minimum(np.minimum(h[idx], max_step), t_end[idx] - t[idx])
        y_new, err = solver.trial(t[idx], y[idx], f[idx], hh, rows[idx])
        finite = np.all(np.isfinite(y_new), axis=1) & np.isfinite(err)
        ok = finite & (err <= 1.0)
        with np.errstate(divide="ignore"):
            factor = np.where(err == 0, MAX_FACTOR, np.clip(SAFETY * err**ERROR_EXPONENT, MIN_FACTOR, MAX_FACTOR))
        factor = np.where(finite, factor, MIN_FACTOR)
        h[idx] = hh * factor
        dead = idx[(~ok) & (h[idx] < 1e-12 * np.maximum(1.0, np.abs(t[idx])))]
        status[dead], active[dead] = -2, False
        acc = idx[ok]
        if acc.size == 0:
            continue
        ha = hh[ok]
        ya = y_new[ok]
        if project:
            ya = project(ya)
        ta = np.where(ha < t_end[acc] - t[acc], t[acc] + ha, t_end[acc])
        nsteps[acc] += 1
        fa = solver._eval(ta, ya, rows[acc])
        first_time = np.full(acc.size, np.inf)
        first_event = np.full(acc.size, -1)
        g_new = []
        for k, ev in enumerate(events):
            gk = ev.fun(ta, ya, rows[acc])
            g_new.append(gk)
            hit = ev.crossed(g_prev[k][acc], gk)
            if not hit.any():
                continue
            sel = np.flatnonzero(hit)
            src = acc[sel]
            h_star = solver.locate(ev, t[src], y[src], f[src], ya[sel], fa[sel], ha[sel], g_prev[k][src], gk[sel],
                                   rows[src], event_tol)
            if ev.terminal:
                earlier = h_star < first_time[sel]
                first_time[sel[earlier]] = h_star[earlier]
                first_event[sel[earlier]] = k
            else:
                y_star = solver.trial(t[src], y[src], f[src], h_star, rows[src])[0]
                records.append((k, rows[src].copy(), t[src] + h_star, project(y_star) if project else y_star))
        stopped = first_event >= 0
        if stopped.any():
            sel = np.flatnonzero(stopped)
            rows_s = acc[sel]
            y_star = solver.trial(t[rows_s], y[rows_s], f[rows_s], first_time[sel], rows[rows_s])[0]
            y[rows_s] = project(y_star) if project else y_star
            t[rows_s] = t[rows_s] + first_time[sel]
            status[rows_s] = first_event[sel]
            active[rows_s] = False
            if on_event is not None:
                for k in np.unique(first_event[sel]):
                    hit = rows_s[first_event[sel] == k]
                    rows[hit], t[hit], y[hit], keep = on_event(int(k), rows[hit], t[hit], y[hit])
                    again = hit[keep & (t[hit] < t_end[hit])]
                    if again.size:
                        status[again], active[again] = -1, True
                        f[again] = solver._eval(t[again], y[again], rows[again])
                        h[again] = np.minimum(solver.initial_step(t[again], y[again], f[again], rows[again]), max_step)
                        for j, ev in enumerate(events):
                            g_prev[j][again] = ev.fun(t[again], y[again], rows[again])
        go = acc[~stopped]
        if go.size:
            t[go], y[go], f[go] = ta[~stopped], ya[~stopped], fa[~stopped]
            for k in range(len(events)):
                g_prev[k][go] = g_new[k][~stopped]
            active[go] = t[go] < t_end[go]
    return BatchSolution(t, y, status, records, nsteps, solver.nfev, rows)
