"""
Playback core of the node: the active plan, sampled at stamps (no clock, no ROS).

Stamps are integer nanoseconds of whatever clock the caller reads (ROS time in the node, so
``use_sim_time`` works unchanged); the node takes them from a
:class:`hubo_common.timing.SampleGrid`.

:class:`Player`: the active plan and the one it replaced, each with its start stamp. The state at
a stamp comes from the newest plan that had started by then, so samples stamped just before a
switch still belong to the old plan; before any plan it is the held pose (all zero: stand),
after a plan's end its last pose at rest (plans hold), and a looping plan repeats.
"""

from hubo_common.timing import NS_PER_S

from .motions import JointState


class Player:
    """
    The active plan and its predecessor, sampled at stamps [ns].

    >>> player = Player(2)
    >>> player.state_at(0).q.tolist(), player.new_pass(0)
    ([0.0, 0.0], None)
    """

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
                return JointState(*plan.sample_one((t_ns - t0) / NS_PER_S))
        return self.held

    def new_pass(self, t_ns):
        """Return the start stamp [ns] of a looping pass begun by ``t_ns`` (once), else None."""
        if self.active is None:
            return None
        plan, t0 = self.active
        passes = plan.pass_index((t_ns - t0) / NS_PER_S)
        if passes <= self.passes:
            return None
        self.passes = passes
        return t0 + int(round((plan.loop_start + passes * plan.loop_period) * NS_PER_S))
