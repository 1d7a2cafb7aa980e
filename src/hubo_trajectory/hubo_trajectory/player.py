"""
Playback core of the node: a fixed-rate sample grid and the active plan (no clock, no ROS).

Times are integer nanoseconds of whatever clock the caller reads (ROS time in the node, so
``use_sim_time`` works unchanged).

:class:`SampleGrid`: sample stamps ``origin + k * period``. At each timer tick the caller asks
which samples are due at clock time ``now``: every grid sample with a stamp <= ``now`` not
published yet (never a stamp in the future). The node puts ``origin`` on the timer's own
schedule (its first call time), so each on-time tick publishes exactly its own sample. A late
tick publishes the samples it missed (each with its own stamp and state) instead of skipping
them, so the stream keeps its rate exactly and never drifts; after a stall longer than
``max_catch_up`` samples the oldest ones are dropped (counted). A clock that jumps backward, or
forward by more than ``JUMP_S`` (sim time started, restarted or paused), restarts the grid at the
new time (counted in ``jumps``).

:class:`Player`: the active plan and the one it replaced, each with its start stamp. The state at
a stamp comes from the newest plan that had started by then, so samples stamped just before a
switch still belong to the old plan; before any plan it is the held pose (all zero: stand),
after a plan's end its last pose at rest (plans hold), and a looping plan repeats.
"""

from .motions import JointState

NS = 1_000_000_000
JUMP_S = 1.0  # [s] a forward clock step larger than this is a jump, not a stall


class SampleGrid:
    """
    Stamps [ns] of a fixed-rate stream locked to ``origin_ns``.

    >>> grid = SampleGrid(1000.0, origin_ns=0, max_catch_up=50)
    >>> grid.due(0), grid.due(1_000_100), grid.due(4_200_000)
    (([0], 0), ([1000000], 0), ([2000000, 3000000, 4000000], 0))
    """

    def __init__(self, rate_hz, origin_ns, max_catch_up):
        self.period_ns = int(round(NS / float(rate_hz)))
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
        elif k_due < self.next_k - 1 or behind > JUMP_S * NS:  # a clock jump: restart here
            self.origin_ns, self.next_k, k_due = int(now_ns), 0, 0
            self.jumps += 1
        first = max(self.next_k, k_due - self.max_catch_up + 1)
        dropped = first - self.next_k
        self.next_k = max(self.next_k, k_due + 1)
        return [self.origin_ns + k * self.period_ns for k in range(first, k_due + 1)], dropped


class Player:
    """The active plan and its predecessor, sampled at stamps [ns]."""

    def __init__(self, n_joints):
        self.held = JointState.rest([0.0] * n_joints)
        self.active = None     # (plan, t0_ns)
        self.previous = None
        self.passes = 0

    def start(self, plan, t0_ns):
        """Make ``plan`` the active plan, starting at stamp ``t0_ns``."""
        self.previous, self.active, self.passes = self.active, (plan, int(t0_ns)), 0

    def state_at(self, t_ns):
        """Return the JointState (q [rad], qd [rad/s], qdd [rad/s^2]) at stamp ``t_ns``."""
        for entry in (self.active, self.previous):
            if entry is not None and t_ns >= entry[1]:
                plan, t0 = entry
                return JointState(*plan.sample_one((t_ns - t0) / NS))
        return self.held

    def new_pass(self, t_ns):
        """Return the start stamp [ns] of a looping pass begun by ``t_ns`` (once), else None."""
        if self.active is None:
            return None
        plan, t0 = self.active
        passes = plan.pass_index((t_ns - t0) / NS)
        if passes <= self.passes:
            return None
        self.passes = passes
        return t0 + int(round((plan.loop_start + passes * plan.loop_period) * NS))
