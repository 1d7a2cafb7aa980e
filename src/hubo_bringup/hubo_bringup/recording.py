"""
A recorded bag decoded into arrays for the report: joint-state streams, plans, motion requests.

Times are header stamps [s] (the bag's receive time where a stamp is zero); ``Recording.t0`` is
the first recorded ``/joint_states`` sample, the zero of every relative time.
"""

from pathlib import Path

from hubo_description import registry
import numpy as np

from .bag import bag_summary, read_messages
from .segments import motion_windows


def _stamp(header, fallback_ns):
    t = header.stamp.sec + header.stamp.nanosec * 1e-9
    return t if t > 0.0 else fallback_ns * 1e-9


def _duration(d):
    return d.sec + d.nanosec * 1e-9


def _points(msg, field):
    rows = [np.asarray(getattr(p, field), dtype=float) for p in msg.points]
    if not rows or any(len(r) != len(msg.joint_names) for r in rows):
        return np.zeros((len(rows), 0))
    return np.vstack(rows)


def _plan(msg, t_ns):
    """Decode a JointTrajectory into a dict: stamps [s], motion name, joints, point arrays."""
    return {'t': _stamp(msg.header, t_ns), 'recv': t_ns * 1e-9,
            'name': msg.header.frame_id, 'joints': list(msg.joint_names),
            'time': np.array([_duration(p.time_from_start) for p in msg.points]),
            'position': _points(msg, 'positions'),
            'velocity': _points(msg, 'velocities'),
            'effort': _points(msg, 'effort')}


def _xyz(points):
    return np.array([[p.x, p.y, p.z] for p in points], dtype=float).reshape(-1, 3)


def _balance_plan(msg, t_ns):
    """
    Decode a hubo_interfaces/BalancePlan into arrays in the WORLD frame (floor z = 0).

    Keys: ``t`` start stamp [s], ``recv`` [s], ``times`` (N,) [s], ``zmp``, ``com``
    (N, 3), ``soles`` (N, 2, 3), ``contact`` (N, 2) bool, ``margin`` (N,) [m]: the base_link
    values of each sample shifted by the pelvis's world position.
    """
    base = _xyz(msg.base_position)
    samples = msg.samples
    soles = np.stack([_xyz([s.left_sole for s in samples]), _xyz([s.right_sole for s in samples])],
                     axis=1) if samples else np.zeros((0, 2, 3))
    return {'t': _stamp(msg.header, t_ns), 'recv': t_ns * 1e-9,
            'times': np.array([_duration(d) for d in msg.time_from_start]),
            'zmp': _xyz([s.zmp for s in samples]) + base,
            'com': _xyz([s.com for s in samples]) + base,
            'soles': soles + base[:, None, :],
            'contact': np.array([[s.left_contact, s.right_contact] for s in samples],
                                dtype=bool).reshape(-1, 2),
            'margin': np.array([s.zmp_margin for s in samples], dtype=float)}


class Stream:
    """A JointState topic as arrays: t (N,) [s], names, position/velocity/effort (N, J)."""

    def __init__(self):
        self.t, self.names, self.rows = [], None, {'position': [], 'velocity': [], 'effort': []}
        self.name_rows = []

    def add(self, t, msg):
        """Append one message (rows with other joint names are kept with their names)."""
        self.t.append(t)
        names = list(msg.name)
        self.names = self.names or names
        self.name_rows.append(names)
        for key in self.rows:
            values = np.asarray(getattr(msg, key), dtype=float)
            self.rows[key].append(values if len(values) == len(names) else
                                  np.full(len(names), np.nan))

    def array(self, key, names=None):
        """(N, len(names)) values of ``key`` for ``names`` (NaN where a row lacks a name)."""
        names = names or self.names or []
        out = np.full((len(self.t), len(names)), np.nan)
        for i, (row_names, values) in enumerate(zip(self.name_rows, self.rows[key])):
            index = {n: k for k, n in enumerate(row_names)}
            for j, n in enumerate(names):
                if n in index:
                    out[i, j] = values[index[n]]
        return out

    @property
    def times(self):
        """(N,) [s]."""
        return np.asarray(self.t, dtype=float)


class Recording:
    """Everything the figures need from one bag."""

    def __init__(self, bag):
        self.bag = Path(bag)
        self.topics, self.storage, self.version = bag_summary(self.bag)
        self.streams = {}
        self.plans = []
        self.torque_plans = []
        self.balance_plans = []
        self.events = []
        for topic, t_ns, msg in read_messages(self.bag):
            if topic == registry.BRINGUP_MOTION:
                self.events.append((t_ns * 1e-9, str(msg.data).split()[0] if msg.data else ''))
            elif topic in (registry.TRAJECTORY, registry.TRAJECTORY_TORQUES):
                plans = self.plans if topic == registry.TRAJECTORY else self.torque_plans
                plans.append(_plan(msg, t_ns))
            elif topic == registry.BALANCE_PLAN:
                self.balance_plans.append(_balance_plan(msg, t_ns))
            elif hasattr(msg, 'name') and hasattr(msg, 'position'):
                self.streams.setdefault(topic, Stream()).add(_stamp(msg.header, t_ns), msg)
        js = self.streams.get(registry.JOINT_STATES)
        self.t0 = js.t[0] if js and js.t else min(
            [s.t[0] for s in self.streams.values() if s.t] + [p['t'] for p in self.plans] + [0])

    def stream(self, topic):
        """Return the Stream of ``topic``, or None when nothing was recorded."""
        s = self.streams.get(topic)
        return s if s is not None and s.t else None

    def motion_windows(self):
        """
        ``[(name, t_start, t_end, plans)]`` [s, relative]: one window per motion played.

        Windows end at the last ``/joint_states`` sample at the latest; see
        :func:`.segments.motion_windows`.
        """
        js = self.stream(registry.JOINT_STATES)
        t_last = js.t[-1] if js else max([p['t'] for p in self.plans] + [self.t0])
        return motion_windows(self.plans, self.events, self.t0, t_last)
