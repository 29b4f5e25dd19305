"""The rocket dynamic model, Section 3.1: state (X, Q, P, L) -> its time derivative.

Departures from the printed equations, each the physics the paper intends (see READING_NOTES):

- V = X_dot - W is the air-relative velocity (the paper writes + W).
- Thrust acts forwards along the roll axis, F_T = +T R_A (25); axial drag backwards (29).
- omega x r gives the rotational velocity of the centre of pressure (13) and of the fin points (18).
- The normal force has magnitude q A C_N along the unit vector normal to the axis, and its torque is
  r_cp x F_N with the signed arm X_cp - X_cm (33): a rocket with its CP ahead of its CM diverges.
- g = G M_E / (r_E + z)^2 (27); s_dot = -omega . v / 2 (7).
- Optionally (``launch.earth_rotation``) the pad's frame turns with the Earth: Coriolis -2 m Omega x v
  and centrifugal -m Omega x (Omega x R) forces, R from the Earth's centre (the paper's frame is
  inertial).
- Mass flows out of the rocket at the rocket's own velocity: dP/dt = F + M_dot X_dot, so that
  M dv/dt = F. The paper's dP/dt = F with X_dot = P/M would add -M_dot v/M to the acceleration.
- Fin angle of attack (20)-(21): the printed cant rotation turns the radial vector l_i, which makes
  span-wise flow look like angle of attack. Here the canted fin's normal is
  n_i = cos(eta) t_i - sin(eta) R_A (t_i the tangential direction) and alpha_f,i = -asin(V_hat . n_i):
  with the air along the axis alpha_f = eta, a positive alpha_f gives a positive roll torque about R_A,
  and rolling at the rate that cancels the cant drives alpha_f to zero.

Body frame: x yaw, y pitch, z roll axis (nose forwards).

The derivative is compiled (numba) and reads the rocket from flat arrays: ``cfg`` (the scalars named
by the constants below), the tables packed by rocket_sim.core.tables.Packer and the Air. One state
layout serves every mode: y = [X (3), Q (4), P (3), L (3), phi]; under a parachute (Section 3.2, three
degrees of freedom) Q, L and phi are carried unchanged. Q is not the body's attitude but that of a
frame that turns with the rocket and does not roll with it (the body's angular velocity less its roll
rate), phi the body's roll angle from that frame: the body is Q turned by phi about the roll axis
(``attitude``). Integrating Q itself, the error control resolves a quaternion turning at the roll
rate (30-120 rad/s) and the roll sets the step; phi grows smoothly. Forces and outputs are the
body's. The same function flies one rocket and every flight of a Monte Carlo run, whose noise is the
cfg's XI_* factors and offsets.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from rocket_sim.core import quaternion as quat
from rocket_sim.core.atmosphere import Air, air_at
from rocket_sim.core.constants import GAMMA_AIR, MU_0, R_AIR, SUTHERLAND_C, THETA_0
from rocket_sim.core.constants import gravity as paper_gravity
from rocket_sim.core.rocket import RocketConfiguration
from rocket_sim.core.tables import Packer, column_bracket, column_value, table_value

X, Q, P, L, ROLL = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13), 13
STATE_SIZE = 14
ALPHA_TOLERANCE = 1e-6
"""Convergence of the X_cp(alpha) iteration, rad."""
MAX_ALPHA_ITERATIONS = 8
RAIL, FREE, CHUTE = 0, 1, 2
"""Modes: on the launch tower, in free flight, under a parachute (or falling as a point mass)."""

(IGNITION, X_RB, A_RB, X_F, R_F, ETA, X_ACCEL, N_FIN, MODE, RAIL_X, RAIL_Y, RAIL_Z, SITE, CA_COS, CA_OFF_COS,
 XCP_ALPHA, T_CA, T_CN, T_XCP, T_CR, T_CA_OFF, T_THRUST, T_MASS, XI_CA, XI_CN, XI_XCP, XI_CR, XI_MASS, XI_INERTIA,
 XI_THRUST, CHUTE_MASS, CHUTE_CDA, T_CMQ, OMEGA_X, OMEGA_Y, OMEGA_Z, R_CENTRE, CHUTE_CDA0, CHUTE_T0, CHUTE_LAG,
 DEVICE_CDA, T_CLP, ETA_COS, ETA_SIN, FIN_STEP_COS, FIN_STEP_SIN, CFG_SIZE) = range(47)
"""Slots of a cfg array. T_*: table numbers (T_CA_OFF -1: none). XI_*: noise factors (1 nominal).
OMEGA_*: the Earth's rotation in the pad's ENU frame (rad/s; zero: an inertial frame), R_CENTRE the
pad's distance from the Earth's centre (m). CHUTE_*: the open parachute, its C_D A growing from
CHUTE_CDA0 (the one before) to CHUTE_CDA over CHUTE_LAG s from CHUTE_T0 (its inflation). DEVICE_CDA:
the drag area (m^2) of the drag devices open (air brakes), along the axis. ETA_COS, ETA_SIN: the cant's
cosine and sine, FIN_STEP_*: of the angle between fin points (2 pi / N_FIN), computed once, not at every
derivative."""
CHUTE_SLOTS = (CHUTE_MASS, CHUTE_CDA, CHUTE_CDA0, CHUTE_T0, CHUTE_LAG)
"""What a parachute phase carries into the next: the canopy open and inflating."""

(A_MASS, A_MDOT, A_THRUST, A_ALPHA, A_ALPHA_F, A_MACH, A_RE, A_QBAR, A_X_CM, A_X_CP, A_FX, A_FY, A_FZ, A_TX, A_TY,
 A_TZ, A_WX, A_WY, A_WZ, A_IXX, A_IYY, A_IZZ, A_DIXX, A_DIYY, A_DIZZ, A_VX, A_VY, A_VZ, A_RAIL_FORCE, A_G, A_R,
 A_POINT, AUX_SIZE) = (*range(30), 30, 39, 43)
"""Slots of the aux array a derivative fills: what outputs and events read. A_R: the rotation matrix, 9;
A_POINT: the tables' point (4: Reynolds number, alpha, Mach, alpha_f), scratch."""


