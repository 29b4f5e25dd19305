"""The rocket and parachute models of rocket_model.py and parachute_model.py, vectorised over a batch
of flights that share a parameter database but each have their own noise coefficients and wind.

The physics is that of the scalar models (their docstrings list the departures from the printed
paper); tests hold the two to the integrator's tolerance. Arrays are (n,) per flight, or (n, 3).

One change of coordinates: the attitude is carried as the quaternion of a non-rolling frame (the body
frame turned back about its axis by the roll angle phi) and phi itself. Fin cant spins a rocket at
50-120 rad/s; the body quaternion then oscillates at that rate and an error-controlled integrator
must resolve every turn although nothing downrange depends on the roll phase. The non-rolling
quaternion moves only as fast as the axis pitches and yaws, and phi grows as smoothly as the roll
rate, so the steps follow the flight instead of the spin. The body frame, rebuilt from both in each
evaluation, is exact: no symmetry of the rocket is assumed.
"""
from dataclasses import dataclass

import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.constants import GAMMA_AIR, R_AIR, dynamic_viscosity, gravity
from rocket_sim.core.rocket_model import ALPHA_TOLERANCE, MAX_ALPHA_ITERATIONS
from rocket_sim.core.tables import bracket_many


@dataclass
class RowParameters:
    """Per-flight noise coefficients (multiplicative, 1 = nominal) and offsets, shape (n,).

    wind : (n, G, 3) wind on the wind grid of BatchAtmosphere (m/s, ENU).
    rail : (n, 3) tower directions.
    """
    c_a: np.ndarray
    c_n: np.ndarray
    x_cp: np.ndarray
    c_r: np.ndarray
    eta: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    thrust: np.ndarray
    wind: np.ndarray
    rail: np.ndarray


def _rotation(q, phi):
    """(n, 3, 3) body-to-world rotation matrices of (n, 4) non-rolling quaternions turned by roll
    angles phi (n,) about their third axis: those of the body quaternions q (cos phi/2, 0, 0, sin phi/2)."""
    c, sn = np.cos(0.5 * phi), np.sin(0.5 * phi)
    s, x, y, z = q.T
    r = np.empty((q.shape[0], 9))  # filled column by column: cheaper than stacking nine arrays
    for k, entry in enumerate(quat.rotation_matrix(s * c - z * sn, x * c + y * sn, y * c - x * sn, z * c + s * sn)):
        r[:, k] = entry
    return r.reshape(-1, 3, 3)


def _angle(axial, speed):
    """Angles (rad) between the rocket's axis and air velocities of axial components ``axial`` and
    magnitudes ``speed``; 0 in still air."""
    safe = np.where(speed > 0, speed, 1.0)
    return np.where(speed > 0, np.arccos(np.minimum(np.maximum(axial / safe, -1.0), 1.0)), 0.0)


class BatchAtmosphere:
    """Density and temperature from an Atmosphere's table, shared; wind (n, G, 3) per flight on its own
    altitude grid ``wind_grid`` (G,) m above mean sea level, linearly interpolated and held beyond."""

    def __init__(self, atmosphere, wind_grid, wind):
        table = atmosphere.table
        self.site_altitude = atmosphere.site_altitude
        self.grid = table.axis
        # Values and their increments to the next node side by side: one gather per lookup.
        air = np.stack([table.column("density"), table.column("temperature")], axis=1)
        self._air = np.concatenate([air[:-1], np.diff(air, axis=0)], axis=1)
        self.wind_grid = np.asarray(wind_grid, dtype=float)
        self.wind = wind
        if self.wind_grid.size > 1:
            self._wind = np.concatenate([wind[:, :-1], np.diff(wind, axis=1)], axis=2)

    def __call__(self, z, rows):
        """(density, temperature, wind (k, 3), altitude MSL) at heights z above the pad."""
        h = z + self.site_altitude
        i, w = bracket_many(self.grid, h)
        a = self._air[i]
        rho, temp = a[:, 0] + w * a[:, 2], a[:, 1] + w * a[:, 3]
        if self.wind_grid.size == 1:
            return rho, temp, self.wind[rows, 0], h
        j, wj = bracket_many(self.wind_grid, h)
        b = self._wind[rows, j]
        return rho, temp, b[:, :3] + wj[:, None] * b[:, 3:], h


