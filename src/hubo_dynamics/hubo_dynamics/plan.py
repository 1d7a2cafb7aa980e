"""
A published trajectory plan, interpolated, and the matching of joint-state samples to it.

Pure numpy, no ROS. A plan is K points (times [s], positions, velocities, accelerations (K, n)).
Between two points it is a Hermite polynomial: the cubic fixed by the positions and velocities
at both ends when its acceleration agrees with the plan's at either end (a cubic motion, whose
acceleration may jump at a knot: one JointTrajectory point can carry only one side of the jump),
else the quintic fixed by positions, velocities and accelerations at both ends (what
ros2_controllers does when accelerations are given); both from :mod:`hubo_description.hermite`,
in powers of the segment's normalised time. So the suite's cubic and quintic Hermite
motions are reproduced exactly for any spacing of the points, as long as their knots are points.
Before the first point and after the last the plan holds that point's state.

Matching: a sample (q, qd) matches the plan when some time t in the plan gives
``max|q(t) - q| <= position_tolerance`` and ``max|qd(t) - qd| <= velocity_tolerance``; its
acceleration is then ``qdd(t)`` of the plan. The time is, in this order: the stamp's plan time
``stamp - start_stamp`` (hubo_trajectory stamps the plan with its start time and each
/joint_states sample with its sample time); else a Gauss-Newton search on the weighted residual
from a predicted time (the previous match plus the stamp step), else from the nearest state of a
table sampled four times per segment. The state search also holds for streams stamped otherwise.
A sample at rest on the last point of a plan that ends at rest is a hold: zero acceleration.
Elsewhere a sample at a point with a jump of acceleration gets that point's (one-sided) value.
"""

import bisect
import copy

from hubo_description.errors import PlanError
from hubo_description.hermite import cubic_power_coefficients, quintic_power_coefficients
import numpy as np

_SUBSAMPLES = 4
_ITERATIONS = 8
_TIME_RESOLUTION = 1e-9  # s: Gauss-Newton stops below this step
_ACC_CONSISTENCY = 1e-6  # relative: a segment is cubic when an end acceleration agrees this well


def _segment_coefficients(h, p, v, a):
    """Per segment (6, K-1, n): the cubic Hermite if consistent with one end's acceleration."""
    cubic = cubic_power_coefficients(h, p[:-1], v[:-1], p[1:], v[1:])
    a0c, a1c = 2.0 * cubic[2] / (h * h), (2.0 * cubic[2] + 6.0 * cubic[3]) / (h * h)
    tol = _ACC_CONSISTENCY * (1.0 + np.max(np.abs(a)))
    err0 = np.max(np.abs(a0c - a[:-1]), axis=1)
    err1 = np.max(np.abs(a1c - a[1:]), axis=1)
    use_cubic = (np.minimum(err0, err1) <= tol)[None, :, None]
    quintic = quintic_power_coefficients(h, p[:-1], v[:-1], a[:-1], p[1:], v[1:], a[1:])
    return np.where(use_cubic, np.concatenate([cubic, np.zeros_like(cubic[:2])]), quintic)