XI_ORDER = ("c_a", "c_n", "x_cp", "c_r", "mass", "inertia", "thrust")
"""The noise factors, in the order of their cfg slots XI_CA ... XI_THRUST."""


@njit(cache=True, error_model="numpy")
def apply_draw(cfg, xi, eta, rail):
    """A Monte Carlo draw into a cfg row, the one place noise meets the physics: the factors ``xi``
    (7,) in XI_ORDER, ``eta`` (rad) added to the fins' cant, the tower's unit direction ``rail`` (3,)."""
    for k in range(xi.size):
        cfg[XI_CA + k] = xi[k]
    cfg[ETA] += eta
    cfg[ETA_COS], cfg[ETA_SIN] = math.cos(cfg[ETA]), math.sin(cfg[ETA])
    cfg[RAIL_X], cfg[RAIL_Y], cfg[RAIL_Z] = rail[0], rail[1], rail[2]


def pack_rocket(config: RocketConfiguration, packer: Packer, site_altitude: float = 0.0,
                rail: ArrayLike | None = None) -> np.ndarray:
    """cfg array of a RocketConfiguration whose tables go into ``packer``; ``rail`` the tower's unit
    direction while on it."""
    aero, geo = config.aero, config.geometry
    cfg = np.zeros(CFG_SIZE)
    cfg[[IGNITION, X_RB, A_RB, X_F, R_F, ETA, X_ACCEL, N_FIN]] = (config.ignition_time, geo.x_rb, geo.a_rb, geo.x_f,
                                                                  geo.r_f, geo.eta, geo.x_accel, aero.n_fin_points)
    cfg[[ETA_COS, ETA_SIN]] = math.cos(geo.eta), math.sin(geo.eta)
    step = 2.0 * math.pi / max(aero.n_fin_points, 1)
    cfg[[FIN_STEP_COS, FIN_STEP_SIN]] = math.cos(step), math.sin(step)
    cfg[MODE] = FREE if rail is None else RAIL
    cfg[[RAIL_X, RAIL_Y, RAIL_Z]] = (0.0, 0.0, 1.0) if rail is None else rail
    cfg[SITE] = site_altitude
    cfg[CA_COS] = "alpha" not in aero.c_a.axis_names
    cfg[CA_OFF_COS] = aero.c_a_power_off is not None and "alpha" not in aero.c_a_power_off.axis_names
    cfg[XCP_ALPHA] = "alpha" in aero.x_cp.axis_names
    cfg[T_CA], cfg[T_CN], cfg[T_XCP], cfg[T_CR] = (packer.table(t) for t in (aero.c_a, aero.c_n, aero.x_cp, aero.c_r))
    cfg[T_CA_OFF] = -1 if aero.c_a_power_off is None else packer.table(aero.c_a_power_off)
    cfg[T_CMQ], cfg[T_CLP] = packer.table(aero.c_mq), packer.table(aero.c_lp)
    cfg[T_THRUST], cfg[T_MASS] = packer.columns(config.thrust), packer.columns(config.mass_properties)
    cfg[[XI_CA, XI_CN, XI_XCP, XI_CR, XI_MASS, XI_INERTIA, XI_THRUST]] = 1.0
    return cfg