class BatchRocketModel:
    """Six-degree-of-freedom rockets, y (n, 14) = [X, Q, P, L, phi] with Q the non-rolling quaternion
    (module docstring); ``on_rail`` constrains them to their towers (RowParameters.rail) as the scalar
    model's rail does."""

    def __init__(self, config, atmosphere, params, on_rail=False):
        self.config = config
        self.atm = atmosphere
        self.p = params
        self.on_rail = on_rail
        aero = config.aero
        self._c_a_cos = "alpha" not in aero.c_a.axis_names
        self._c_a_off_cos = aero.c_a_power_off is not None and "alpha" not in aero.c_a_power_off.axis_names
        self._iterate = "alpha" in aero.x_cp.axis_names
        n = aero.n_fin_points
        theta = 2 * np.pi * np.arange(n) / n
        self._fin_cos, self._fin_sin = np.cos(theta), np.sin(theta)
        eta = config.geometry.eta + params.eta
        # The per-flight factors every evaluation needs, side by side: one gather per call.
        self._factors = np.stack([params.thrust, params.x_cp, params.c_a, params.c_n, params.c_r, np.cos(eta),
                                  np.sin(eta)], axis=1)
        tables = (aero.c_a, aero.c_a_power_off, aero.c_n, aero.c_r, aero.x_cp)
        self._needs_re = any(tb is not None and "re" in tb.axis_names for tb in tables)

    def mass_properties(self, t, rows):
        """(mass, mass rate, x_cm, (n, 3) inertia, c_da) of ``rows`` at flight times t."""
        values, slopes = self.config.mass_properties.many(t - self.config.ignition_time)
        ms, isc = self.p.mass[rows], self.p.inertia[rows]
        inertia = values[:, 2:5] * (isc * ms)[:, None]
        return values[:, 0] * ms, slopes[:, 0] * ms, values[:, 1], inertia, values[:, 5] * ms

    def state(self, position, quaternion, velocity, omega, t, rows):
        """States of bodies at attitudes ``quaternion`` (n, 4), counting roll from there (phi = 0)."""
        mass, _, _, inertia, _ = self.mass_properties(t, rows)
        r = _rotation(quaternion, np.zeros(len(rows)))
        wb = np.einsum("nji,nj->ni", r, omega)
        angular = np.einsum("nij,nj->ni", r, inertia * wb)
        return np.concatenate([position, quaternion, mass[:, None] * velocity, angular, np.zeros((len(rows), 1))],
                              axis=1)

    @staticmethod
    def normalise(y):
        y = y.copy()
        y[:, 3:7] /= np.linalg.norm(y[:, 3:7], axis=1, keepdims=True)
        return y

    def __call__(self, t, y, rows):
        cfg, p = self.config, self.p
        aero, geo = cfg.aero, cfg.geometry
        tm = t - cfg.ignition_time
        mass, mdot, x_cm, inertia, c_da = self.mass_properties(t, rows)
        k_thrust, k_x_cp, k_c_a, k_c_n, k_c_r, ce, se = self._factors[rows].T
        thrust = np.where(tm >= 0, np.interp(tm, cfg.thrust.axis, cfg.thrust.data[:, 0]), 0.0) * k_thrust
        rho, temp, wind, h = self.atm(y[:, 2], rows)
        q = y[:, 3:7]
        r = _rotation(q, y[:, 13])
        v = y[:, 7:10] / mass[:, None]
        air = np.einsum("nji,nj->ni", r, v - wind)
        if self.on_rail:
            omega = np.zeros_like(air)
        else:
            omega = np.einsum("nji,nj->ni", r, y[:, 10:13]) / inertia
        sound = np.sqrt(GAMMA_AIR * R_AIR * temp)
        ax, ay, az = air.T
        wx, wy, wz = omega.T
        speed = np.sqrt(ax * ax + ay * ay + az * az)
        point = {"mach": speed / sound}
        if self._iterate:  # X_cp(alpha): start from the angle of attack at the CM
            point["alpha"] = _angle(az, speed)
        for _ in range(MAX_ALPHA_ITERATIONS):
            arm = aero.x_cp.many(point) * k_x_cp - x_cm
            cx, cy = ax - wy * arm, ay + wx * arm
            speed = np.sqrt(cx * cx + cy * cy + az * az)
            new_alpha = _angle(az, speed)
            converged = not self._iterate or np.all(np.abs(new_alpha - point["alpha"]) < ALPHA_TOLERANCE)
            point = {"alpha": new_alpha, "mach": speed / sound}
            if converged:
                break
        if self._needs_re:
            point["re"] = rho * speed * geo.x_rb / dynamic_viscosity(temp)
        qa = 0.5 * rho * speed * speed * geo.a_rb
        cos_alpha = np.where(speed > 0, az / np.where(speed > 0, speed, 1.0), 1.0)
        if aero.c_a_power_off is None:
            c_a = aero.c_a.many(point) * (cos_alpha if self._c_a_cos else 1.0)
        else:
            on = aero.c_a.many(point) * (cos_alpha if self._c_a_cos else 1.0)
            off = aero.c_a_power_off.many(point) * (cos_alpha if self._c_a_off_cos else 1.0)
            c_a = np.where(thrust > 0, on, off)
        f_axial = thrust - qa * c_a * k_c_a

        # Flow at the fin points (X_f, r_f, theta_i): the air plus omega x (point - CM), on the
        # tangential (lateral) and axial directions, then alpha_f,i = -asin(u_i . n_i / |u_i|).
        zf = x_cm - geo.x_f
        lat_x, lat_y, spin = (ax + wy * zf)[:, None], (ay - wx * zf)[:, None], (wz * geo.r_f)[:, None]
        cos_t, sin_t = self._fin_cos, self._fin_sin
        tangential = lat_y * cos_t - lat_x * sin_t + spin
        axial = az[:, None] + geo.r_f * (wx[:, None] * sin_t - wy[:, None] * cos_t)
        radial = lat_x * cos_t + lat_y * sin_t
        u = np.sqrt(tangential * tangential + axial * axial + radial * radial)
        # Where u = 0 the numerator is 0 too: the point sees no flow and contributes no angle.
        sine = (ce[:, None] * tangential - se[:, None] * axial) / np.where(u > 0, u, 1.0)
        inv_n = 1.0 / cos_t.size
        alpha_f = -np.arcsin(np.minimum(np.maximum(sine, -1.0), 1.0)).sum(axis=1) * inv_n
        v_f = u.sum(axis=1) * inv_n
        point["alpha_f"] = alpha_f

        body = np.zeros((y.shape[0], 3))  # force, body axes
        if not self.on_rail:
            torque = np.empty_like(body)
            perp = np.sqrt(cx * cx + cy * cy)
            fn = np.where(perp > 0, qa * aero.c_n.many(point) * k_c_n / np.where(perp > 0, perp, 1.0), 0.0)
            body[:, 0], body[:, 1] = -fn * cx, -fn * cy
            torque[:, 0] = arm * body[:, 1] - c_da * wx
            torque[:, 1] = -arm * body[:, 0] - c_da * wy
            torque[:, 2] = 0.5 * rho * v_f * v_f * geo.a_rb * aero.c_r.many(point) * k_c_r * geo.r_f
        body[:, 2] = f_axial
        force = np.einsum("nij,nj->ni", r, body)
        force[:, 2] -= mass * gravity(h)
        dydt = np.empty_like(y)
        dydt[:, 0:3] = v
        if self.on_rail:
            e = p.rail[rows]
            along = np.einsum("ni,ni->n", force, e)
            v_along = np.einsum("ni,ni->n", v, e)
            held = (v_along <= 0) & (along <= 0)
            along = np.where(held, 0.0, along + mdot * v_along)
            dydt[:, 3:7] = 0.0
            dydt[:, 7:10] = along[:, None] * e
            dydt[:, 10:14] = 0.0
        else:
            # The non-rolling frame turns with the body's pitch and yaw rates only; roll goes to phi.
            w_world = r[:, :, 0] * wx[:, None] + r[:, :, 1] * wy[:, None]
            for k, rate in enumerate(quat.derivative(*q.T, *w_world.T), start=3):
                dydt[:, k] = rate
            dydt[:, 7:10] = force + mdot[:, None] * v
            dydt[:, 10:13] = np.einsum("nij,nj->ni", r, torque)
            dydt[:, 13] = wz
        return dydt

    def velocity(self, t, y, rows):
        return y[:, 7:10] / self.mass_properties(t, rows)[0][:, None]


class BatchParachuteModel:
    """Point masses under drag areas, y (n, 6) = [X, P]; mass (N,) and c_d_area (N,) per flight."""

    def __init__(self, mass, c_d_area, atmosphere):
        self.mass, self.c_d_area, self.atm = mass, c_d_area, atmosphere

    def state(self, position, velocity, rows):
        return np.concatenate([position, self.mass[rows][:, None] * velocity], axis=1)

    def __call__(self, t, y, rows):
        m = self.mass[rows]
        rho, _, wind, h = self.atm(y[:, 2], rows)
        v = y[:, 3:6] / m[:, None]
        u = v - wind
        k = -0.5 * rho * np.linalg.norm(u, axis=1) * self.c_d_area[rows]
        out = np.empty_like(y)
        out[:, 0:3] = v
        out[:, 3:6] = k[:, None] * u
        out[:, 5] -= m * gravity(h)
        return out

    def velocity(self, t, y, rows):
        return y[:, 3:6] / self.mass[rows][:, None]
