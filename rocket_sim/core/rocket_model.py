"""The rocket dynamic model, Section 3.1: state (X, Q, P, L) -> its time derivative.

Departures from the printed equations, each the physics the paper intends (see READING_NOTES):

- V = X_dot - W is the air-relative velocity (the paper writes + W).
- Thrust acts forwards along the roll axis, F_T = +T R_A (25); axial drag backwards (29).
- omega x r gives the rotational velocity of the centre of pressure (13) and of the fin points (18).
- The normal force has magnitude q A C_N along the unit vector normal to the axis, and its torque is
  r_cp x F_N with the signed arm X_cp - X_cm (33): a rocket with its CP ahead of its CM diverges.
- g = G M_E / (r_E + z)^2 (27); s_dot = -omega . v / 2 (7).
- Mass flows out of the rocket at the rocket's own velocity: dP/dt = F + M_dot X_dot, so that
  M dv/dt = F. The paper's dP/dt = F with X_dot = P/M would add -M_dot v/M to the acceleration.
- Fin angle of attack (20)-(21): the printed cant rotation turns the radial vector l_i, which makes
  span-wise flow look like angle of attack. Here the canted fin's normal is
  n_i = cos(eta) t_i - sin(eta) R_A (t_i the tangential direction) and alpha_f,i = -asin(V_hat . n_i):
  with the air along the axis alpha_f = eta, a positive alpha_f gives a positive roll torque about R_A,
  and rolling at the rate that cancels the cant drives alpha_f to zero.

Body frame: x yaw, y pitch, z roll axis (nose forwards). The derivative is evaluated on Python floats.
"""
import math
from dataclasses import dataclass

import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.constants import GAMMA_AIR, R_AIR, dynamic_viscosity
from rocket_sim.core.constants import gravity as paper_gravity

X, Q, P, L = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13)
ALPHA_TOLERANCE = 1e-6
"""Convergence of the X_cp(alpha) iteration, rad."""
MAX_ALPHA_ITERATIONS = 8


@dataclass
class Forces:
    """Everything the model computes at one (t, y), for derivatives and for recorded outputs."""
    dydt: list
    mass: float
    mass_rate: float
    thrust: float
    alpha: float
    alpha_f: float
    mach: float
    reynolds: float
    dynamic_pressure: float
    x_cm: float
    x_cp: float
    force_body: tuple
    torque_body: tuple
    omega_body: tuple
    inertia: tuple
    inertia_rate: tuple
    velocity: tuple
    rotation: tuple
    constrained: bool
    rail_force: float