@njit(cache=True, error_model="numpy")
def mass_properties(cfg, floats, headers, tm):
    """(mass, x_cm, i_xx, i_yy, i_zz, c_da) and their rates at motor time tm, with the noise factors: a
    12-tuple (a tuple, not an array: no allocation at every derivative)."""
    k = int(cfg[T_MASS])
    i, w, inside = column_bracket(floats, headers, k, tm)
    mass, inertia = cfg[XI_MASS], cfg[XI_MASS] * cfg[XI_INERTIA]
    m, dm = column_value(floats, headers, k, i, w, inside, 0)
    x, dx = column_value(floats, headers, k, i, w, inside, 1)
    ixx, dixx = column_value(floats, headers, k, i, w, inside, 2)
    iyy, diyy = column_value(floats, headers, k, i, w, inside, 3)
    izz, dizz = column_value(floats, headers, k, i, w, inside, 4)
    c_da, dc_da = column_value(floats, headers, k, i, w, inside, 5)
    return (m * mass, x, ixx * inertia, iyy * inertia, izz * inertia, c_da * mass,
            dm * mass, dx, dixx * inertia, diyy * inertia, dizz * inertia, dc_da * mass)


@njit(cache=True, error_model="numpy")
def thrust_at(cfg, floats, headers, tm):
    if tm < 0.0:
        return 0.0
    k = int(cfg[T_THRUST])
    i, w, inside = column_bracket(floats, headers, k, tm)
    return column_value(floats, headers, k, i, w, inside, 0)[0] * cfg[XI_THRUST]


@njit(cache=True, error_model="numpy")
def _acos_ratio(a, b):
    return math.acos(max(-1.0, min(1.0, a / b))) if b > 0 else 0.0


@njit(cache=True, error_model="numpy")
def chute_cda(cfg, t):
    """C_D A (m^2) of the open parachute at time t: linear from the previous one's over its inflation."""
    if cfg[CHUTE_LAG] > 0.0 and t < cfg[CHUTE_T0] + cfg[CHUTE_LAG]:
        share = max(t - cfg[CHUTE_T0], 0.0) / cfg[CHUTE_LAG]
        return cfg[CHUTE_CDA0] + (cfg[CHUTE_CDA] - cfg[CHUTE_CDA0]) * share
    return cfg[CHUTE_CDA]


@njit(cache=True, error_model="numpy")
def frame_forces(cfg, y, m, vx, vy, vz):
    """Coriolis and centrifugal forces (N, ENU) on mass m at y's position moving at v: zero unless the
    pad's frame turns with the Earth."""
    ox, oy, oz = cfg[OMEGA_X], cfg[OMEGA_Y], cfg[OMEGA_Z]
    if ox == 0.0 and oy == 0.0 and oz == 0.0:
        return 0.0, 0.0, 0.0
    rx, ry, rz = y[0], y[1], y[2] + cfg[R_CENTRE]
    o_r, o2 = ox * rx + oy * ry + oz * rz, ox * ox + oy * oy + oz * oz
    # -2 Omega x v - Omega x (Omega x R), with Omega x (Omega x R) = Omega (Omega . R) - R |Omega|^2.
    fx = -2.0 * (oy * vz - oz * vy) - (ox * o_r - rx * o2)
    fy = -2.0 * (oz * vx - ox * vz) - (oy * o_r - ry * o2)
    fz = -2.0 * (ox * vy - oy * vx) - (oz * o_r - rz * o2)
    return m * fx, m * fy, m * fz


