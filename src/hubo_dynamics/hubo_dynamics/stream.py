"""
The torque stream's per-message logic, without ROS: parameters, joint order, sample arrays.

A /joint_states sample gives q [rad] and optionally qd [rad/s] of the 12 suite joints in any
order (:class:`JointOrder` maps them to the suite order); its acceleration qdd [rad/s^2] comes from
the plan it matches or from the filtered finite difference, per :class:`AccelerationSource`
(:func:`sample_motion`); :class:`LegTorques` gives the torques. A message that cannot be used
raises :class:`Rejected`, whose text is the kind of problem the node counts and logs
(:class:`RejectLog`). :class:`StreamInput` is the input side the torque and balance nodes share.
"""

import collections
import enum
import math
import time

from hubo_common.cdr import JointStateReader
from hubo_common.params import DOUBLE, DOUBLE_ARRAY, ParamSpec, STRING
from hubo_common.timing import duration_to_seconds
from hubo_description import registry
from hubo_description.errors import PlanError
import numpy as np

from .differentiation import FilteredDifferentiator
from .leg_dynamics import N_LINKS
from .plan import Plan


class AccelerationSource(enum.Enum):
    """Where the acceleration of a sample comes from."""

    AUTO = 'auto'                        # plan when the sample matches it, else finite difference
    PLAN = 'plan'                        # plan only: unmatched samples are skipped
    FINITE_DIFFERENCE = 'finite_difference'


_MASS_TEXT = '6 link masses [kg] >= 0, DH order (default: the model file estimates), '

SPECS = (
    ParamSpec('gravity', DOUBLE, 'gravity [m/s^2], base acceleration +g along z0', 0.0, 100.0),
    *(ParamSpec(f'link_masses_{side}', DOUBLE_ARRAY, f'{_MASS_TEXT}{side} leg', low=0.0,
                length=6) for side in registry.LEGS),
    ParamSpec('acceleration_source', STRING, 'auto (plan when matched, else finite difference) '
              '| plan (unmatched samples skipped) | finite_difference',
              choices=tuple(s.value for s in AccelerationSource),
              default=AccelerationSource.AUTO.value),
    ParamSpec('filter_time_constant', DOUBLE, 'finite-difference low-pass time constant [s]',
              0.0, 10.0, default=0.01),
    ParamSpec('plan_position_tolerance', DOUBLE, 'plan match tolerance on positions [rad]',
              1e-12, 1.0, default=1e-5),
    ParamSpec('plan_velocity_tolerance', DOUBLE, 'plan match tolerance on velocities [rad/s]',
              1e-12, 10.0, default=1e-4),
)
"""The node's parameters; gravity and the link masses default to the model's (model_defaults)."""


def model_defaults(model):
    """Return the defaults of :data:`SPECS` that come from ``model`` (RobotModel)."""
    out = {'gravity': model.gravity}
    out.update({f'link_masses_{side}': model.legs[side].link_mass.tolist()
                for side in registry.LEGS})
    return out


class Rejected(ValueError):
    """A message that cannot be used; the text is its kind ('unknown joint names', ...)."""


class JointOrder:
    """
    Index of each suite joint in a message's joint names; the last order is cached.

    >>> order = JointOrder(['a', 'b'])
    >>> order(['b', 'a']).tolist()
    [1, 0]
    >>> order(['a', 'c'])
    Traceback (most recent call last):
    ...
    hubo_dynamics.stream.Rejected: unknown joint names
    """

    def __init__(self, names):
        """Map to the suite joint ``names`` (in suite order)."""
        self.names = tuple(names)
        self._index = {name: i for i, name in enumerate(self.names)}
        self._cache = (None, None)

    def __call__(self, names):
        """Return the index array into ``names`` of each suite joint; Rejected if there is none."""
        names = tuple(names)
        if self._cache[0] == names:
            return self._cache[1]
        if any(n not in self._index for n in names):
            raise Rejected('unknown joint names')
        if len(set(names)) != len(names) or len(names) != len(self.names):
            raise Rejected('missing or duplicate joints')
        order = np.array([names.index(n) for n in self.names])
        self._cache = (names, order)
        return order


