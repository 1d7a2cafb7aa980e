"""
The node's real-time hip loop without ROS: the engine stepped on the clock, its reference.

Times are integer nanoseconds of the node's clock (ROS time: ``use_sim_time`` works unchanged).
:class:`HipLoop` steps a :class:`~hubo_vibration.simulation.VibrationEngine` on a
:class:`hubo_common.timing.SampleGrid` of the loop rate: grid stamp ``k`` holds the loop state
after step ``k``. Each timer tick runs every step due by then in one batch (a late tick catches
up, at most ``MAX_CATCH_UP_S`` of steps; a clock jump restarts the grid, and its first stamp holds
the state reached so far) and returns the samples to publish, every ``decimation``-th stamp. The
reference r is the swing leg's hip (roll, pitch) of the last /joint_states sample
(:class:`~hubo_vibration.reference.SwingLegSelector` picks the leg).
"""

from collections import deque
import time

from hubo_common.timing import SampleGrid
import numpy as np

from .reference import hip_angles, SwingLegSelector
from .simulation import VibrationEngine

STATS_LEN = 100_000                 # ticks kept for the loop statistics
MAX_CATCH_UP_S = 1.0                # [s] of missed steps that a late tick still runs


def decimation(rate, publish_rate):
    """
    Return the loop steps per published sample: ``rate`` / ``publish_rate`` [Hz], at least 1.

    >>> decimation(1000.0, 100.0), decimation(1000.0, 5000.0)
    (10, 1)
    """
    return max(1, int(round(rate / publish_rate)))


class HipLoop:
    """The closed and open hip loops of the swing leg, stepped in real time."""

    def __init__(self, cfg, hip_names, control_enabled, swing_leg, steps_per_sample, origin_ns):
        """
        Start the loops at rest at r = 0, their step grid at ``origin_ns``.

        ``cfg``: LoopConfig (plants, gains, dt [s]); ``hip_names``: {leg: (roll, pitch) joint
        names}; ``swing_leg``: 'auto', 'left' or 'right'; ``steps_per_sample``: the decimation.
        """
        self.cfg, self.hip_names, self.decimation = cfg, hip_names, steps_per_sample
        self.engine = VibrationEngine(cfg.plants, cfg.gains, cfg.dt, control_enabled)
        self.selector = SwingLegSelector(swing_leg)
        self.ref, self.hips, self.last_hips_ns = np.zeros(2), None, None
        self.ref_rate, self.ref_acc = np.zeros(2), np.zeros(2)    # [rad/s], [rad/s^2]
        rate = 1.0 / cfg.dt
        self.grid = SampleGrid(rate, origin_ns, max_catch_up=MAX_CATCH_UP_S * rate)
        self.bad_messages, self.skipped_steps = 0, 0
        self.lateness, self.compute, self.batch = (deque(maxlen=STATS_LEN) for _ in range(3))

    def configure(self, cfg, control_enabled):
        """Take a new design ``cfg`` of the same rate; the loop state carries over."""
        self.cfg = cfg
        self.engine.configure(cfg.plants, cfg.gains, cfg.dt, control_enabled)

    def set_swing_leg(self, mode):
        """Select the swing leg ('auto', 'left', 'right'); a new leg starts at rest."""
        old = self.selector.leg
        self.selector = SwingLegSelector(mode, initial=old)
        if self.selector.leg != old:
            self.ref = self.hips[self.selector.leg] if self.hips else np.zeros(2)
            self.ref_rate, self.ref_acc = np.zeros(2), np.zeros(2)   # until the next sample
            self.engine.reset(self.ref)

    def follow(self, names, positions, now_ns, velocities=()):
        """
        Take the hip angles [rad] of a /joint_states sample received at ``now_ns`` as reference.

        ``velocities`` [rad/s] (the sample's, may be empty) give the reference's rate, and their
        change since the last sample its acceleration, for a design that feeds them forward.
        ValueError (counted in ``bad_messages``) when the sample lacks the hip joints.
        """
        try:
            hips = hip_angles(names, positions, self.hip_names)
            rates = (hip_angles(names, velocities, self.hip_names)
                     if len(velocities) == len(names) else None)
        except (ValueError, TypeError) as exc:
            self.bad_messages += 1
            raise ValueError(str(exc)) from None
        first, leg = self.last_hips_ns is None, self.selector.leg
        dt = 0.0 if first else (now_ns - self.last_hips_ns) * 1e-9
        self.last_hips_ns = now_ns
        switched = self.selector.update(hips, dt) != leg or first
        if switched:
            self.engine.reset(hips[self.selector.leg])   # the new swing leg starts at rest
        rate = np.zeros(2) if rates is None else rates[self.selector.leg]
        if switched or dt <= 0.0 or rates is None:
            self.ref_acc = np.zeros(2)
        else:
            self.ref_acc = (rate - self.ref_rate) / dt
        self.ref, self.ref_rate, self.hips = hips[self.selector.leg], rate, hips

    def joint_names(self):
        """Return the (roll, pitch) joint names of the swing leg, as a list."""
        return list(self.hip_names[self.selector.leg])

    def tick(self, now_ns):
        """
        Run the steps due at ``now_ns``; return (stamps [ns], states (m, 4, 3)) to publish.

        ``states[i]`` is the engine state (rows :data:`~hubo_vibration.simulation.ROWS`) at
        ``stamps[i]``, the grid stamps of this tick that are multiples of the decimation.
        """
        stamps, dropped = self.grid.due(now_ns)
        self.skipped_steps += dropped
        if not stamps:
            return [], np.zeros((0, 4, 3))
        k0 = self.grid.index(stamps[0])
        fresh = k0 == 0                   # a new grid: its first stamp holds the current state
        n = len(stamps) - fresh
        current = self.engine.xi[None].copy() if fresh else None
        start = time.perf_counter()
        states = self.engine.advance(n, self.ref, self.ref_rate, self.ref_acc)
        if n:
            self.compute.append((time.perf_counter() - start) / n)
            self.lateness.append((now_ns - stamps[-1]) * 1e-9)   # lag of the newest step [s]
            self.batch.append(n)
        if fresh:
            states = np.concatenate([current, states])
        keep = np.nonzero((k0 + np.arange(len(stamps))) % self.decimation == 0)[0]
        return [stamps[i] for i in keep], states[keep]

    def stats(self):
        """One line: steps, simulated span, lag of the newest step, batch and compute per step."""
        late, comp = np.array(self.lateness or [0.0]), np.array(self.compute or [0.0])
        pct = np.percentile
        return (f'loop stats: steps={self.engine.steps} '
                f'sim_s={self.engine.steps * self.cfg.dt:.3f} ticks={len(late)} '
                f'skipped={self.skipped_steps} jumps={self.grid.jumps} '
                f'bad_msgs={self.bad_messages} batch_max={max(self.batch or [0])} '
                f'lag_ms_p50={1e3 * pct(late, 50):.3f} lag_ms_p99={1e3 * pct(late, 99):.3f} '
                f'step_us_p50={1e6 * pct(comp, 50):.2f} step_us_p99={1e6 * pct(comp, 99):.2f}')
