"""Rocket and parachute dynamics against closed forms and conservation laws.

The compiled models are integrated here by scipy's DOP853, an integrator independent of the project's.
"""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import G0, constant_gravity, rocket, still_mass, uniform_air, vacuum
from fluids.atmosphere import ATMOSPHERE_1976
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from rocket_sim.core import quaternion as quat
from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.core.motor import DryMass, Motor, mass_properties
from rocket_sim.core.parachute_model import ParachuteModel
from rocket_sim.core.rocket import FlightConfig, Integration, LaunchTower
from rocket_sim.core.rocket_model import RocketModel, attitude
from rocket_sim.flight.scenarios import fly

UPRIGHT = np.array([1.0, 0.0, 0.0, 0.0])


def tilted(angle, axis=(0.0, 1.0, 0.0)):
    """Quaternion of a rotation by ``angle`` about ``axis``."""
    return np.r_[math.cos(angle / 2), math.sin(angle / 2) * np.asarray(axis)]


def integrate(model, t0, y0, t_end, events=(), rtol=1e-10, atol=1e-10, max_step=np.inf):
    sol = solve_ivp(model, (t0, t_end), y0, method="DOP853", rtol=rtol, atol=atol, max_step=max_step, events=events)
    return SimpleNamespace(t=sol.t, y=sol.y.T)


def fly_model(model, y0, t_end, events=(), rtol=1e-10, atol=1e-10, max_step=0.1):
    return integrate(model, 0.0, y0, t_end, events, rtol=rtol, atol=atol, max_step=max_step)


def ground(t, y):
    return y[2]


ground.terminal, ground.direction = True, -1


def test_vacuum_coast_is_the_closed_form_parabola():
    model = RocketModel(rocket(), vacuum(), gravity=constant_gravity)
    v0 = np.array([30.0, -20.0, 150.0])
    y0 = model.state([0.0, 0.0, 0.0], tilted(0.3), v0, [0.2, -0.1, 1.0])
    sol = fly_model(model, y0, 25.0)
    t = sol.t[:, None]
    expected = v0 * t + np.array([0.0, 0.0, -0.5 * G0]) * t**2
    error = np.linalg.norm(sol.y[:, 0:3] - expected, axis=1)
    scale = np.linalg.norm(expected, axis=1)
    assert np.max(error[1:] / scale[1:]) < 1e-6


def test_parachute_descent_rate_converges_to_terminal_velocity():
    air = Atmosphere(0.0)
    mass, c_d, area = 4.0, 1.4, 1.2
    model = ParachuteModel(mass, c_d * area, air)
    y0 = model.state([0.0, 0.0, 1500.0], [0.0, 0.0, -40.0])
    sol = integrate(model, 0.0, y0, 1000.0, [ground], rtol=1e-9, atol=1e-9)
    settled = sol.y[:, 2] < 1000.0
    z, vz = sol.y[settled, 2], sol.y[settled, 5] / mass
    # Independent truth: density from the library, g from Newton's law of gravitation.
    rho = np.array([ATMOSPHERE_1976(float(h)).rho for h in z])
    g = 6.673e-11 * 5.974e24 / (6378100.0 + z) ** 2
    terminal = np.sqrt(2 * mass * g / (rho * c_d * area))
    assert np.max(np.abs(-vz / terminal - 1)) < 0.005


