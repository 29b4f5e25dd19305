"""Unit quaternions Q = [s, vx, vy, vz] (scalar first, as in the paper's eq. (1)).

Compiled (numba) for the dynamics, on scalars; callable from Python as well.
"""
from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike


@njit(cache=True, error_model="numpy")
def rotation_matrix(s, vx, vy, vz):
    """Rotation matrix of the quaternion normalised, Q / |Q|, eq. (2), as a row-major 9-tuple.

    R maps body-frame vectors to world-frame vectors: x_world = R x_body.
    The integrator's trial states are not unit quaternions (the projection comes after a step), and
    eq. (2) as printed, applied to one of norm^2 1 + e, is (1 + e) R - e I: the identity part tilts the
    body frame by e times the rocket's tilt, an angle of attack that is not there, which a rocket
    rolling at 50 rad/s feels as a torque that changes within a step (its steps were 4x shorter).
    """
    xx, yy, zz, xy, xz, yz, sx, sy, sz = vx * vx, vy * vy, vz * vz, vx * vy, vx * vz, vy * vz, s * vx, s * vy, s * vz
    k = 2.0 / (s * s + xx + yy + zz)
    return (
        1.0 - k * (yy + zz), k * (xy - sz), k * (xz + sy),
        k * (xy + sz), 1.0 - k * (xx + zz), k * (yz - sx),
        k * (xz - sy), k * (yz + sx), 1.0 - k * (xx + yy),
    )


@njit(cache=True, error_model="numpy")
def rotate(r, x, y, z):
    """R (x, y, z): body to world."""
    return (r[0] * x + r[1] * y + r[2] * z, r[3] * x + r[4] * y + r[5] * z, r[6] * x + r[7] * y + r[8] * z)


@njit(cache=True, error_model="numpy")
def rotate_inverse(r, x, y, z):
    """R^T (x, y, z): world to body."""
    return (r[0] * x + r[3] * y + r[6] * z, r[1] * x + r[4] * y + r[7] * z, r[2] * x + r[5] * y + r[8] * z)


@njit(cache=True, error_model="numpy")
def rolled(r, c, s):
    """R Rz(phi) (c = cos phi, s = sin phi): the frame of R turned by phi about its own z axis."""
    return (c * r[0] + s * r[1], c * r[1] - s * r[0], r[2],
            c * r[3] + s * r[4], c * r[4] - s * r[3], r[5],
            c * r[6] + s * r[7], c * r[7] - s * r[6], r[8])


@njit(cache=True, error_model="numpy")
def with_roll(q, phi):
    """The quaternion q [s, v] turned by phi (rad) about its own z axis: q (cos phi/2, 0, 0, sin phi/2)."""
    c, s = np.cos(0.5 * phi), np.sin(0.5 * phi)
    return np.array([q[0] * c - q[3] * s, q[1] * c + q[2] * s, q[2] * c - q[1] * s, q[3] * c + q[0] * s])


@njit(cache=True, error_model="numpy")
def derivative(s, vx, vy, vz, wx, wy, wz):
    """Quaternion rate for a world-frame angular velocity omega, eqs. (7)-(9).

    The paper's (7) drops the sign: s_dot = -1/2 omega . v (from Q_dot = 1/2 [0, omega] Q).
    """
    return (
        -0.5 * (wx * vx + wy * vy + wz * vz),
        0.5 * (s * wx + wy * vz - wz * vy),
        0.5 * (s * wy + wz * vx - wx * vz),
        0.5 * (s * wz + wx * vy - wy * vx),
    )


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hamilton product a b (the rotation b, then a) of quaternions [s, v]."""
    s1, x1, y1, z1 = a
    s2, x2, y2, z2 = b
    return np.array([s1 * s2 - x1 * x2 - y1 * y2 - z1 * z2, s1 * x2 + x1 * s2 + y1 * z2 - z1 * y2,
                     s1 * y2 - x1 * z2 + y1 * s2 + z1 * x2, s1 * z2 + x1 * y2 - y1 * x2 + z1 * s2])


def from_two_vectors(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """The unit quaternion of the shortest rotation taking unit vector a onto unit vector b."""
    ax, ay, az = a
    bx, by, bz = b
    dot = ax * bx + ay * by + az * bz
    if dot < -1.0 + 1e-12:
        # Antiparallel: any axis normal to a will do.
        axis = np.cross(a, (1.0, 0.0, 0.0) if abs(ax) < 0.9 else (0.0, 1.0, 0.0))
        axis /= np.linalg.norm(axis)
        return np.array([0.0, *axis])
    q = np.array([1.0 + dot, ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx])
    return q / np.linalg.norm(q)


@njit(cache=True, error_model="numpy")
def from_vertical(bx, by, bz):
    """The unit quaternion of the shortest rotation taking the vertical (0, 0, 1) onto the unit vector b
    (not straight down): a rocket on a tower pointing along b."""
    q = np.array([1.0 + bz, -by, bx, 0.0])
    return q / np.sqrt(np.sum(q * q))
