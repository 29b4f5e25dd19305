"""The compiled integrator on problems with closed-form solutions, through models of its own (named
tuples with rhs, events and project overloaded, as a rocket's are)."""
import math
from collections import namedtuple

import numpy as np
import pytest
from numba import types
from numba.extending import overload

from rocket_sim.core import rkf45

Growth = namedtuple("Growth", ["rate", "level"])
"""y' = rate y; one event, y - level."""
Oscillator = namedtuple("Oscillator", ["omega", "still"])
"""x'' = -omega^2 x on (x, v), followed by ``still`` components that do not move; event: x."""
Drift = namedtuple("Drift", ["unit"])
"""y' = (1, 1) projected onto the unit circle."""


def _is(model, kind):
    return isinstance(model, types.BaseNamedTuple) and model.instance_class is kind


@overload(rkf45.rhs)
def _rhs(model, t, y, dy):
    if _is(model, Growth):
        def impl(model, t, y, dy):
            dy[0] = model.rate[0] * y[0]
        return impl
    if _is(model, Oscillator):
        def impl(model, t, y, dy):
            dy[:] = 0.0
            dy[0], dy[1] = y[1], -model.omega[0] ** 2 * y[0]
        return impl
    if _is(model, Drift):
        def impl(model, t, y, dy):
            dy[:] = 1.0
        return impl


@overload(rkf45.events)
def _events(model, t, y, g):
    if _is(model, Growth):
        def impl(model, t, y, g):
            g[0] = y[0] - model.level[0]
        return impl
    if _is(model, Oscillator) or _is(model, Drift):
        def impl(model, t, y, g):
            g[0] = y[0]
        return impl


@overload(rkf45.project)
def _project(model, y):
    if _is(model, Drift):
        def impl(model, y):
            y /= np.sqrt(np.sum(y * y))
        return impl
    if _is(model, Growth) or _is(model, Oscillator):
        def impl(model, y):
            pass
        return impl


@overload(rkf45.breakpoint)
def _breakpoint(model, t):
    if _is(model, Growth) or _is(model, Oscillator) or _is(model, Drift):
        def impl(model, t):
            return np.inf
        return impl


def solve(model, y0, t_end, tol, direction=None, terminal=True, max_steps=100000, first_step=0.0, max_step=np.inf):
    """Integrate; ``direction`` None leaves the model's event unarmed (the kernel's direction 2)."""
    direction = 2 if direction is None else direction
    y0 = np.asarray(y0, float)
    hist_t, hist_y = np.zeros(max_steps + 1), np.zeros((max_steps + 1, y0.size))
    log_e, log_t, log_y = np.zeros(16, dtype=np.int64), np.zeros(16), np.zeros((16, y0.size))
    status, t, y, _, n_hist, n_log, steps, _ = rkf45.integrate(
        model, 0.0, y0, t_end, first_step, tol, tol, max_step, max_steps, np.array([direction], dtype=np.int64),
        np.array([terminal]), rkf45.work_arrays(y0.size, 1), hist_t, hist_y, 0, log_e, log_t, log_y, 0)
    return status, t, y, hist_t[:n_hist], hist_y[:n_hist], [(log_e[k], log_t[k], log_y[k]) for k in range(n_log)], steps


def growth(rate=1.0, level=math.inf):
    return Growth(np.array([rate]), np.array([level]))


def oscillator(still=0):
    return Oscillator(np.array([1.0]), still)


@pytest.mark.parametrize("model, y0, t_end, exact", [
    (growth(), [1.0], 5.0, lambda t: np.array([math.exp(t)])),
    (oscillator(), [0.0, 1.0], 20.0, lambda t: np.array([math.sin(t), math.cos(t)])),
])
def test_global_error_scales_with_tolerance(model, y0, t_end, exact):
    tolerances = [1e-4, 1e-6, 1e-8, 1e-10]
    errors = []
    for tol in tolerances:
        status, t, y, *_ = solve(model, y0, t_end, tol)
        assert status == rkf45.T_END and t == t_end
        errors.append(np.max(np.abs(y - exact(t_end)) / np.maximum(1.0, np.abs(exact(t_end)))))
    slope = np.polyfit(np.log10(tolerances), np.log10(errors), 1)[0]
    # Error-per-step control makes the global error proportional to the tolerance, near enough.
    assert 0.7 < slope < 1.2
    assert all(e < 100 * tol for e, tol in zip(errors, tolerances))


def test_fifth_order_convergence_at_fixed_step():
    """Halving a fixed step reduces the one-step error 64-fold: local error O(h^6)."""
    model, y = growth(), np.array([1.0])
    k, y_new = np.zeros((6, 1)), np.zeros(1)
    errs = []
    for h in (0.2, 0.1):
        rkf45.trial(model, 0.0, y, np.array([1.0]), h, k, y_new)
        errs.append(abs(y_new[0] - math.exp(h)))
    assert errs[0] / errs[1] == pytest.approx(64, rel=0.15)


def test_every_component_is_held_to_the_tolerance():
    # One moving component among a hundred still ones: an RMS norm would let its error grow ten-fold.
    for still in (0, 98):
        _, _, y, *_ = solve(oscillator(), np.r_[0.0, 1.0, np.zeros(still)], 20.0, 1e-6)
        assert abs(y[0] - math.sin(20.0)) < 2e-5


def test_event_is_located_to_closed_form_time():
    status, t, y, *_ = solve(growth(level=math.e**2), [1.0], 10.0, 1e-8, direction=0)
    assert status == 0 and abs(t - 2.0) < 1e-6
    assert y[0] == pytest.approx(math.e**2, rel=1e-9)  # on the numerical solution's crossing
    status, t, y, *_ = solve(oscillator(), [0.0, 1.0], 10.0, 1e-8, direction=-1)
    assert status == 0 and abs(t - math.pi) < 1e-6
    assert y[1] == pytest.approx(-1.0, abs=1e-7)


def test_non_terminal_events_are_recorded_and_direction_respected():
    status, t, y, _, _, log, _ = solve(oscillator(), [0.0, 1.0], 4 * math.pi + 0.1, 1e-9, direction=1, terminal=False)
    np.testing.assert_allclose([rec[1] for rec in log], [2 * math.pi, 4 * math.pi], atol=1e-7)
    assert status == rkf45.T_END


def test_projection_is_applied_to_each_accepted_step():
    *_, hist_y, _, _ = solve(Drift(1.0), [0.6, 0.8], 1.0, 1e-8)
    np.testing.assert_allclose(np.linalg.norm(hist_y, axis=1), 1.0, atol=1e-15)


def test_the_step_budget_ends_an_integration_that_would_not():
    status, t, *_, steps = solve(growth(rate=0.0), [1.0], 1e9, 1e-8, max_steps=50, max_step=1.0)
    assert status == rkf45.BUDGET and steps == 50 and t < 50.0  # the first steps grow from the initial one
