"""
A 12-joint trajectory plan: a sequence of segments sampled at arbitrary times (no clock).

A :class:`Plan` is built from segments that each know how to evaluate themselves on
``tau`` [s] measured from their own start: :class:`HermiteSegment` (report section D, cubic or
quintic between two configurations) and :class:`SplineSegment` (a clamped cubic spline through
IK samples, used by the Cartesian kick). Times are plain floats [s] from the plan start; the
plan never reads a clock.

Behaviour outside the plan: before 0 the plan holds its first configuration (zero velocity);
after ``duration`` it holds the last one, or, when ``loop`` is set, repeats its looped part
``[loop_start, duration]`` forever: plan time t > duration maps to
``loop_start + (t - loop_start) mod loop_period``.
"""

import bisect
from dataclasses import dataclass, field

from hubo_description.hermite import (hermite_coefficients, hermite_to_power, Interpolation,
                                      power_evaluate)
import numpy as np

from .exceptions import JointLimitError, PlanError

CONTINUITY_TOL = 1e-9
CHECK_CHUNK = 20_000  # samples per block of the limit check (bounded memory)


@dataclass(frozen=True)
class HermiteSegment:
    """theta(tau) = sum_k a_k H_k(tau / duration), coefficients (degree + 1, J)."""

    coefficients: np.ndarray
    duration: float
    label: str = ''
    _power: np.ndarray = field(init=False, repr=False, compare=False)
    _d1: np.ndarray = field(init=False, repr=False, compare=False)
    _d2: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        # The same polynomial in powers of x = tau / duration, and its time derivatives.
        c = hermite_to_power(self.coefficients)
        k = np.arange(c.shape[0])[:, None]
        d1 = (c * k)[1:] / self.duration
        d2 = (d1 * k[:-1])[1:] / self.duration
        object.__setattr__(self, '_power', c)
        object.__setattr__(self, '_d1', d1)
        object.__setattr__(self, '_d2', d2)

    @classmethod
    def between(cls, q0, q1, duration, v0=0.0, v1=0.0, acc0=0.0, acc1=0.0,
                interpolation=Interpolation.CUBIC, label=''):
        """Build the segment q0 [rad] (v0 [rad/s]) -> q1 (v1) lasting ``duration`` [s]."""
        a = hermite_coefficients(q0, q1, duration, v0, v1, acc0, acc1, interpolation)
        return cls(coefficients=a, duration=float(duration), label=label)

    @property
    def knots(self):
        """Return the times [s] the published plan must contain (none: a polynomial)."""
        return np.zeros(0)

    def evaluate(self, tau):
        """Positions, velocities, accelerations, each (n, J), at ``tau`` [s] from the start."""
        return power_evaluate(self._power, self.duration, tau)

    def evaluate_one(self, tau):
        """Evaluate (q, qd, qdd), each (J,), at one time ``tau`` [s] (fast path of a timer)."""
        if tau < 0.0 or tau > self.duration:
            q = self._power.sum(axis=0) if tau > self.duration else self._power[0]
            return q.copy(), np.zeros(q.size), np.zeros(q.size)
        x = tau / self.duration
        n = self._power.shape[0]
        powers = x ** np.arange(n)
        return powers @ self._power, powers[:n - 1] @ self._d1, powers[:n - 2] @ self._d2


SPLINE_C2 = 'spline'
SPLINE_PCHIP = 'pchip'


def import_spline_support():
    """
    Import what a :class:`SplineSegment` needs (scipy.interpolate), and return.

    A node calls it in a background thread once it runs: the first kick then plans in tens of
    milliseconds instead of stalling the stream for the 1.5-3 s of the import.
    """
    import scipy.interpolate  # noqa: F401 - imported for its side effect (sys.modules)