class Plan:
    """A trajectory plan: interpolation and sample matching (see the module docstring)."""

    def __init__(self, times, positions, velocities, accelerations,
                 position_tolerance=1e-5, velocity_tolerance=1e-4, start_stamp=None):
        """
        Plan from K points; tolerances [rad] and [rad/s] decide what matches.

        ``start_stamp`` [s]: the stamp of plan time 0 (the plan's header stamp), when known.
        """
        self.times = np.asarray(times, dtype=float)
        arrays = [np.asarray(x, dtype=float) for x in (positions, velocities, accelerations)]
        k = len(self.times)
        if k < 1 or any(x.ndim != 2 or x.shape[0] != k or x.shape != arrays[0].shape
                        for x in arrays):
            raise PlanError('positions, velocities, accelerations must be (K, n), K = len(times)')
        if not all(np.all(np.isfinite(x)) for x in [self.times, *arrays]):
            raise PlanError('plan values must be finite')
        if np.any(np.diff(self.times) <= 0.0):
            raise PlanError('plan times must increase strictly')
        self.positions, self.velocities, self.accelerations = arrays
        self.position_tolerance = float(position_tolerance)
        self.velocity_tolerance = float(velocity_tolerance)
        p, v, a = arrays
        self._h = np.diff(self.times)
        h = self._h[:, None]
        self._coef = _segment_coefficients(h, p, v, a)
        self._last = None  # (plan time, stamp) of the last match
        self.start_stamp = None if start_stamp is None else float(start_stamp)
        self._rests_at_end = bool(np.all(np.abs(v[-1]) <= self.velocity_tolerance))
        self._coef_t = np.ascontiguousarray(np.moveaxis(self._coef, 1, 0))  # (K-1, 6, n)
        self._times_list, self._h_list = self.times.tolist(), self._h.tolist()
        fractions = np.arange(_SUBSAMPLES) / _SUBSAMPLES
        grid = np.concatenate([self.times[:-1, None] + self._h[:, None] * fractions[None, :]]
                              ).ravel() if k > 1 else np.zeros(0)
        self._grid = np.append(grid, self.times[-1])
        q, qd, _ = self.state(self._grid)
        self._table = np.hstack([q / self.position_tolerance, qd / self.velocity_tolerance])

    def restamped(self, start_stamp):
        """
        Return the same plan with plan time 0 at ``start_stamp`` [s] (no recomputation).

        A looping motion republishes its plan at every pass with the pass's start stamp.

        >>> plan = Plan([0.0, 2.0], [[0.0], [3.0]], [[0.0], [3.0]], [[1.5], [1.5]],
        ...             start_stamp=5.0)
        >>> later = plan.restamped(7.0)
        >>> later.start_stamp, plan.start_stamp, later.match([0.75], [1.5], 8.0)[0]
        (7.0, 5.0, 1.0)
        """
        other = copy.copy(self)
        other.start_stamp = None if start_stamp is None else float(start_stamp)
        other._last = None
        return other

    @property
    def duration(self):
        """Time of the last point [s]."""
        return float(self.times[-1])

    def state(self, t):
        """
        Plan positions, velocities, accelerations at times ``t`` (M,) -> three (M, n) arrays.

        >>> plan = Plan([0.0, 2.0], [[0.0], [3.0]], [[0.0], [3.0]], [[1.5], [1.5]])
        >>> [float(x[0, 0]) for x in plan.state([1.0])]
        [0.75, 1.5, 1.5]
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        n_seg = len(self._h)
        if n_seg == 0:
            return tuple(np.repeat(x[:1], len(t), axis=0) for x in
                         (self.positions, self.velocities, self.accelerations))
        seg = np.clip(np.searchsorted(self.times, t, side='right') - 1, 0, n_seg - 1)
        h = self._h[seg][:, None]
        s = np.clip((t - self.times[seg]) / self._h[seg], 0.0, 1.0)[:, None]
        c = self._coef[:, seg]  # (6, M, n)
        q = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
        dq = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))
        ddq = 2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))
        inside = ((t >= self.times[0]) & (t <= self.times[-1]))[:, None]
        dq = np.where(inside, dq / h, 0.0)
        ddq = np.where(inside, ddq / (h * h), 0.0)
        return q, dq, ddq

    def _state1(self, t):
        """:meth:`state` at one time ``t`` [s]: three (n,) arrays, scalar fast path."""
        if len(self._h) == 0 or t <= self.times[0] or t >= self.times[-1]:
            return tuple(x[0] for x in self.state(t))
        seg = min(bisect.bisect_right(self._times_list, t) - 1, len(self._h) - 1)
        h = self._h_list[seg]
        s = (t - self._times_list[seg]) / h
        s2, s3, s4 = s * s, s * s * s, s * s * s * s
        d1, d2 = 1.0 / h, 1.0 / (h * h)
        # Rows: the power basis of q and its first and second time derivatives; one product.
        basis = np.array(((1.0, s, s2, s3, s4, s4 * s),
                          (0.0, d1, 2.0 * s * d1, 3.0 * s2 * d1, 4.0 * s3 * d1, 5.0 * s4 * d1),
                          (0.0, 0.0, 2.0 * d2, 6.0 * s * d2, 12.0 * s2 * d2, 20.0 * s3 * d2)))
        q, dq, ddq = basis @ self._coef_t[seg]
        return q, dq, ddq

    def _refine(self, t, q, qd):
        """
        Gauss-Newton on the weighted residual from time ``t``; returns (t, matched, qdd).

        Iterates until the time step is below ``_TIME_RESOLUTION`` (so the acceleration is that
        of the best time, not of the first one inside the tolerances), then checks the match.
        """
        wp, wv = 1.0 / self.position_tolerance, 1.0 / self.velocity_tolerance
        t0, t1 = self.times[0], self.times[-1]
        for _ in range(_ITERATIONS):
            pq, pqd, pqdd = self._state1(t)
            jac = np.concatenate([pqd * wp, pqdd * wv])
            res = np.concatenate([(pq - q) * wp, (pqd - qd) * wv])
            jj = jac @ jac
            t_new = t if jj <= 0.0 else min(max(t - (jac @ res) / jj, t0), t1)
            if abs(t_new - t) < _TIME_RESOLUTION:
                break  # the state at t is the answer
            t = t_new
        else:
            pq, pqd, pqdd = self._state1(t)
        if self._close(pq, pqd, q, qd):
            return float(t), True, pqdd
        return t, False, None

    def _close(self, pq, pqd, q, qd):
        return bool(np.abs(pq - q).max() <= self.position_tolerance
                    and np.abs(pqd - qd).max() <= self.velocity_tolerance)

    def _hold(self, t, qdd):
        """Zero acceleration at and after the last point of a plan that ends at rest (a hold)."""
        return np.zeros_like(qdd) if t >= self.times[-1] and self._rests_at_end else qdd

    def match(self, q, qd, stamp=None):
        """
        Plan time and acceleration of a sample: ``(t, qdd)`` or ``(None, None)``.

        ``q`` (n,) [rad], ``qd`` (n,) [rad/s], ``stamp`` [s] (optional). Candidates, first match
        wins: the plan time ``stamp - start_stamp`` (no search; outside the plan, the hold of the
        first/last point); the time predicted from the last match; a search from the three
        nearest table states. A plan that ends at rest holds its last point: a match at or
        after it has zero acceleration (the last point's own acceleration is the motion's
        one-sided end value, which a held pose does not have).

        >>> plan = Plan([0.0, 2.0], [[0.0], [3.0]], [[0.0], [3.0]], [[1.5], [1.5]])
        >>> t, qdd = plan.match([0.75], [1.5])
        >>> round(float(t), 9), float(qdd[0])
        (1.0, 1.5)
        >>> plan.match([0.75], [0.0])
        (None, None)
        """
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        if self.start_stamp is not None and stamp is not None:
            t = stamp - self.start_stamp  # the plan time the stamp says: a hold outside the plan
            pq, pqd, pqdd = self._state1(t)
            if self._close(pq, pqd, q, qd):
                self._last = (min(max(t, self.times[0]), self.times[-1]), stamp)
                return float(t), self._hold(t, pqdd)
        if self._last is not None and stamp is not None:
            t_pred = self._last[0] + (stamp - self._last[1])
            t, ok, qdd = self._refine(min(max(t_pred, self.times[0]), self.times[-1]), q, qd)
            if ok:
                self._last = (t, stamp)
                return t, self._hold(t, qdd)
        x = np.concatenate([q / self.position_tolerance, qd / self.velocity_tolerance])
        order = np.argsort(np.einsum('ij,ij->i', self._table - x, self._table - x))
        for k in order[:3]:
            t, ok, qdd = self._refine(self._grid[k], q, qd)
            if ok:
                self._last = (t, stamp if stamp is not None else t)
                return t, self._hold(t, qdd)
        return None, None