@njit(cache=True, inline="always", error_model="numpy")  # a part of its caller, split for reading: no call in the loop
def _descent(t, y, cfg, rho, g, w_e, w_n, w_u, dy, aux):
    """3-DOF point mass under its canopy (eqs. 40-41)."""
    m = cfg[CHUTE_MASS]
    vx, vy, vz = y[7] / m, y[8] / m, y[9] / m
    ux, uy, uz = vx - w_e, vy - w_n, vz - w_u
    # 1/2 rho V^2 C_D A along -V_hat is -1/2 rho |V| C_D A V (the paper's (41) omits the normalisation).
    k = -0.5 * rho * math.sqrt(ux * ux + uy * uy + uz * uz) * chute_cda(cfg, t)
    cx, cy, cz = frame_forces(cfg, y, m, vx, vy, vz)
    dy[:] = 0.0
    dy[0], dy[1], dy[2] = vx, vy, vz
    dy[7], dy[8], dy[9] = k * ux + cx, k * uy + cy, k * uz - m * g + cz
    aux[A_MASS], aux[A_VX], aux[A_VY], aux[A_VZ] = m, vx, vy, vz


@njit(cache=True, inline="always", error_model="numpy")  # a part of its caller, split for reading: no call in the loop
def _angle_of_attack(cfg, floats, headers, ax, ay, az, wbx, wby, x_cm, sound, point):
    """The air's velocity at the centre of pressure, iterating X_cp(alpha) (eqs. 10-13): (cx, cy, cz,
    speed, arm, x_cp), with alpha and Mach left in ``point``."""
    speed = math.sqrt(ax * ax + ay * ay + az * az)
    point[1], point[2] = _acos_ratio(az, speed), speed / sound
    t_xcp = int(cfg[T_XCP])
    cx, cy, cz, arm, x_cp = ax, ay, az, 0.0, 0.0
    for _ in range(MAX_ALPHA_ITERATIONS):
        x_cp = table_value(floats, headers, t_xcp, point) * cfg[XI_XCP]
        arm = x_cp - x_cm
        cx, cy, cz = ax - wby * arm, ay + wbx * arm, az
        speed = math.sqrt(cx * cx + cy * cy + cz * cz)
        new_alpha = _acos_ratio(cz, speed)
        converged = abs(new_alpha - point[1]) < ALPHA_TOLERANCE
        point[1], point[2] = new_alpha, speed / sound
        if converged or cfg[XCP_ALPHA] == 0.0:
            break
    return cx, cy, cz, speed, arm, x_cp


@njit(cache=True, inline="always", error_model="numpy")  # a part of its caller, split for reading: no call in the loop
def _fin_flow(cfg, ax, ay, az, wbx, wby, wbz, x_cm):
    """(mean fin angle of attack rad, mean fin speed m/s) over the fin circle (eqs. 17-23)."""
    zf = -(cfg[X_F] - x_cm)
    n_fin = int(cfg[N_FIN])
    ce, se = cfg[ETA_COS], cfg[ETA_SIN]
    alpha_f = v_f = 0.0
    c, s = 1.0, 0.0  # cos and sin of the fin point's angle, turned by the step from one to the next
    for _ in range(n_fin):
        fx, fy = cfg[R_F] * c, cfg[R_F] * s
        nx, ny, nz = -s * ce, c * ce, -se
        c, s = c * cfg[FIN_STEP_COS] - s * cfg[FIN_STEP_SIN], s * cfg[FIN_STEP_COS] + c * cfg[FIN_STEP_SIN]
        ux = ax + wby * zf - wbz * fy
        uy = ay + wbz * fx - wbx * zf
        uz = az + wbx * fy - wby * fx
        u = math.sqrt(ux * ux + uy * uy + uz * uz)
        if u > 0:
            alpha_f -= math.asin(max(-1.0, min(1.0, (ux * nx + uy * ny + uz * nz) / u)))
            v_f += u
    return alpha_f / n_fin, v_f / n_fin