@dataclass(frozen=True)
class SplineSegment:
    """
    Interpolant through samples ``positions`` (m, J) at ``times``, zero velocity at both ends.

    ``method`` ``'spline'`` (default): clamped cubic spline, C2 (continuous accelerations).
    ``'pchip'``: shape-preserving piecewise cubic Hermite (PCHIP slopes, end slopes set to zero),
    C1 only, but it never overshoots the samples (so it stays inside limits the samples respect).
    ``times`` [s] (m,) start at 0 and increase strictly. Outside [0, times[-1]] it holds.
    """

    times: np.ndarray
    positions: np.ndarray
    label: str = ''
    method: str = SPLINE_C2
    _spline: object = field(init=False, repr=False, compare=False)
    _breaks: list = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        times = np.asarray(self.times, dtype=float)
        positions = np.asarray(self.positions, dtype=float)
        if times[0] != 0.0 or np.any(np.diff(times) <= 0.0):
            raise PlanError('spline sample times must start at 0 and increase strictly')
        # Imported here: scipy.interpolate takes 1.5 s to import, paid by every node start
        # although only the Cartesian kick builds a spline (a node imports it in the background
        # once it runs: import_spline_support).
        from scipy.interpolate import CubicHermiteSpline, CubicSpline, PchipInterpolator
        if self.method == SPLINE_C2:
            spline = CubicSpline(times, positions, axis=0, bc_type='clamped')
        elif self.method == SPLINE_PCHIP:
            slopes = PchipInterpolator(times, positions, axis=0).derivative()(times)
            slopes[0] = slopes[-1] = 0.0
            spline = CubicHermiteSpline(times, positions, slopes, axis=0)
        else:
            raise PlanError(f'unknown spline method {self.method!r}')
        object.__setattr__(self, '_spline', spline)
        object.__setattr__(self, '_breaks', [float(v) for v in spline.x])

    @property
    def duration(self):
        """Duration [s] of the segment."""
        return float(self.times[-1])

    @property
    def knots(self):
        """Return the sample times [s], where the path is exactly the sampled one (the IK's)."""
        return np.asarray(self.times, dtype=float)

    def evaluate(self, tau):
        """Positions, velocities, accelerations, each (n, J), at ``tau`` [s] from the start."""
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        inside = ((tau >= 0.0) & (tau <= self.duration))[:, None]
        x = np.clip(tau, 0.0, self.duration)
        q = self._spline(x)
        qd = np.where(inside, self._spline(x, 1), 0.0)
        qdd = np.where(inside, self._spline(x, 2), 0.0)
        return q, qd, qdd

    def evaluate_one(self, tau):
        """Evaluate (q, qd, qdd), each (J,), at one time ``tau`` [s] (fast path of a timer)."""
        inside = 0.0 <= tau <= self.duration
        x = min(max(tau, 0.0), self.duration)
        i = min(max(bisect.bisect_right(self._breaks, x) - 1, 0), len(self._breaks) - 2)
        c = self._spline.c[:, i, :]  # (4, J), highest power first, in x - x_i
        dx = x - self._breaks[i]
        q = ((c[0] * dx + c[1]) * dx + c[2]) * dx + c[3]
        if not inside:
            return q, np.zeros(q.size), np.zeros(q.size)
        return q, (3.0 * c[0] * dx + 2.0 * c[1]) * dx + c[2], 6.0 * c[0] * dx + 2.0 * c[1]