def joint_arrays(order, position, velocity):
    """
    Return (q, qd) in suite order of a JointState's arrays (qd None without velocities).

    Rejected: array lengths that do not match the names, or NaN/inf.
    """
    n = len(order)
    if len(position) != n or len(velocity) not in (0, n):
        raise Rejected('wrong array lengths')
    q = np.asarray(position, dtype=float)[order]
    qd = np.asarray(velocity, dtype=float)[order] if len(velocity) else None
    if not np.isfinite(q).all() or (qd is not None and not np.isfinite(qd).all()):
        raise Rejected('non-finite values')
    return q, qd


def sample_motion(source, differentiator, plan, stamp, q, qd):
    """
    Return (qd, qdd) used for the torques of a sample at ``stamp`` [s].

    ``differentiator`` (FilteredDifferentiator) always sees the sample, so that its filter is
    current when the source changes; ``plan`` (hubo_dynamics.plan.Plan or None) gives qdd when
    the sample matches it and the source allows it. Rejected when the source is
    :attr:`AccelerationSource.PLAN` and no plan gives the acceleration.
    """
    qd_used, qdd, _ = differentiator.update(stamp, q, qd)
    if source is not AccelerationSource.FINITE_DIFFERENCE and qd is not None \
            and plan is not None:
        t, qdd_plan = plan.match(q, qd, stamp)
        if t is not None:
            return qd_used, qdd_plan
        if source is AccelerationSource.PLAN:
            raise Rejected('sample does not match the plan')
    elif source is AccelerationSource.PLAN:
        raise Rejected('no plan (or no velocities) for acceleration_source=plan')
    return qd_used, qdd


class LegTorques:
    """
    Joint torques [N m] (12,) of both legs for one sample in suite order, on Python floats.

    The per-message form of :func:`hubo_dynamics.rnea.rnea_fast` for both legs: one conversion
    of each (12,) input to floats, both legs' generated kernels, one output array. ``legs``:
    {side: LegDynamics}; ``gravity`` [m/s^2]; call with q [rad], qd [rad/s], qdd [rad/s^2]
    (12,) in suite order.
    """

    def __init__(self, legs, gravity):
        """Torques of ``legs`` ({side: LegDynamics}) under ``gravity`` [m/s^2]."""
        self.gravity = float(gravity)
        self._kernels = tuple(legs[side].kernel for side in registry.LEGS)
        self._offsets = np.concatenate([legs[side].theta_offset[:N_LINKS]
                                        for side in registry.LEGS])

    def __call__(self, q, qd, qdd):
        """Return the torques (12,) [N m] of the sample (q, qd, qdd)."""
        theta = (self._offsets + q).tolist()
        cos, sin = [math.cos(t) for t in theta], [math.sin(t) for t in theta]
        qd, qdd = np.asarray(qd, dtype=float).tolist(), np.asarray(qdd, dtype=float).tolist()
        g, (left, right) = self.gravity, self._kernels
        return np.array((*left(*cos[:6], *sin[:6], *qd[:6], *qdd[:6], g),
                         *right(*cos[6:], *sin[6:], *qd[6:], *qdd[6:], g)), dtype=float)


def plan_arrays(points, order):
    """
    Return (times [s], positions, velocities, accelerations (K, n)) of JointTrajectoryPoints.

    The columns in suite order (``order`` from :class:`JointOrder`). ValueError or IndexError
    for ragged or missing arrays.
    """
    fields = [np.array([getattr(pt, f) for pt in points], dtype=float)
              for f in ('positions', 'velocities', 'accelerations')]
    times = [duration_to_seconds(pt.time_from_start) for pt in points]
    return (times, *(x[:, order] for x in fields))