@njit(cache=True, inline="always", error_model="numpy")  # a part of its caller, split for reading: no call in the loop
def _normal_force_and_moments(cfg, floats, headers, point, rho, qa, speed, v_f, cx, cy, arm, c_da, wbx, wby, wbz):
    """(fnx, fny, tx, ty, tz): the normal force (body axes) and the torques of the normal force, pitch
    damping with jet damping (34), and roll forcing with roll damping (36)."""
    perp = math.sqrt(cx * cx + cy * cy)
    fn = qa * table_value(floats, headers, int(cfg[T_CN]), point) * cfg[XI_CN] / perp if perp > 0 else 0.0
    fnx, fny = -fn * cx, -fn * cy
    roll = 0.5 * rho * v_f * v_f * cfg[A_RB] * table_value(floats, headers, int(cfg[T_CR]), point) * cfg[XI_CR] * cfg[R_F]
    # Pitch damping beyond the CP's own rate: 1/2 rho V^2 A d c_mq omega d / (2 V), d^2 = 4 A / pi.
    damp = c_da - rho * speed * cfg[A_RB] ** 2 / math.pi * table_value(floats, headers, int(cfg[T_CMQ]), point) * cfg[XI_CN]
    # r_cp x F_N with r_cp = (0, 0, -arm); thrust damping -C_da m omega (34); roll (36).
    # Roll damping beyond the fins': 1/2 rho V^2 A d c_lp p d / (2 V), d^2 = 4 A / pi.
    roll += rho * speed * cfg[A_RB] ** 2 / math.pi * table_value(floats, headers, int(cfg[T_CLP]), point) * wbz
    return fnx, fny, arm * fny - damp * wbx, -arm * fnx - damp * wby, roll


@njit(cache=True, inline="always", error_model="numpy")  # a part of its caller, split for reading: no call in the loop
def _along_the_rail(cfg, fwx, fwy, fwz, vx, vy, vz, mdot, dy):
    """Momentum rate on the tower: the force along it (held by the launcher until it lifts), no turning;
    returns the force along the rail (N)."""
    ex, ey, ez = cfg[RAIL_X], cfg[RAIL_Y], cfg[RAIL_Z]
    along = rail_force = fwx * ex + fwy * ey + fwz * ez
    v_along = vx * ex + vy * ey + vz * ez
    if v_along <= 0.0 and along <= 0.0:
        along = 0.0  # held by the launcher
    else:
        along += mdot * v_along
    dy[7], dy[8], dy[9] = along * ex, along * ey, along * ez
    dy[3] = dy[4] = dy[5] = dy[6] = dy[10] = dy[11] = dy[12] = dy[ROLL] = 0.0
    return rail_force