class RocketModel:
    """Six-degree-of-freedom rigid rocket.

    Parameters
    ----------
    config : RocketConfiguration
    atmosphere : Atmosphere
    rail : LaunchTower, optional
        While given, motion is constrained to the tower axis: no rotation, no normal force, and no
        motion at all until the force along the tower lifts the rocket.
    gravity : callable, optional
        g (m/s^2) from altitude above sea level (m); the paper's inverse-square law by default.
    """

    def __init__(self, config, atmosphere, rail=None, gravity=paper_gravity):
        self.config = config
        self.atmosphere = atmosphere
        self.rail = rail.direction() if rail is not None else None
        self.gravity = gravity
        aero, geo = config.aero, config.geometry
        self._c_a_scaled_by_cos = "alpha" not in aero.c_a.axis_names
        self._c_a_off_scaled_by_cos = aero.c_a_power_off is not None and "alpha" not in aero.c_a_power_off.axis_names
        self._x_cp_needs_alpha = "alpha" in aero.x_cp.axis_names
        n = aero.n_fin_points
        ce, se = math.cos(geo.eta), math.sin(geo.eta)
        # Fin points on the circle (X_f, r_f) and the normals of canted fins there, body frame.
        self._fins = [(geo.r_f * math.cos(th), geo.r_f * math.sin(th), -math.sin(th) * ce, math.cos(th) * ce, -se)
                      for th in (2 * math.pi * i / n for i in range(n))]

    # -- state helpers ---------------------------------------------------------------------------
    def state(self, position, quaternion, velocity, omega, t=0.0):
        """State vector from position (m), orientation, velocity (m/s) and world angular velocity (rad/s)."""
        tm = t - self.config.ignition_time
        (mass, _, ixx, iyy, izz, _), _ = self.config.mass_properties(tm)
        r = quat.rotation_matrix(*quaternion)
        wb = quat.rotate_inverse(r, *omega)
        angular = quat.rotate(r, ixx * wb[0], iyy * wb[1], izz * wb[2])
        return np.r_[position, quaternion, mass * np.asarray(velocity, float), angular]

    @staticmethod
    def normalise(y):
        """Projection applied after each accepted step: |Q| = 1."""
        y = y.copy()
        y[Q] /= np.linalg.norm(y[Q])
        return y

    # -- dynamics --------------------------------------------------------------------------------
    def __call__(self, t, y):
        """dy/dt at (t, y); y is (13,) [X, Q, P, L]."""
        return self.forces(t, y).dydt

    def forces(self, t, y):
        cfg = self.config
        aero, geo = cfg.aero, cfg.geometry
        x, yy, z, s, qx, qy, qz, px, py, pz, lx, ly, lz = y.tolist()
        tm = t - cfg.ignition_time
        (mass, x_cm, ixx, iyy, izz, c_da), rates = cfg.mass_properties(tm)
        mdot = rates[0]
        thrust = cfg.thrust(tm)[0][0] if tm >= 0.0 else 0.0
        rho, temperature, _, w_e, w_n, w_u = self.atmosphere(z)
        r = quat.rotation_matrix(s, qx, qy, qz)
        vx, vy, vz = px / mass, py / mass, pz / mass
        ax, ay, az = quat.rotate_inverse(r, vx - w_e, vy - w_n, vz - w_u)
        if self.rail is None:
            lbx, lby, lbz = quat.rotate_inverse(r, lx, ly, lz)
            wbx, wby, wbz = lbx / ixx, lby / iyy, lbz / izz
        else:
            wbx = wby = wbz = 0.0
        sound = math.sqrt(GAMMA_AIR * R_AIR * temperature)

        # Angle of attack at the centre of pressure, iterating X_cp(alpha) (eqs. 10-13).
        speed = math.sqrt(ax * ax + ay * ay + az * az)
        alpha = math.acos(max(-1.0, min(1.0, az / speed))) if speed > 0 else 0.0
        point = {"alpha": alpha, "mach": speed / sound}
        for _ in range(MAX_ALPHA_ITERATIONS):
            x_cp = aero.x_cp(point)
            arm = x_cp - x_cm
            cx, cy, cz = ax - wby * arm, ay + wbx * arm, az
            speed = math.sqrt(cx * cx + cy * cy + cz * cz)
            new_alpha = math.acos(max(-1.0, min(1.0, cz / speed))) if speed > 0 else 0.0
            converged = abs(new_alpha - point["alpha"]) < ALPHA_TOLERANCE
            point["alpha"], point["mach"] = new_alpha, speed / sound
            if converged or not self._x_cp_needs_alpha:
                break
        alpha = point["alpha"]
        reynolds = rho * speed * geo.x_rb / dynamic_viscosity(temperature)
        point["re"] = reynolds
        qa = 0.5 * rho * speed * speed * geo.a_rb

        powered = thrust > 0.0 or aero.c_a_power_off is None
        c_a = (aero.c_a if powered else aero.c_a_power_off)(point)
        if (self._c_a_scaled_by_cos if powered else self._c_a_off_scaled_by_cos) and speed > 0:
            c_a *= cz / speed
        f_axial = thrust - qa * c_a

        # Mean fin angle of attack and fin speed over the fin circle (eqs. 17-23).
        zf = -(geo.x_f - x_cm)
        alpha_f = v_f = 0.0
        for fx, fy, nx, ny, nz in self._fins:
            ux = ax + wby * zf - wbz * fy
            uy = ay + wbz * fx - wbx * zf
            uz = az + wbx * fy - wby * fx
            u = math.sqrt(ux * ux + uy * uy + uz * uz)
            if u > 0:
                alpha_f -= math.asin(max(-1.0, min(1.0, (ux * nx + uy * ny + uz * nz) / u)))
                v_f += u
        alpha_f /= len(self._fins)
        v_f /= len(self._fins)
        point["alpha_f"] = alpha_f

        if self.rail is not None:
            fnx = fny = 0.0
            torque = (0.0, 0.0, 0.0)
        else:
            perp = math.sqrt(cx * cx + cy * cy)
            fn = qa * aero.c_n(point) / perp if perp > 0 else 0.0
            fnx, fny = -fn * cx, -fn * cy
            roll = 0.5 * rho * v_f * v_f * geo.a_rb * aero.c_r(point) * geo.r_f
            # r_cp x F_N with r_cp = (0, 0, -arm); thrust damping -C_da m omega (34); roll (36).
            torque = (arm * fny - c_da * wbx, -arm * fnx - c_da * wby, roll)

        fwx, fwy, fwz = quat.rotate(r, fnx, fny, f_axial)
        fwz -= mass * self.gravity(z + self.atmosphere.site_altitude)
        rail_force = math.nan
        if self.rail is None:
            dp = (fwx + mdot * vx, fwy + mdot * vy, fwz + mdot * vz)
            wx, wy, wz = quat.rotate(r, wbx, wby, wbz)
            dq = quat.derivative(s, qx, qy, qz, wx, wy, wz)
            dl = quat.rotate(r, *torque)
        else:
            ex, ey, ez = self.rail
            along = rail_force = fwx * ex + fwy * ey + fwz * ez
            v_along = vx * ex + vy * ey + vz * ez
            if v_along <= 0.0 and along <= 0.0:
                along = 0.0  # held by the launcher
            else:
                along += mdot * v_along
            dp = (along * ex, along * ey, along * ez)
            dq, dl = (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        dydt = [vx, vy, vz, *dq, *dp, *dl]
        return Forces(dydt, mass, mdot, thrust, alpha, alpha_f, point["mach"], reynolds, qa / geo.a_rb,
                      x_cm, x_cp, (fnx, fny, f_axial), torque, (wbx, wby, wbz), (ixx, iyy, izz),
                      tuple(rates[2:5]), (vx, vy, vz), r, self.rail is not None, rail_force)

    # -- outputs ---------------------------------------------------------------------------------
    def accelerometer(self, t, y, forces=None):
        """Specific force (m/s^2, body axes) at the accelerometer: what an IMU there measures.

        Non-gravitational acceleration of the centre of mass (the launcher's reaction included, so on
        the pad it reads +g along the roll axis) plus omega x (omega x r) + omega_dot x r.
        """
        f = forces or self.forces(t, y)
        r = f.rotation
        mass = f.mass
        dvx, dvy, dvz = ((dp - f.mass_rate * v) / mass for dp, v in zip(f.dydt[7:10], f.velocity))
        g = self.gravity(y[2] + self.atmosphere.site_altitude)
        sx, sy, sz = quat.rotate_inverse(r, dvx, dvy, dvz + g)
        if f.constrained:
            return sx, sy, sz
        wx, wy, wz = f.omega_body
        ixx, iyy, izz = f.inertia
        dix, diy, diz = f.inertia_rate
        tx, ty, _ = f.torque_body
        # Euler's equations with variable inertia: I w_dot = tau - w x (I w) - I_dot w.
        hx, hy, hz = ixx * wx, iyy * wy, izz * wz
        dwx = (tx - (wy * hz - wz * hy) - dix * wx) / ixx
        dwy = (ty - (wz * hx - wx * hz) - diy * wy) / iyy
        rz = -(self.config.geometry.x_accel - f.x_cm)
        # omega x (omega x r) = omega (omega . r) - r |omega|^2 and omega_dot x r, with r = (0, 0, rz).
        w_dot_r = wz * rz
        return (sx + wx * w_dot_r + dwy * rz,
                sy + wy * w_dot_r - dwx * rz,
                sz + wz * w_dot_r - (wx * wx + wy * wy + wz * wz) * rz)

    # -- events ----------------------------------------------------------------------------------
    @staticmethod
    def vertical_momentum(t, y):
        return y[9]

    @staticmethod
    def altitude(t, y):
        return y[2]

    def net_force_along_rail(self, t, y):
        """Thrust, drag and weight along the tower (N): the rocket lifts off when it turns positive."""
        return self.forces(t, y).rail_force

    def tower_travel(self, length):
        ex, ey, ez = self.rail

        def travel(t, y):
            return y[0] * ex + y[1] * ey + y[2] * ez - length
        return travel
