"""The integrator on problems with closed-form solutions."""
import math

import numpy as np
import pytest

from rocket_sim.core.batch_rkf45 import BatchEvent, integrate_batch
from rocket_sim.core.rkf45 import RKF45, Event, integrate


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


def batch_oscillators(omega):
    """y'' = -omega_i^2 y, one row per frequency; y = [x, v]."""
    def fun(t, y, rows):
        return np.stack([y[:, 1], -omega[rows] ** 2 * y[:, 0]], axis=1)
    return fun


def test_batch_rows_follow_their_own_steps_to_the_closed_form():
    omega = np.array([0.5, 1.0, 3.0, 7.0])
    y0 = np.tile([1.0, 0.0], (4, 1))
    sol = integrate_batch(batch_oscillators(omega), np.zeros(4), y0, 6.0, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(sol.y[:, 0], np.cos(omega * 6.0), atol=1e-7)
    np.testing.assert_allclose(sol.t, 6.0)
    assert list(sol.status) == [-1] * 4
    assert np.all(np.diff(sol.nsteps) > 0)  # the faster a row turns, the more steps it takes
    # A row alone takes exactly the steps it takes among others.
    alone = integrate_batch(batch_oscillators(omega[2:3]), np.zeros(1), y0[:1], 6.0, rtol=1e-9, atol=1e-9)
    assert alone.y[0, 0] == sol.y[2, 0] and alone.nsteps[0] == sol.nsteps[2]


def test_batch_events_reset_rows_at_the_closed_form_times():
    # Balls dropped from different heights, bouncing with restitution e until the third impact. The
    # motion is a polynomial the method integrates exactly, so its steps would grow without bound:
    # max_step keeps any step from holding a whole bounce.
    g, e, heights = 9.81, 0.6, np.array([1.0, 5.0, 20.0])
    bounces = np.zeros(3, dtype=int)

    def fall(t, y, rows):
        return np.stack([y[:, 1], np.full(rows.size, -g)], axis=1)

    def bounce(k, rows, t, y):
        bounces[rows] += 1
        y = y.copy()
        y[:, 1] *= -e
        return y, bounces[rows] < 3

    floor = BatchEvent("floor", lambda t, y, rows: y[:, 0], direction=-1)
    y0 = np.stack([heights, np.zeros(3)], axis=1)
    sol = integrate_batch(fall, np.zeros(3), y0, 100.0, [floor], rtol=1e-8, atol=1e-8, max_step=0.1,
                          on_event=bounce)
    t1 = np.sqrt(2 * heights / g)
    v1 = g * t1
    expected = t1 + 2 * e * v1 / g + 2 * e**2 * v1 / g
    np.testing.assert_allclose(sol.t, expected, rtol=1e-8)
    assert list(sol.status) == [0, 0, 0] and list(bounces) == [3, 3, 3]
    # Each row ends at its third impact, in the state on_event returned.
    np.testing.assert_allclose(sol.y[:, 0], 0.0, atol=1e-9)
    np.testing.assert_allclose(sol.y[:, 1], e**3 * v1, rtol=1e-7)


def test_batch_event_armed_again_right_after_its_reset_is_not_missed():
    # A falling body crossing thresholds 1 m apart, each reset arming the next one: the step size
    # carried over the reset spans the next crossing, which must still be found, at its closed-form time.
    g, top = 9.81, 120.0
    threshold = np.array([100.0])
    times = []

    def next_threshold(k, rows, t, y):
        times.append(float(t[0]))
        threshold[rows] -= 1.0
        return y, threshold[rows] > 95.0

    def fall(t, y, rows):
        return np.stack([y[:, 1], np.full(rows.size, -g)], axis=1)

    crossing = BatchEvent("threshold", lambda t, y, rows: y[:, 0] - threshold[rows], direction=-1)
    integrate_batch(fall, np.zeros(1), np.array([[top, 0.0]]), 100.0, [crossing], rtol=1e-9, atol=1e-9,
                    on_event=next_threshold)
    np.testing.assert_allclose(times, np.sqrt(2 * (top - np.array([100.0, 99, 98, 97, 96])) / g), rtol=1e-8)