class RejectLog:
    """
    Count the messages a node skips, per kind, and log each kind once, then every ``period`` s.

    ``log(text)`` writes a warning (the node's logger); ``clock()`` [s] is monotonic.

    >>> lines = []
    >>> log = RejectLog(lines.append, period=5.0, clock=iter([0.0, 1.0, 6.0]).__next__)
    >>> for kind in ('NaN', 'NaN', 'NaN'):
    ...     log(kind)
    >>> lines
    ['skipped message: NaN (1 so far)', 'skipped message: NaN (3 so far)']
    """

    def __init__(self, log, period=5.0, clock=None):
        """Log with ``log``, each kind at most every ``period`` [s] of ``clock``."""
        self.counts = collections.Counter()
        self._log, self._period = log, float(period)
        self._clock = clock or time.monotonic
        self._last = {}

    def __call__(self, kind):
        """Count one skipped message of ``kind`` (str)."""
        self.counts[kind] += 1
        now = self._clock()
        if now - self._last.get(kind, -self._period) >= self._period:
            self._last[kind] = now
            self._log(f'skipped message: {kind} ({self.counts[kind]} so far)')


class StreamInput:
    """
    A node's input side: /joint_states samples in suite order with their acceleration, plans.

    What the torque node and the balance node share: the joint order, the reader of serialized
    JointStates, the acceleration source and its differentiator and the plan match tolerances
    (from the node's parameter values, :data:`SPECS`, via :meth:`configure`). A message that
    cannot be used goes to ``reject(kind)`` (a :class:`RejectLog`).
    """

    def __init__(self, joint_names, reject):
        """Read the suite joints ``joint_names`` (suite order); skipped messages to ``reject``."""
        self.order = JointOrder(joint_names)
        self.read = JointStateReader()
        self.reject = reject

    def configure(self, values):
        """Take the parameter values (dict) of ``acceleration_source`` and the tolerances."""
        self.source = AccelerationSource(values['acceleration_source'])
        self.differentiator = FilteredDifferentiator(len(self.order.names),
                                                     values['filter_time_constant'])
        self.tolerances = (values['plan_position_tolerance'], values['plan_velocity_tolerance'])

    def sample(self, raw, plan):
        """
        Return (fields, q, qd, qdd) of a serialized JointState, or None (rejected and counted).

        ``fields``: its :class:`hubo_common.cdr.JointStateFields`; q, qd, qdd (12,) in suite
        order, qdd from ``plan`` (hubo_dynamics.plan.Plan or None) or the finite difference
        (:func:`sample_motion`).
        """
        try:
            fields = self.read(raw)
        except ValueError:
            return self.reject('malformed message')
        try:
            q, qd = joint_arrays(self.order(fields.names), fields.position, fields.velocity)
            qd_used, qdd = sample_motion(self.source, self.differentiator, plan, fields.stamp, q,
                                         qd)
        except Rejected as exc:
            return self.reject(str(exc))
        return fields, q, qd_used, qdd

    def plan_of(self, msg, stamp):
        """Return the Plan of a JointTrajectory message (:func:`plan_of_message`) or None."""
        try:
            return plan_of_message(msg, self.order, self.tolerances, stamp)
        except Rejected as exc:
            return self.reject(str(exc))


def plan_of_message(msg, order, tolerances, stamp):
    """
    Return the :class:`hubo_dynamics.plan.Plan` of a JointTrajectory message.

    ``order``: the node's :class:`JointOrder`; ``tolerances``: (position [rad], velocity
    [rad/s]) of the sample match; ``stamp`` [s]: the plan's header stamp (0: unknown). Rejected
    (text ``plan: ...``) for unknown joints, ragged arrays, NaN or times that do not increase.
    """
    try:
        columns = order(msg.joint_names)
    except Rejected as exc:
        raise Rejected(f'plan: {exc}') from None
    try:
        times, *arrays = plan_arrays(msg.points, columns)
        return Plan(times, *arrays, *tolerances, start_stamp=stamp if stamp > 0.0 else None)
    except (ValueError, IndexError, PlanError) as exc:
        raise Rejected(f'plan: {exc.__class__.__name__} (lengths, NaN or times)') from None
