"""The integrator on problems with closed-form solutions."""
import math

import numpy as np
import pytest

from rocket_sim.core.rkf45 import Event, RKF45, integrate


def exponential(t, y):
    return y


def oscillator(t, y):
    return np.array([y[1], -y[0]])


@pytest.mark.parametrize("fun, y0, t_end, exact", [
    (exponential, [1.0], 5.0, lambda t: np.array([math.exp(t)])),
    (oscillator, [0.0, 1.0], 20.0, lambda t: np.array([math.sin(t), math.cos(t)])),
])
def test_global_error_scales_with_tolerance(fun, y0, t_end, exact):
    tolerances = [1e-4, 1e-6, 1e-8, 1e-10]
    errors = []
    for tol in tolerances:
        sol = integrate(fun, 0.0, y0, t_end, rtol=tol, atol=tol)
        assert sol.t[-1] == t_end
        errors.append(np.max(np.abs(sol.y[-1] - exact(t_end)) / np.maximum(1.0, np.abs(exact(t_end)))))
    slope = np.polyfit(np.log10(tolerances), np.log10(errors), 1)[0]
    # Error-per-step control makes the global error proportional to the tolerance, near enough.
    assert 0.7 < slope < 1.2
    assert all(e < 100 * tol for e, tol in zip(errors, tolerances))


def test_fifth_order_convergence_at_fixed_step():
    """Halving a fixed step reduces the one-step error 32-fold for a fifth-order method."""
    solver = RKF45(exponential, 0.0, [1.0], first_step=0.1)
    errs = [abs(solver.trial(0.0, np.array([1.0]), np.array([1.0]), h)[0][0] - math.exp(h)) for h in (0.2, 0.1)]
    assert errs[0] / errs[1] == pytest.approx(64, rel=0.15)  # local error O(h^6)


def test_event_is_located_to_closed_form_time():
    sol = integrate(exponential, 0.0, [1.0], 10.0, [Event("e_squared", lambda t, y: y[0] - math.e**2)], rtol=1e-8,
                    atol=1e-8)
    assert sol.status == "e_squared"
    assert abs(sol.t[-1] - 2.0) < 1e-6
    assert sol.y[-1, 0] == pytest.approx(math.e**2, rel=1e-12)  # on the numerical solution's crossing
    zero = Event("sin_down", lambda t, y: y[0], terminal=True, direction=-1)
    sol = integrate(oscillator, 0.0, [0.0, 1.0], 10.0, [zero], rtol=1e-8, atol=1e-8)
    assert abs(sol.t[-1] - math.pi) < 1e-6
    assert sol.y[-1, 1] == pytest.approx(-1.0, abs=1e-7)


def test_non_terminal_events_are_recorded_and_direction_respected():
    up = Event("up", lambda t, y: y[0], terminal=False, direction=1)
    sol = integrate(oscillator, 0.0, [0.0, 1.0], 4 * math.pi + 0.1, [up], rtol=1e-9, atol=1e-9)
    times = [rec.t for rec in sol.events]
    np.testing.assert_allclose(times, [2 * math.pi, 4 * math.pi], atol=1e-7)
    assert sol.status == "t_end"


def test_projection_is_applied_to_each_accepted_step():
    sol = integrate(lambda t, y: np.array([1.0, 1.0]), 0.0, [0.6, 0.8], 1.0,
                    project=lambda y: y / np.linalg.norm(y), rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(sol.y, axis=1), 1.0, atol=1e-15)


def test_bad_tolerances_are_refused():
    with pytest.raises(ValueError, match="tolerances must be positive"):
        RKF45(exponential, 0.0, [1.0], rtol=0.0)
