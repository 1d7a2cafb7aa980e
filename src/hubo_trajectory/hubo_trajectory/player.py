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

from .motions import JointState, plan_after_pass, plan_motion, waits_for_pass_end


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

    def start(self, plan, t0_ns, now_ns=None):
        """
        Make ``plan`` the active plan, starting at stamp ``t0_ns`` (maybe later than now).

        An active plan that has not started by ``now_ns`` (a request waiting for a pass end) is
        replaced, the plan playing until then kept.
        """
        pending = self.active is not None and now_ns is not None and self.active[1] > now_ns
        if not pending:
            self.previous = self.active
        self.active, self.passes = (plan, int(t0_ns)), 0

    def playing(self, t_ns):
        """Return (plan, start stamp [ns]) of the plan that plays at ``t_ns``, or None."""
        for entry in (self.active, self.previous):
            if entry is not None and t_ns >= entry[1]:
                return entry
        return None

    def pass_end(self, t_ns):
        """Return the stamp [ns] where the pass playing at ``t_ns`` of a looping plan ends."""
        plan, t0 = self.playing(t_ns)
        t = (t_ns - t0) / NS_PER_S
        if t < plan.loop_start:
            return t0 + int(round(plan.duration * NS_PER_S))
        passes = int((t - plan.loop_start) // plan.loop_period) + 1
        return t0 + int(round((plan.loop_start + passes * plan.loop_period) * NS_PER_S))

    def state_at(self, t_ns):
        """Return the JointState (q [rad], qd [rad/s], qdd [rad/s^2]) at stamp ``t_ns``."""
        entry = self.playing(t_ns)
        if entry is None:
            return self.held
        plan, t0 = entry
        return JointState(*plan.sample_one((t_ns - t0) / NS_PER_S))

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


def plan_request(player, name, settings, model, loop, speed, now_ns):
    """
    Plan a request for motion ``name`` made at stamp ``now_ns``: (plan, start stamp [ns], note).

    Starts now, blending from the current state, unless a looping walk plays: then where its
    pass ends, after its exit (:func:`hubo_trajectory.motions.plan_after_pass`), and ``note``
    says when. PlanError as :func:`hubo_trajectory.motions.plan_motion`.
    """
    playing = player.playing(now_ns)
    if playing is not None and waits_for_pass_end(playing[0]):
        t0 = player.pass_end(now_ns)
        return (plan_after_pass(playing[0], name, settings, model, loop, speed), t0,
                f', after the {playing[0].name} pass, in {(t0 - now_ns) / NS_PER_S:.2f} s')
    return (plan_motion(name, settings, model, player.state_at(now_ns), loop, speed), now_ns,
            '')
