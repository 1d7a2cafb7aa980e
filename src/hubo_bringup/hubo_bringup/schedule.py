"""
When to request which motion (pure Python, no rclpy): the entry script's playlist.

Rules:

- one motion, not ``once``: it is requested looping; the run stops after ``duration`` [s]
  (or runs until a signal when ``duration`` is None);
- several motions, or ``once``: each is requested for one pass (``loop=False``) and the next
  follows when the node's reported pass duration is over. With ``once`` the run stops after the
  last pass (plus ``settle`` [s] so the last torques and vibration samples are recorded);
  otherwise the list repeats until ``duration`` is over.

Times are seconds on any monotonic clock; the schedule never reads a clock itself.

Example::

    >>> s = Playlist(['stand', 'walk'], once=True, settle=0.5)
    >>> s.start(0.0)
    >>> s.due(0.0)
    ('stand', False)
    >>> s.played(0.0, 2.0)
    >>> s.due(1.0) is None, s.due(2.0)
    (True, ('walk', False))
    >>> s.played(2.0, 6.0)
    >>> s.finished(8.4), s.finished(8.5)
    (False, True)
"""


class Playlist:
    """Sequence of motion requests over time (see the module docstring)."""

    def __init__(self, motions, duration=None, once=False, speed=1.0, settle=0.5):
        if not motions:
            raise ValueError('at least one motion is needed')
        if duration is not None and duration <= 0.0:
            raise ValueError(f'duration must be > 0 s, got {duration}')
        if speed <= 0.0:
            raise ValueError(f'speed must be > 0, got {speed}')
        self.motions = list(motions)
        self.duration = duration
        self.once = bool(once)
        self.speed = float(speed)
        self.settle = float(settle)
        self.looping = len(self.motions) == 1 and not self.once
        self.t_start = None
        self.index = 0
        self.next_at = None
        self.pending = False
        self.end_of_list = None

    def start(self, now):
        """Begin the playlist at ``now``."""
        self.t_start = now
        self.index = 0
        self.next_at = now
        self.pending = False
        self.end_of_list = None

    @property
    def current(self):
        """Name of the motion last requested (or about to be)."""
        return self.motions[min(self.index, len(self.motions) - 1)]

    def due(self, now):
        """``(motion, loop)`` to request now, or None. Marks the request as pending."""
        if self.t_start is None or self.pending or self.next_at is None or now < self.next_at:
            return None
        if self.finished(now):
            return None
        self.pending = True
        return self.motions[self.index], self.looping

    def played(self, now, pass_duration):
        """Note the pending request accepted at ``now``; a pass lasts ``pass_duration`` [s]."""
        self.pending = False
        if self.looping:
            self.next_at = None
            return
        self.index += 1
        if self.index >= len(self.motions):
            if self.once:
                self.end_of_list = now + pass_duration
                self.next_at = None
                return
            self.index = 0
        self.next_at = now + pass_duration

    def replay(self, now):
        """Request the current motion again (after the trajectory node was restarted)."""
        self.pending = False
        if self.looping:
            self.next_at = now
        elif self.end_of_list is None:
            self.index = max(0, self.index - 1)
            self.next_at = now

    def finished(self, now):
        """Tell whether the run should stop by itself."""
        if self.t_start is None:
            return False
        if self.duration is not None and now - self.t_start >= self.duration:
            return True
        return self.end_of_list is not None and now >= self.end_of_list + self.settle

    def describe(self):
        """One phrase for the status line."""
        names = ', '.join(self.motions)
        how = 'looping' if self.looping else ('once each' if self.once else 'in turn')
        until = f' for {self.duration:g} s' if self.duration else (
            '' if self.once else ' until Ctrl-C')
        speed = f' at speed {self.speed:g}' if self.speed != 1.0 else ''
        return f'playing {names} ({how}){speed}{until}'