def test_torque_free_tumbling_conserves_energy_and_follows_euler_equations():
    inertia = np.array([1.0, 2.0, 3.0])
    config = rocket(mass_properties=still_mass(i_xx=1.0, i_yy=2.0, i_zz=3.0), c_n_alpha=0.0)
    model = RocketModel(config, vacuum(), gravity=constant_gravity)
    q0 = quat.from_two_vectors((0, 0, 1), np.array([0.3, 0.4, 0.866]) / np.linalg.norm([0.3, 0.4, 0.866]))
    r0 = np.array(quat.rotation_matrix(*q0)).reshape(3, 3)
    w_body0 = np.array([0.5, 0.3, 1.2])
    y0 = model.state([0, 0, 0], q0, [0, 0, 50.0], r0 @ w_body0)
    sol = integrate(model, 0.0, y0, 60.0, rtol=1e-12, atol=1e-12, max_step=0.05)  # no projection: |Q| drift shows

    def body_rates(y):
        r = np.array(quat.rotation_matrix(*attitude(y))).reshape(3, 3)
        return (r.T @ y[10:13]) / inertia

    def energy(y):
        w = body_rates(y)
        return 0.5 * np.dot(inertia * w, w)

    e = np.array([energy(y) for y in sol.y])
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8
    assert np.max(np.abs(np.linalg.norm(sol.y[:, 3:7], axis=1) - 1)) < 1e-9
    # World angular momentum is the state itself: check it too, for completeness of the claim.
    assert np.max(np.abs(sol.y[:, 10:13] - sol.y[0, 10:13])) < 1e-12
    # Independent truth: Euler's equations integrated by scipy's DOP853.
    euler = solve_ivp(lambda t, w: [(inertia[1] - inertia[2]) * w[1] * w[2] / inertia[0],
                                    (inertia[2] - inertia[0]) * w[2] * w[0] / inertia[1],
                                    (inertia[0] - inertia[1]) * w[0] * w[1] / inertia[2]],
                      (0, 60), w_body0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    for t, y in zip(sol.t[::25], sol.y[::25]):
        np.testing.assert_allclose(body_rates(y), euler.sol(t), atol=1e-6)


def test_rocket_equation_in_vacuum():
    """Thrust with mass burnt in proportion to impulse: dv = (I/m_p) ln(M0/M1) - g t_b exactly."""
    t = np.linspace(0.0, 3.0, 31)
    motor = Motor("test", t, 1000.0 - 200.0 * t, propellant_mass=1.2, total_mass=2.0, length=0.6, diameter=0.054)
    dry = DryMass(mass=4.0, x_cm=1.0, i_xx=1.5, i_zz=0.01)
    config = rocket(mass_properties=mass_properties(dry, motor, 1.8), thrust=motor.thrust_table())
    model = RocketModel(config, vacuum(), gravity=constant_gravity)
    y0 = model.state([0, 0, 0], UPRIGHT, [0, 0, 0], [0, 0, 0])
    burnout = motor.burn_time
    sol = fly_model(model, y0, burnout, max_step=0.05)
    m0, m1 = 6.0, 4.8
    expected = motor.total_impulse / motor.propellant_mass * math.log(m0 / m1) - G0 * burnout
    v_end = sol.y[-1, 9] / m1
    assert v_end == pytest.approx(expected, rel=1e-6)


def test_a_draining_tank_obeys_the_rocket_equation_and_its_mass_balance():
    """A liquid motor as a table: constant thrust F while the tank drains at a known rate mdot, its
    centre of mass moving aft. In vacuum, upright: M(t) = M0 - mdot t, and v = (F / mdot) ln(M0 / M(t))
    - g t, however the tank's mass moves inside the rocket."""
    from rocket_sim.core.motor import TabulatedMotor
    force, mdot, burn = 2000.0, 0.5, 4.0
    t = np.array([0.0, 2.0, burn])
    motor = TabulatedMotor("tank", t, np.full(3, force), 3.0 - mdot * t, np.array([0.3, 0.45, 0.6]),
                           np.array([0.12, 0.09, 0.06]), np.array([0.004, 0.003, 0.002]), length=0.8, diameter=0.1)
    dry = DryMass(mass=5.0, x_cm=1.0, i_xx=2.0, i_zz=0.02)
    table = mass_properties(dry, motor, 1.6)
    (m_mid, x_mid, *_), rates = table(1.0)
    assert m_mid == pytest.approx(8.0 - mdot) and rates[0] == pytest.approx(-mdot)
    assert x_mid == pytest.approx((5.0 * 1.0 + 2.5 * (1.6 + 0.375)) / 7.5)  # the tank's CM halfway to 0.45
    config = rocket(mass_properties=table, thrust=motor.thrust_table())
    model = RocketModel(config, vacuum(), gravity=constant_gravity)
    sol = fly_model(model, model.state([0, 0, 0], UPRIGHT, [0, 0, 0], [0, 0, 0]), burn, max_step=0.05)
    m_end = 8.0 - mdot * burn
    assert sol.y[-1, 9] / m_end == pytest.approx(force / mdot * math.log(8.0 / m_end) - G0 * burn, rel=1e-6)


def test_roll_damping_c_lp_decays_the_spin_as_its_closed_form():
    """No fin forcing, constant speed V along the axis in uniform air: I_zz p_dot = rho V A^2 c_lp p / pi
    (the moment 1/2 rho V^2 A d c_lp p d / (2 V), d^2 = 4 A / pi), so p = p0 exp(rho V A^2 c_lp t / (pi I_zz))."""
    rho, speed, c_lp, i_zz, p0 = 1.1, 150.0, -20.0, 0.01, 30.0
    config = rocket(mass_properties=still_mass(i_zz=i_zz), c_lp=c_lp)
    model = RocketModel(config, uniform_air(density=rho), gravity=lambda z: 0.0)
    y0 = model.state([0, 0, 1000.0], UPRIGHT, [0, 0, speed], [0, 0, p0])
    sol = fly_model(model, y0, 1.0, rtol=1e-10, atol=1e-10, max_step=0.01)
    area = config.geometry.a_rb
    p_end = sol.y[-1, 12] / i_zz
    assert p_end == pytest.approx(p0 * math.exp(rho * speed * area**2 * c_lp / (math.pi * i_zz)), rel=1e-6)
    assert p_end < p0 * 0.9  # it did damp


def _pitch_history(config, air, t_end, tilt=0.02, speed=100.0):
    model = RocketModel(config, air, gravity=lambda z: 0.0)
    y0 = model.state([0, 0, 1000.0], tilted(tilt), [0, 0, speed], [0, 0, 0])
    sol = fly_model(model, y0, t_end, rtol=1e-9, atol=1e-9, max_step=0.01)
    # Angle between the roll axis and the flight direction, signed in the x-z plane.
    r_a = np.array([np.array(quat.rotation_matrix(*q)).reshape(3, 3)[:, 2] for q in sol.y[:, 3:7]])
    v = sol.y[:, 7:10]
    angle = np.arctan2(r_a[:, 0], r_a[:, 2]) - np.arctan2(v[:, 0], v[:, 2])
    return sol.t, angle


def test_weathercocking_frequency_matches_small_angle_theory():
    c_n_alpha, x_cp, x_cm, i_yy, rho, speed = 12.0, 1.7, 1.2, 2.5, 1.1, 100.0
    config = rocket(mass_properties=still_mass(x_cm=x_cm, i_xx=i_yy), c_n_alpha=c_n_alpha, x_cp=x_cp)
    t, angle = _pitch_history(config, uniform_air(density=rho), 6.0, speed=speed)
    crossings = t[1:][np.diff(np.sign(angle)) != 0]
    period = 2 * np.mean(np.diff(crossings))
    q = 0.5 * rho * speed**2
    omega_n = math.sqrt(c_n_alpha * q * config.geometry.a_rb * (x_cp - x_cm) / i_yy)
    assert len(crossings) >= 8
    assert 2 * math.pi / period == pytest.approx(omega_n, rel=0.05)
    assert np.max(np.abs(angle)) <= 0.0201  # stable: never grows beyond the initial disturbance


def _decay_rate(t, angle):
    """sigma (1/s) of an oscillation |angle| ~ exp(-sigma t), from a fit to the logarithm of its peaks."""
    peaks = [i for i in range(1, len(angle) - 1) if abs(angle[i]) >= abs(angle[i - 1]) and abs(angle[i]) > abs(angle[i + 1])]
    assert len(peaks) >= 6
    return -np.polyfit(t[peaks], np.log(np.abs(angle[peaks])), 1)[0]


@pytest.mark.parametrize("c_mq", [0.0, -2000.0])
def test_weathercocking_damping_matches_small_angle_theory(c_mq):
    """The short-period mode with pitch damping: I theta'' = -K alpha - D theta', and the flight path
    turned by the normal force, alpha' = theta' - Z alpha. Its decay rate is (D / I + Z) / 2, with
    D = 1/2 rho V A C_N_alpha (X_cp - X_cm)^2 from the rate at the CP (eq. 13), plus the spread of the
    normal force -rho V A^2 c_mq / pi, and Z = q A C_N_alpha / (m V)."""
    c_n_alpha, x_cp, x_cm, i_yy, mass, rho, speed = 12.0, 1.7, 1.2, 2.5, 5.0, 1.1, 100.0
    config = rocket(mass_properties=still_mass(mass=mass, x_cm=x_cm, i_xx=i_yy), c_n_alpha=c_n_alpha, x_cp=x_cp,
                    c_mq=c_mq)
    t, angle = _pitch_history(config, uniform_air(density=rho), 6.0, speed=speed)
    area = config.geometry.a_rb
    damping = 0.5 * rho * speed * area * c_n_alpha * (x_cp - x_cm) ** 2 - rho * speed * area**2 * c_mq / math.pi
    turning = 0.5 * rho * speed**2 * area * c_n_alpha / (mass * speed)
    assert _decay_rate(t, angle) == pytest.approx((damping / i_yy + turning) / 2, rel=0.005)


def test_the_forces_do_not_depend_on_the_quaternion_norm():
    """The integrator's trial states carry |Q| != 1: the rocket they describe is the rotation Q / |Q|.
    (Eq. (2) applied as printed gave a tilted, rolling rocket an angle of attack of (|Q|^2 - 1) tilt.)"""
    model = RocketModel(rocket(c_r_slope=5.0, eta=0.02), uniform_air(wind=(5.0, -3.0, 0.0)))
    y = model.state([0, 0, 500.0], quat.from_two_vectors([0, 0, 1.0], [0.2, 0.1, 0.97] / np.linalg.norm([0.2, 0.1, 0.97])),
                    [20.0, 10.0, 150.0], [0.01, -0.02, 0.0])
    scaled = y.copy()
    scaled[3:7] *= 1.002
    unit, trial = model.forces(0.0, y), model.forces(0.0, scaled)
    assert unit.alpha > 0.01
    not_q = np.r_[0:3, 7:14]
    np.testing.assert_allclose(trial.dydt[not_q], unit.dydt[not_q], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(trial.aux, unit.aux, rtol=1e-12, atol=1e-15)


def test_cp_ahead_of_cm_diverges():
    config = rocket(mass_properties=still_mass(x_cm=1.2), c_n_alpha=12.0, x_cp=0.9)
    t, angle = _pitch_history(config, uniform_air(), 1.5)
    assert np.max(np.abs(angle)) > 0.5


def test_stable_rocket_turns_into_the_crosswind_after_the_tower():
    # Wind towards the west (blowing from the east): a stable rocket noses over towards the east.
    air = uniform_air(wind=(-6.0, 0.0, 0.0))
    t = np.linspace(0, 2.0, 21)
    motor = Motor("test", t, np.full(21, 400.0), propellant_mass=0.5, total_mass=1.0, length=0.5, diameter=0.054)
    config = rocket(mass_properties=mass_properties(DryMass(4.0, 1.1, 1.5, 0.01), motor, 1.9),
                    thrust=motor.thrust_table(), x_cp=1.7, c_a=0.4)
    integ = Integration(rtol=1e-8, atol=1e-8, max_step=0.05)
    result = fly(FlightConfig(config, tower=LaunchTower(length=3.0), integration=integ), air, gravity=constant_gravity)
    body = result.bodies["rocket"]
    assert body.segments[0].phase == "tower"
    flight = next(seg.solution for seg in body.segments if seg.phase == "powered")
    upto = flight.t <= 2.0
    r_a_east = [np.array(quat.rotation_matrix(*q)).reshape(3, 3)[0, 2] for q in flight.y[upto, 3:7]]
    assert r_a_east[-1] > 0.01
    assert flight.y[upto][-1, 0] > 0.0  # drifts upwind


def test_canted_fins_spin_up_until_fin_angle_of_attack_vanishes():
    eta, r_f, speed = 0.03, 0.07, 120.0
    config = rocket(mass_properties=still_mass(i_zz=0.005), c_r_slope=15.0, eta=eta, r_f=r_f)
    model = RocketModel(config, uniform_air(), gravity=lambda z: 0.0)
    y0 = model.state([0, 0, 1000.0], UPRIGHT, [0, 0, speed], [0, 0, 0])
    assert model.forces(0.0, y0).alpha_f == pytest.approx(eta, rel=1e-9)
    sol = fly_model(model, y0, 3.0, rtol=1e-9, atol=1e-9, max_step=0.01)
    roll_rate = sol.y[-1, 12] / 0.005
    # Independent truth: the fins' helix angle equals their cant when p r_f = V tan(eta).
    assert roll_rate == pytest.approx(speed * math.tan(eta) / r_f, rel=1e-3)
    assert abs(model.forces(3.0, sol.y[-1]).alpha_f) < 1e-3 * eta


def test_launcher_holds_rocket_until_thrust_exceeds_weight_and_guides_it():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    motor = Motor("slow", t, [0.0, 98.0, 300.0, 300.0], propellant_mass=0.2, total_mass=0.5, length=0.3, diameter=0.04)
    config = rocket(mass_properties=mass_properties(DryMass(9.5, 1.0, 1.0, 0.01), motor, 2.0), thrust=motor.thrust_table())
    tower = LaunchTower(length=4.0, elevation=math.radians(80), azimuth=math.radians(30))
    integ = Integration(rtol=1e-9, atol=1e-9, max_step=0.05)
    body = fly(FlightConfig(config, tower=tower, integration=integ), vacuum(), gravity=constant_gravity).bodies["rocket"]
    seg = body.segments[0]
    assert seg.phase == "tower"
    liftoff = body.event("liftoff").t
    # Independent truth: thrust 98 t first equals the weight along the tower, the mass having lost
    # propellant in proportion to the impulse 49 t^2 of the 548 N s total.
    impulse_total = 49.0 + 199.0 + 300.0 + 0.5 * 300.0 * 1e-6
    expected = brentq(lambda t_: 98.0 * t_ - (10.0 - 0.2 * 49.0 * t_**2 / impulse_total) * G0 * math.sin(tower.elevation),
                      0.1, 1.0)
    assert liftoff == pytest.approx(expected, abs=1e-6)
    before = seg.solution.t < liftoff
    assert np.all(seg.solution.y[before, 0:3] == 0)
    direction = np.array(tower.direction())
    pos = seg.solution.y[:, 0:3]
    off_axis = pos - np.outer(pos @ direction, direction)
    assert np.max(np.abs(off_axis)) < 1e-9
    assert np.all(seg.solution.y[:, 3:7] == seg.solution.y[0, 3:7])


def test_accelerometer_reads_g_on_the_pad_zero_in_free_fall_and_centripetal_when_spinning():
    config = rocket(x_accel=0.4)  # 0.8 m ahead of the CM at 1.2 m
    tower = LaunchTower(length=3.0)
    model = RocketModel(config, Atmosphere(0.0), rail=tower)
    y_pad = model.state([0, 0, 0], UPRIGHT, [0, 0, 0], [0, 0, 0])
    g = 6.673e-11 * 5.974e24 / 6378100.0**2
    np.testing.assert_allclose(model.accelerometer(0.0, y_pad), [0, 0, g], atol=1e-12)
    free = RocketModel(config, vacuum())
    y = free.state([0, 0, 500.0], tilted(0.4), [10, 0, 30], [0, 0, 0])
    np.testing.assert_allclose(free.accelerometer(0.0, y), [0, 0, 0], atol=1e-12)
    # Tumbling about the pitch axis at w: the accelerometer 0.8 m ahead of the CM feels w^2 r towards it.
    w = 3.0
    y = free.state([0, 0, 500.0], UPRIGHT, [0, 0, 0], [0, w, 0])
    np.testing.assert_allclose(free.accelerometer(0.0, y), [0, 0, -w**2 * 0.8], atol=1e-9)


def test_the_rocket_leaves_a_rail_when_its_last_button_does():
    """Constant thrust and mass, vertical rail, vacuum: a = T/m - g, and the speed when the aft button
    (0.6 m from the tail of a 2.5 m rocket) leaves a 4 m rail, 3.4 m of travel, is sqrt(2 a 3.4)."""
    from rocket_sim.core.tables import ColumnTable
    t = np.array([0.0, 2.0, 2.001])
    config = rocket(mass_properties=still_mass(mass=5.0), thrust=ColumnTable(t, {"thrust": [200.0, 200.0, 0.0]}))
    integ = Integration(rtol=1e-10, atol=1e-10, max_step=0.05, max_time=200.0)
    rail = LaunchTower(length=4.0, buttons=(1.0, 1.9))
    flown = fly(FlightConfig(config, tower=rail, integration=integ), vacuum(), gravity=constant_gravity)
    clear = flown.bodies["rocket"].event("tower_clear")
    a = 200.0 / 5.0 - G0
    assert clear.position[2] == pytest.approx(4.0 - (2.5 - 1.9), abs=1e-9)
    assert np.linalg.norm(clear.velocity) == pytest.approx(math.sqrt(2 * a * 3.4), rel=1e-9)
    whole = fly(FlightConfig(config, tower=LaunchTower(length=4.0), integration=integ), vacuum(),
                gravity=constant_gravity).bodies["rocket"].event("tower_clear")
    assert np.linalg.norm(whole.velocity) == pytest.approx(math.sqrt(2 * a * 4.0), rel=1e-9)