@dataclass(frozen=True)
class PlanSample:
    """Joint state of a plan at times ``t`` [s] (n,): q [rad], qd [rad/s], qdd [rad/s^2] (n, J)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


class Plan:
    """
    A motion: segments played one after the other, optionally looping over a tail of them.

    ``segments[loop_from:]`` is the looped part (the motion body without the blend-in). A loop
    must end in the state it starts from (position and velocity), so that it repeats
    continuously; this is checked.
    """

    def __init__(self, joint_names, segments, name='', loop=False, loop_from=0, speed=1.0):
        if not segments:
            raise PlanError('a plan needs at least one segment')
        self.joint_names = tuple(joint_names)
        self.segments = tuple(segments)
        self.name = name
        self.speed = float(speed)   # the playback speed it was planned for (1.0 = nominal)
        self.loop = bool(loop)
        self.loop_from = int(loop_from)
        durations = np.array([s.duration for s in self.segments], dtype=float)
        self.starts = np.concatenate(([0.0], np.cumsum(durations)[:-1]))
        self._starts = [float(v) for v in self.starts]
        self.duration = float(np.sum(durations))
        self.loop_start = float(self.starts[self.loop_from]) if self.loop_from < len(
            self.segments) else self.duration
        if self.loop:
            if self.loop_period <= 0.0:
                raise PlanError('a looping plan needs a looped part of positive duration')
            first = self.sample(self.loop_start)
            last = self.sample(self.duration)
            if (np.max(np.abs(first.q - last.q)) > CONTINUITY_TOL
                    or np.max(np.abs(first.qd - last.qd)) > CONTINUITY_TOL):
                raise PlanError(f'motion {name!r} cannot loop: it does not end where it starts')

    @property
    def loop_period(self):
        """Duration [s] of the looped part."""
        return self.duration - self.loop_start

    @property
    def boundaries(self):
        """Segment boundary times [s] (n_segments + 1,), from 0 to ``duration``."""
        return np.append(self.starts, self.duration)

    def body(self):
        """Return the looped part alone as a plan (its time 0 = ``loop_start`` of this one)."""
        return Plan(self.joint_names, self.segments[self.loop_from:], name=self.name,
                    loop=self.loop, loop_from=0, speed=self.speed)

    def local_time(self, t):
        """Map plan times ``t`` [s] into one pass [0, duration] (periodic if looping)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not self.loop:
            return t
        after = t > self.duration
        wrapped = self.loop_start + np.mod(t - self.loop_start, self.loop_period)
        return np.where(after, wrapped, t)

    def pass_index(self, t):
        """Count the completed passes of the looped part at plan time ``t`` [s] (0 at first)."""
        if not self.loop or t <= self.duration:
            return 0
        return int(np.floor((t - self.loop_start) / self.loop_period))

    def sample(self, t):
        """Vectorised :class:`PlanSample` at plan times ``t`` [s] (scalar or (n,))."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        local = self.local_time(t)
        index = np.clip(np.searchsorted(self.starts, local, side='right') - 1,
                        0, len(self.segments) - 1)
        n_joints = len(self.joint_names)
        q = np.empty((t.size, n_joints))
        qd = np.empty_like(q)
        qdd = np.empty_like(q)
        for i in np.unique(index):
            mask = index == i
            q[mask], qd[mask], qdd[mask] = self.segments[i].evaluate(local[mask] - self.starts[i])
        return PlanSample(t=t, q=q, qd=qd, qdd=qdd)

    def sample_one(self, t):
        """Evaluate (q, qd, qdd), each (J,), at one plan time ``t`` [s], like :meth:`sample`."""
        if self.loop and t > self.duration:
            t = self.loop_start + (t - self.loop_start) % self.loop_period
        i = min(max(bisect.bisect_right(self._starts, t) - 1, 0), len(self.segments) - 1)
        return self.segments[i].evaluate_one(t - self._starts[i])

    def times(self, dt):
        """
        Return the sample times [s] of the published plan.

        A grid of step ``dt`` [s] over [0, duration], every segment boundary and every segment
        knot (e.g. the IK samples of a kick).
        """
        if not np.isfinite(dt) or dt <= 0.0:
            raise PlanError(f'plan sample step must be > 0 s, got {dt}')
        n = int(np.floor(self.duration / dt + 1e-9))
        pieces = [np.arange(n + 1) * dt, self.boundaries]
        pieces += [start + seg.knots for start, seg in zip(self.starts, self.segments)]
        times = np.unique(np.clip(np.concatenate(pieces), 0.0, self.duration))
        # Drop near-duplicates (grid points within 1 us of a boundary or knot).
        keep = np.concatenate(([True], np.diff(times) > 1e-6))
        return times[keep]

    def tabulate(self, dt, t_from=0.0):
        """:class:`PlanSample` on :meth:`times` (dt) restricted to [t_from, duration]."""
        times = self.times(dt)
        return self.sample(times[times >= t_from - 1e-12])

    def check(self, lower, upper, dt):
        """
        Raise unless every sample on :meth:`times` (dt) is finite and inside [lower, upper].

        ``lower``, ``upper`` [rad] (J,) in ``joint_names`` order. Nothing is clipped.
        """
        times = self.times(dt)
        for chunk in range(0, times.size, CHECK_CHUNK):
            s = self.sample(times[chunk:chunk + CHECK_CHUNK])
            for label, values in (('position', s.q), ('velocity', s.qd),
                                  ('acceleration', s.qdd)):
                if not np.all(np.isfinite(values)):
                    raise PlanError(f'motion {self.name!r}: non-finite {label} in the plan')
            low = s.q < np.asarray(lower) - 1e-12
            high = s.q > np.asarray(upper) + 1e-12
            bad = low | high
            if np.any(bad):
                k, j = np.argwhere(bad)[0]
                limit = lower[j] if low[k, j] else upper[j]
                raise JointLimitError(
                    f'motion {self.name!r}: {self.joint_names[j]} reaches {s.q[k, j]:.4f} rad '
                    f'({np.degrees(s.q[k, j]):.1f} deg) at t = {s.t[k]:.3f} s, beyond its limit '
                    f'{limit:.4f} rad ({np.degrees(limit):.1f} deg)')