@njit(cache=True, error_model="numpy")
def derivative(t, y, cfg, floats, headers, thermo, wind, dy, aux):
    """dy/dt (STATE_SIZE,) of the state y at time t (s) into ``dy``, and the forces and kinematics into ``aux``."""
    mode = int(cfg[MODE])
    x_msl = y[2] + cfg[SITE]
    rho, temperature, _, g, w_e, w_n, w_u = air_at(thermo, wind, x_msl)
    aux[A_G] = g
    if mode == CHUTE:
        _descent(t, y, cfg, rho, g, w_e, w_n, w_u, dy, aux)
        return
    tm = t - cfg[IGNITION]
    mp = mass_properties(cfg, floats, headers, tm)
    mass, x_cm, ixx, iyy, izz, c_da = mp[0], mp[1], mp[2], mp[3], mp[4], mp[5]
    mdot = mp[6]
    thrust = thrust_at(cfg, floats, headers, tm)
    s, qx, qy, qz = y[3], y[4], y[5], y[6]
    r = body_rotation(y)
    vx, vy, vz = y[7] / mass, y[8] / mass, y[9] / mass
    ax, ay, az = quat.rotate_inverse(r, vx - w_e, vy - w_n, vz - w_u)
    on_rail = mode == RAIL
    if on_rail:
        wbx = wby = wbz = 0.0
    else:
        lbx, lby, lbz = quat.rotate_inverse(r, y[10], y[11], y[12])
        wbx, wby, wbz = lbx / ixx, lby / iyy, lbz / izz
    sound = math.sqrt(GAMMA_AIR * R_AIR * temperature)
    point = aux[A_POINT:A_POINT + 4]  # re, alpha, mach, alpha_f: a view, no allocation
    cx, cy, cz, speed, arm, x_cp = _angle_of_attack(cfg, floats, headers, ax, ay, az, wbx, wby, x_cm, sound, point)
    viscosity = MU_0 * (THETA_0 + SUTHERLAND_C) / (temperature + SUTHERLAND_C) * (temperature / THETA_0) ** 1.5
    point[0] = rho * speed * cfg[X_RB] / viscosity
    qa = 0.5 * rho * speed * speed * cfg[A_RB]

    powered = thrust > 0.0 or cfg[T_CA_OFF] < 0
    c_a = table_value(floats, headers, int(cfg[T_CA] if powered else cfg[T_CA_OFF]), point) * cfg[XI_CA]
    if (cfg[CA_COS] if powered else cfg[CA_OFF_COS]) != 0.0 and speed > 0:
        c_a *= cz / speed
    f_axial = thrust - qa * c_a - 0.5 * rho * speed * speed * cfg[DEVICE_CDA]
    alpha_f, v_f = _fin_flow(cfg, ax, ay, az, wbx, wby, wbz, x_cm)
    point[3] = alpha_f
    if on_rail:
        fnx = fny = tx = ty = tz = 0.0
    else:
        fnx, fny, tx, ty, tz = _normal_force_and_moments(cfg, floats, headers, point, rho, qa, speed, v_f, cx, cy,
                                                         arm, c_da, wbx, wby, wbz)

    fwx, fwy, fwz = quat.rotate(r, fnx, fny, f_axial)
    fwz -= mass * g
    ex_, ey_, ez_ = frame_forces(cfg, y, mass, vx, vy, vz)
    fwx, fwy, fwz = fwx + ex_, fwy + ey_, fwz + ez_
    rail_force = math.nan
    dy[0], dy[1], dy[2] = vx, vy, vz
    if not on_rail:
        dy[7], dy[8], dy[9] = fwx + mdot * vx, fwy + mdot * vy, fwz + mdot * vz
        wx, wy, wz = quat.rotate(r, wbx, wby, 0.0)  # the non-rolling frame's: the body's less its roll
        dy[3], dy[4], dy[5], dy[6] = quat.derivative(s, qx, qy, qz, wx, wy, wz)
        dy[10], dy[11], dy[12] = quat.rotate(r, tx, ty, tz)
        dy[ROLL] = wbz
    else:
        rail_force = _along_the_rail(cfg, fwx, fwy, fwz, vx, vy, vz, mdot, dy)
    aux[A_MASS], aux[A_MDOT], aux[A_THRUST], aux[A_ALPHA], aux[A_ALPHA_F] = mass, mdot, thrust, point[1], alpha_f
    aux[A_MACH], aux[A_RE], aux[A_QBAR], aux[A_X_CM], aux[A_X_CP] = point[2], point[0], qa / cfg[A_RB], x_cm, x_cp
    aux[A_FX], aux[A_FY], aux[A_FZ], aux[A_TX], aux[A_TY], aux[A_TZ] = fnx, fny, f_axial, tx, ty, tz
    aux[A_WX], aux[A_WY], aux[A_WZ], aux[A_IXX], aux[A_IYY], aux[A_IZZ] = wbx, wby, wbz, ixx, iyy, izz
    aux[A_DIXX], aux[A_DIYY], aux[A_DIZZ] = mp[8], mp[9], mp[10]
    aux[A_VX], aux[A_VY], aux[A_VZ], aux[A_RAIL_FORCE] = vx, vy, vz, rail_force
    for k in range(9):
        aux[A_R + k] = r[k]


