"""
Scalar pure-Python kinematics of one leg at one configuration (no numpy per call).

The vectorised numpy functions of :mod:`hubo_kinematics.kinematics` cost tens of microseconds of
array overhead for a single configuration; the iterative IK and the node's per-request FK use
this hand-unrolled frame recursion instead (same modified-DH rows, same results to 1e-15).
Rotation and translation of each row are applied to the running frame's axes directly:
``RotX(alpha) TransX(a)`` then ``RotZ(theta)`` then ``TransZ(d)``.

>>> from hubo_description.model import load_model
>>> T, J = scalar_leg(load_model().leg('left')).pose_and_jacobian([0.0] * 6)
>>> T[:3, 3].round(12).tolist()
[0.125, 0.0, -1.277]
"""

import math

import numpy as np


class ScalarLeg:
    """Scalar (pure Python) kinematics of one leg at one configuration."""

    def __init__(self, leg):
        rows = []
        for i in range(7):
            ca, sa = math.cos(leg.alpha[i]), math.sin(leg.alpha[i])
            ca = 0.0 if abs(ca) < 1e-15 else ca
            sa = 0.0 if abs(sa) < 1e-15 else sa
            rows.append((ca, sa, float(leg.a[i]), float(leg.d[i]), float(leg.theta_offset[i])))
        self.rows = tuple(rows)
        self.lower = tuple(float(v) for v in leg.lower)
        self.upper = tuple(float(v) for v in leg.upper)
        # Upper bound of the distance from the frame-1 origin (the hip centre) to the foot tip.
        self.reach = float(sum(abs(leg.a[1:])) + sum(abs(leg.d[1:])))
        self.hip = (float(leg.a[0]), 0.0, float(leg.d[0]))

    def fk_jac(self, q):
        """Return the foot position (px, py, pz) and Jacobian columns [(jx, jy, jz)] * 6."""
        px, py, pz, cols, _ = self.pose_jac(q)
        return px, py, pz, cols

    def pose_jac(self, q):
        """Return foot position, Jacobian columns and rotation columns ((x), (y), (z))."""
        xx, xy, xz = 1.0, 0.0, 0.0
        yx, yy, yz = 0.0, 1.0, 0.0
        zx, zy, zz = 0.0, 0.0, 1.0
        px = py = pz = 0.0
        axes = []
        cos, sin = math.cos, math.sin
        for i, (ca, sa, a, d, off) in enumerate(self.rows):
            if a:
                px += a * xx
                py += a * xy
                pz += a * xz
            if sa:
                yx, yy, yz, zx, zy, zz = (ca * yx + sa * zx, ca * yy + sa * zy, ca * yz + sa * zz,
                                          ca * zx - sa * yx, ca * zy - sa * yy, ca * zz - sa * yz)
            th = off + q[i] if i < 6 else off
            if th:
                c, s = cos(th), sin(th)
                xx, xy, xz, yx, yy, yz = (c * xx + s * yx, c * xy + s * yy, c * xz + s * yz,
                                          c * yx - s * xx, c * yy - s * xy, c * yz - s * xz)
            if d:
                px += d * zx
                py += d * zy
                pz += d * zz
            if i < 6:
                axes.append((zx, zy, zz, px, py, pz))
        cols = []
        for zx, zy, zz, ox, oy, oz in axes:
            rx, ry, rz = px - ox, py - oy, pz - oz
            cols.append((zy * rz - zz * ry, zz * rx - zx * rz, zx * ry - zy * rx))
        return px, py, pz, cols, ((xx, xy, xz), (yx, yy, yz), (zx, zy, zz))

    def fk(self, q):
        """Return the foot position (px, py, pz) [m] in dh_base."""
        px, py, pz, _, _ = self.pose_jac(q)
        return px, py, pz

    def pose_and_jacobian(self, q):
        """Return T_dh_base_foot (4, 4) and the position Jacobian (3, 6) [m/rad] as arrays."""
        px, py, pz, cols, rot = self.pose_jac([float(v) for v in q])
        T = np.eye(4)
        T[:3, :3] = np.array(rot).T
        T[:3, 3] = (px, py, pz)
        return T, np.array(cols).T


_CACHE = {}


def scalar_leg(leg):
    """Return the cached :class:`ScalarLeg` of a LegModel."""
    entry = _CACHE.get(id(leg))
    if entry is None or entry[0] is not leg:
        entry = (leg, ScalarLeg(leg))
        _CACHE[id(leg)] = entry
    return entry[1]
