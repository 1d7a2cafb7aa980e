"""
The dashboard's live data: the latest joint state and decimated windows of the streams.

Pure Python, no ROS. The node feeds every message of ``/joint_states``, ``/hubo/joint_torques``
and the two vibration streams into one :class:`LiveState` (from the executor thread); each
browser tab's event stream asks it, from its own server thread, for what is new since the
last update it sent (:meth:`LiveState.update`). The windows keep at most ``rate_hz`` points per
second of the last ``window_s`` seconds, so a 1 kHz stream costs a tab 25 points a second, not
1,000: the page never falls behind the suite however fast it streams.
"""

import collections
import threading
import time


POINTS_PER_S = 25.0        # [Hz] of the windows: what a figure redrawn 20 times a second shows


class RateGate:
    """
    Let through at most one stamp per ``1 / rate_hz`` s; a stamp that went back restarts it.

    The node asks it before it reads a message, so that a 1 kHz stream costs the display
    the reading of ``rate_hz`` messages a second.

    >>> gate = RateGate(10.0)
    >>> [t for t in (0.0, 0.05, 0.1, 0.12, 0.2, 0.05) if gate(t)]
    [0.0, 0.1, 0.2, 0.05]
    """

    def __init__(self, rate_hz):
        """At most ``rate_hz`` [Hz]."""
        self.period = 1.0 / float(rate_hz)
        self._next_t = None

    def __call__(self, t):
        """Tell whether stamp ``t`` [s] passes (and, if so, count it)."""
        if self._next_t is not None and self._next_t - self.period - 1e-9 < t < self._next_t:
            return False
        self._next_t = t + self.period
        return True


class Series:
    """
    A decimated time window: at most one point per ``1 / rate_hz`` s, the last ``window_s`` s.

    >>> s = Series(window_s=2.0, rate_hz=1.0)
    >>> for k in range(20):             # 4 Hz for 5 s
    ...     s.add(k * 0.25, [k])
    >>> [t for t, _ in s.points], s.points[-1][1]
    ([2.0, 3.0, 4.0], [16])
    >>> [t for t, _ in s.since(2.5)]
    [3.0, 4.0]
    """

    def __init__(self, window_s, rate_hz):
        """Keep ``window_s`` [s] of points, at most ``rate_hz`` [Hz] of them."""
        self.window_s, self._gate = float(window_s), RateGate(rate_hz)
        self.points = collections.deque()

    def add(self, t, values):
        """Add ``values`` (a list) at stamp ``t`` [s] unless too soon after the last point."""
        if not self._gate(t):
            return              # decimated; a stamp that went back restarts the grid
        self.points.append((t, values))
        while self.points and self.points[0][0] < t - self.window_s:
            self.points.popleft()

    def since(self, t):
        """Return the points with a stamp after ``t`` [s] (None: all), oldest first."""
        if t is None:
            return list(self.points)
        return [p for p in self.points if p[0] > t]


class LiveState:
    """The latest joint state and the torque and vibration windows, shared by all tabs."""

    STREAMS = ('torques', 'vibration_state', 'vibration_open_loop')

    def __init__(self, window_s=5.0, rate_hz=POINTS_PER_S):
        """Windows of ``window_s`` [s] at ``rate_hz`` [Hz] at most."""
        self._lock = threading.Lock()
        self.joints = {'stamp': None, 'names': [], 'positions': []}
        self._joints_at = None             # time.monotonic() of the last joint state
        self.windows = {name: Series(window_s, rate_hz) for name in self.STREAMS}
        self.names = {name: [] for name in self.STREAMS}
        self.motion = ''

    def joint_state(self, stamp, names, positions):
        """Take a /joint_states sample (stamp [s], names, positions [rad])."""
        with self._lock:
            self.joints = {'stamp': stamp, 'names': list(names),
                           'positions': [float(x) for x in positions]}
            self._joints_at = time.monotonic()

    def sample(self, stream, stamp, names, values):
        """Add a sample of ``stream`` (one of :data:`STREAMS`) at ``stamp`` [s]."""
        with self._lock:
            self.names[stream] = list(names)
            self.windows[stream].add(stamp, [float(x) for x in values])

    def set_motion(self, motion):
        """Remember the motion the suite was last asked to play."""
        with self._lock:
            self.motion = str(motion)

    def latest(self):
        """
        Return the latest joint state, its age and the motion (what the live boxes show).

        ``joints_age``: seconds since the last joint state arrived (None: none yet).
        """
        with self._lock:
            age = None if self._joints_at is None else time.monotonic() - self._joints_at
            return {'joints': dict(self.joints), 'joints_age': age, 'motion': self.motion}

    def update(self, since):
        """
        Return what is new for a tab: a JSON-ready dict, and the ``since`` for its next update.

        ``since``: ``{stream: stamp of the last point sent}`` of this tab (empty at first).
        The dict has :meth:`latest`'s keys and one window part per stream.
        """
        out = self.latest()
        with self._lock:
            after = dict(since)
            for name in self.STREAMS:
                points = self.windows[name].since(since.get(name))
                out[name] = {'names': self.names[name], 't': [p[0] for p in points],
                             'values': [p[1] for p in points]}
                if points:
                    after[name] = points[-1][0]
        return out, after