@njit(cache=True, error_model="numpy")
def accelerometer(y, cfg, aux, dy):
    """Specific force (m/s^2, body axes) at the accelerometer, from a derivative's dy and aux: what an
    IMU there measures. Non-gravitational acceleration of the centre of mass (the launcher's reaction
    included, so on the pad it reads +g along the roll axis) plus omega x (omega x r) + omega_dot x r."""
    mass, mdot = aux[A_MASS], aux[A_MDOT]
    # The frame's Coriolis and centrifugal accelerations are not felt: they are the frame's turning.
    ex, ey, ez = frame_forces(cfg, y, 1.0, aux[A_VX], aux[A_VY], aux[A_VZ])
    dvx = (dy[7] - mdot * aux[A_VX]) / mass - ex
    dvy = (dy[8] - mdot * aux[A_VY]) / mass - ey
    dvz = (dy[9] - mdot * aux[A_VZ]) / mass + aux[A_G] - ez
    r = aux[A_R:A_R + 9]
    sx, sy, sz = r[0] * dvx + r[3] * dvy + r[6] * dvz, r[1] * dvx + r[4] * dvy + r[7] * dvz, r[2] * dvx + r[5] * dvy + r[8] * dvz
    if int(cfg[MODE]) == RAIL:
        return sx, sy, sz
    wx, wy, wz = aux[A_WX], aux[A_WY], aux[A_WZ]
    ixx, iyy, izz = aux[A_IXX], aux[A_IYY], aux[A_IZZ]
    # Euler's equations with variable inertia: I w_dot = tau - w x (I w) - I_dot w.
    hx, hy, hz = ixx * wx, iyy * wy, izz * wz
    dwx = (aux[A_TX] - (wy * hz - wz * hy) - aux[A_DIXX] * wx) / ixx
    dwy = (aux[A_TY] - (wz * hx - wx * hz) - aux[A_DIYY] * wy) / iyy
    rz = -(cfg[X_ACCEL] - aux[A_X_CM])
    # omega x (omega x r) = omega (omega . r) - r |omega|^2 and omega_dot x r, with r = (0, 0, rz).
    w_dot_r = wz * rz
    return (sx + wx * w_dot_r + dwy * rz, sy + wy * w_dot_r - dwx * rz,
            sz + wz * w_dot_r - (wx * wx + wy * wy + wz * wz) * rz)


@njit(cache=True, error_model="numpy")
def state(t, position, quaternion, velocity, omega, cfg, floats, headers):
    """State from position (m), orientation, velocity (m/s) and world angular velocity (rad/s); the
    non-rolling frame starts as the body (roll angle 0)."""
    y = np.empty(STATE_SIZE)
    if int(cfg[MODE]) == CHUTE:
        mass, ixx, iyy, izz = cfg[CHUTE_MASS], 0.0, 0.0, 0.0
    else:
        mp = mass_properties(cfg, floats, headers, t - cfg[IGNITION])
        mass, ixx, iyy, izz = mp[0], mp[2], mp[3], mp[4]
    r = quat.rotation_matrix(quaternion[0], quaternion[1], quaternion[2], quaternion[3])
    wb = quat.rotate_inverse(r, omega[0], omega[1], omega[2])
    angular = quat.rotate(r, ixx * wb[0], iyy * wb[1], izz * wb[2])
    for k in range(3):
        y[k], y[7 + k], y[10 + k] = position[k], mass * velocity[k], angular[k]
    for k in range(4):
        y[3 + k] = quaternion[k]
    y[ROLL] = 0.0
    return y


@njit(cache=True, error_model="numpy")
def attitude(y):
    """The body's attitude quaternion (4,) of a state: its non-rolling frame turned by its roll angle."""
    return quat.with_roll(y[3:7], y[ROLL])


@njit(cache=True, inline="always", error_model="numpy")
def body_rotation(y):
    """The body-to-world rotation (row-major 9-tuple) of a state."""
    return quat.rolled(quat.rotation_matrix(y[3], y[4], y[5], y[6]), math.cos(y[ROLL]), math.sin(y[ROLL]))


FORCE_SCALARS = {"mass": A_MASS, "mass_rate": A_MDOT, "thrust": A_THRUST, "alpha": A_ALPHA, "alpha_f": A_ALPHA_F,
                 "mach": A_MACH, "reynolds": A_RE, "dynamic_pressure": A_QBAR, "x_cm": A_X_CM, "x_cp": A_X_CP,
                 "rail_force": A_RAIL_FORCE}
FORCE_VECTORS = {"force_body": (A_FX, 3), "torque_body": (A_TX, 3), "omega_body": (A_WX, 3), "inertia": (A_IXX, 3),
                 "inertia_rate": (A_DIXX, 3), "velocity": (A_VX, 3), "rotation": (A_R, 9)}
"""Where Forces finds each output in the derivative's scratch (aux): scalars, and (start, length) of
vectors and of the row-major body-to-pad rotation."""


@dataclass
class Forces:
    """Everything the model computes at one (t, y), for derivatives and for recorded outputs: the
    outputs of FORCE_SCALARS as floats and of FORCE_VECTORS as tuples, read from ``aux``."""
    dydt: np.ndarray
    aux: np.ndarray
    constrained: bool

    def __getattr__(self, name):
        if name in FORCE_SCALARS:
            return float(self.aux[FORCE_SCALARS[name]])
        if name in FORCE_VECTORS:
            start, length = FORCE_VECTORS[name]
            return tuple(float(v) for v in self.aux[start:start + length])
        raise AttributeError(name)


