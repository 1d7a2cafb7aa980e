"""
Stream time in integer nanoseconds: a fixed-rate sample grid that catches up, (sec, nanosec).

Pure Python: no clock, no ROS.

Times are integer nanoseconds of whatever clock the caller reads (ROS time in the nodes, so
``use_sim_time`` works unchanged). hubo_trajectory publishes /joint_states on such a grid,
hubo_vibration steps its loop on one.

:class:`SampleGrid`: sample stamps ``origin + k * period``. At each timer tick the caller asks
which samples are due at clock time ``now``: every grid sample with a stamp <= ``now`` not
handed out yet (never a stamp in the future). A node puts ``origin`` on its timer's own
schedule (the first call time), so each on-time tick gets exactly the samples up to its own
time. A late tick gets the samples it missed (each with its own stamp) instead of skipping
them, so the stream keeps its rate exactly and never drifts; after a stall longer than
``max_catch_up`` samples the oldest ones are dropped (counted). A clock that jumps backward, or
forward by more than ``JUMP_S`` (sim time started, restarted or paused), restarts the grid at the
new time (counted in ``jumps``): its first sample, ``k = 0``, is then ``origin_ns`` itself.

:func:`duration_parts` splits seconds into the (sec, nanosec) of a builtin_interfaces Duration,
:func:`duration_to_seconds` joins them again.
"""

import math

NS_PER_S = 1_000_000_000
JUMP_S = 1.0  # [s] a forward clock step larger than this is a jump, not a stall


def duration_parts(t):
    """
    ``(sec, nanosec)`` of a builtin_interfaces Duration of ``t`` [s] (t >= 0), as ints.

    >>> duration_parts(1.25), duration_parts(2.9999999999)
    ((1, 250000000), (3, 0))
    """
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= NS_PER_S:
        sec, nanosec = sec + 1, nanosec - NS_PER_S
    return int(sec), nanosec


def duration_to_seconds(duration):
    """Seconds [s] of a builtin_interfaces Duration or Time."""
    return duration.sec + duration.nanosec * 1e-9


class SampleGrid:
    """
    Stamps [ns] of a fixed-rate stream locked to ``origin_ns``.

    >>> grid = SampleGrid(1000.0, origin_ns=0, max_catch_up=50)
    >>> grid.due(0), grid.due(1_000_100), grid.due(4_200_000)
    (([0], 0), ([1000000], 0), ([2000000, 3000000, 4000000], 0))
    """

    def __init__(self, rate_hz, origin_ns, max_catch_up):
        """Lock a grid of ``rate_hz`` [Hz] to ``origin_ns``; keep at most ``max_catch_up``."""
        self.period_ns = int(round(NS_PER_S / float(rate_hz)))
        self.origin_ns = int(origin_ns)
        self.max_catch_up = max(1, int(max_catch_up))
        self.next_k = 0
        self.jumps = 0

    def due(self, now_ns):
        """Return (stamps [ns] due at clock time ``now_ns``, number of samples dropped)."""
        k_due = (int(now_ns) - self.origin_ns) // self.period_ns
        behind = (k_due - self.next_k) * self.period_ns
        if self.next_k == 0 and k_due > 0:  # first call, late: start here, keep the phase
            self.origin_ns += k_due * self.period_ns
            k_due = 0
        elif k_due < self.next_k - 1 or behind > JUMP_S * NS_PER_S:  # a clock jump: restart
            self.origin_ns, self.next_k, k_due = int(now_ns), 0, 0
            self.jumps += 1
        first = max(self.next_k, k_due - self.max_catch_up + 1)
        dropped = first - self.next_k
        self.next_k = max(self.next_k, k_due + 1)
        return [self.origin_ns + k * self.period_ns for k in range(first, k_due + 1)], dropped

    def index(self, stamp_ns):
        """
        Return the grid index ``k`` of ``stamp_ns``, a stamp of the last :meth:`due` call.

        >>> grid = SampleGrid(100.0, origin_ns=5, max_catch_up=10)
        >>> [grid.index(stamp) for stamp in grid.due(30_000_005)[0]]   # late: starts here
        [0]
        >>> [grid.index(stamp) for stamp in grid.due(80_000_005)[0]]
        [1, 2, 3, 4, 5]
        """
        return (int(stamp_ns) - self.origin_ns) // self.period_ns