class RocketModel:
    """Six-degree-of-freedom rigid rocket: the compiled derivative for one configuration, callable
    from Python (tests, recorded outputs, telemetry).

    Parameters
    ----------
    config : RocketConfiguration
    atmosphere : Atmosphere or Air
    rail : LaunchTower, optional
        While given, motion is constrained to the tower axis: no rotation, no normal force, and no
        motion at all until the force along the tower lifts the rocket.
    gravity : callable, optional
        g (m/s^2) from altitude above sea level (m); the paper's inverse-square law by default.
        Tabulated on the atmosphere's grid for the compiled code.
    """

    def __init__(self, config, atmosphere, rail=None, gravity=paper_gravity, cfg=None, tables=None):
        self.config = config
        self.air = atmosphere if isinstance(atmosphere, Air) else atmosphere.air(gravity)
        if cfg is None:
            packer = Packer()
            cfg = pack_rocket(config, packer, self.air.site_altitude, None if rail is None else rail.direction())
            tables = packer.arrays()
        self.cfg, (self.floats, self.headers) = cfg, tables
        self.rail = rail

    @property
    def atmosphere(self) -> Air:
        return self.air

    def gravity(self, altitude_msl: float) -> float:
        return self.air.gravity(altitude_msl)

    def state(self, position: ArrayLike, quaternion: ArrayLike, velocity: ArrayLike, omega: ArrayLike,
              t: float = 0.0) -> np.ndarray:
        """State vector from position (m), orientation, velocity (m/s) and world angular velocity (rad/s)."""
        f = np.asarray
        return state(float(t), f(position, float), f(quaternion, float), f(velocity, float), f(omega, float), self.cfg,
                     self.floats, self.headers)

    @staticmethod
    def normalise(y: np.ndarray) -> np.ndarray:
        """Projection applied after each accepted step: |Q| = 1."""
        y = np.array(y, dtype=float)
        y[Q] /= np.linalg.norm(y[Q])
        return y

    def forces(self, t: float, y: np.ndarray) -> Forces:
        dy, aux = np.zeros(STATE_SIZE), np.zeros(64)
        derivative(float(t), np.asarray(y, float), self.cfg, self.floats, self.headers, self.air.thermo, self.air.wind,
                   dy, aux)
        return Forces(dy, aux, int(self.cfg[MODE]) == RAIL)

    def __call__(self, t, y):
        """dy/dt at (t, y); y is (STATE_SIZE,) [X, Q, P, L, phi]."""
        return self.forces(t, y).dydt

    def accelerometer(self, t: float, y: np.ndarray, forces: Forces | None = None) -> np.ndarray:
        """Specific force (m/s^2, body axes) at the accelerometer: what an IMU there measures."""
        f = forces or self.forces(t, y)
        return accelerometer(np.asarray(y, float), self.cfg, f.aux, f.dydt)


@njit(cache=True, error_model="numpy")
def kinematics(t, y, cfg, floats, headers):
    """(velocity (3,) m/s, world angular velocity (3,) rad/s) of a state under configuration cfg."""
    if int(cfg[MODE]) == CHUTE:
        m = cfg[CHUTE_MASS]
        return np.array([y[7] / m, y[8] / m, y[9] / m]), np.zeros(3)
    mp = mass_properties(cfg, floats, headers, t - cfg[IGNITION])
    r = body_rotation(y)
    lb = quat.rotate_inverse(r, y[10], y[11], y[12])
    if int(cfg[MODE]) == RAIL:
        w = (0.0, 0.0, 0.0)
    else:
        w = quat.rotate(r, lb[0] / mp[2], lb[1] / mp[3], lb[2] / mp[4])
    return np.array([y[7] / mp[0], y[8] / mp[0], y[9] / mp[0]]), np.array([w[0], w[1], w[2]])


@njit(cache=True, error_model="numpy")
def rebase(t, y, cfg_from, cfg_to, floats, headers):
    """The state of the same motion under another configuration (a stage after separation): the same
    position, attitude, velocity and angular velocity, with that configuration's mass and inertia."""
    v, w = kinematics(t, y, cfg_from, floats, headers)
    return state(t, y[0:3].copy(), attitude(y), v, w, cfg_to, floats, headers)
