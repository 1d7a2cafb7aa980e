"""
How well the hip loop follows a motion: the swing hip's deviation from its command.

Pure numpy (scipy's FFT convolution through :func:`~hubo_vibration.simulation.simulate`), no
ROS. A motion's joint samples (e.g. a hubo_trajectory plan tabulated on the loop's step) give
the swing leg's hip roll and pitch per step, chosen as the node chooses them
(:class:`~hubo_vibration.reference.SwingLegSelector`); the sampled loops, with the PD design or
without control (u = r), are driven by that reference from rest, and the deviation is
theta - r [rad] per step and axis (:func:`motion_deviations`). ``bench/vibration`` prints its
RMS and peak per motion.
"""

import numpy as np

from .controller import OPEN_LOOP
from .plant import AXES
from .reference import SwingLegSelector
from .simulation import SampledLoop, simulate


def _hip_columns(joint_names, hip_names):
    """{leg: [roll column, pitch column]} of ``hip_names`` in ``joint_names``."""
    names = list(joint_names)
    return {leg: [names.index(name) for name in pair] for leg, pair in hip_names.items()}


def swing_hip_reference(joint_names, positions, hip_names, dt, mode='auto'):
    """
    Return the swing leg's hip (roll, pitch) per sample (N, 2) [rad], and the leg per sample.

    ``positions`` (N, J) [rad] in ``joint_names`` order, one sample every ``dt`` [s];
    ``hip_names``: {leg: (roll name, pitch name)}; ``mode``: the selector's 'auto' | leg.
    """
    positions = np.asarray(positions, dtype=float)
    columns = _hip_columns(joint_names, hip_names)
    selector = SwingLegSelector(mode)
    reference, legs = np.empty((len(positions), len(AXES))), []
    for k, row in enumerate(positions):
        hips = {leg: row[cols] for leg, cols in columns.items()}
        leg = selector.update(hips, dt)
        reference[k] = hips[leg]
        legs.append(leg)
    return reference, legs


def hips_of(joint_names, values, hip_names, legs):
    """Return the (roll, pitch) columns of ``values`` (N, J) of leg ``legs[k]`` per row (N, 2)."""
    values = np.asarray(values, dtype=float)
    columns = _hip_columns(joint_names, hip_names)
    return np.array([values[k, columns[leg]] for k, leg in enumerate(legs)])


def motion_deviations(cfg, joint_names, q, qd, qdd, hip_names):
    """
    Return the swing hip's deviation (N, 2) [rad] over a motion: ``(with PD, open loop)``.

    ``q``, ``qd``, ``qdd`` (N, J) [rad, rad/s, rad/s^2]: the motion sampled every ``cfg.dt``
    in ``joint_names`` order (e.g. a plan's ``sample``). The reference is the swing leg's hip as
    the node picks it; the PD loop gets its rate and acceleration (fed forward by a 'dynamic'
    design), the open loop u = r.
    """
    reference, legs = swing_hip_reference(joint_names, q, hip_names, cfg.dt)
    rate, acceleration = (hips_of(joint_names, v, hip_names, legs) for v in (qd, qdd))
    return (hip_deviation(cfg, reference, True, rate, acceleration),
            hip_deviation(cfg, reference, False))


def hip_deviation(cfg, reference, control=True, rate=None, acceleration=None):
    """
    Return theta - r (N, 2) [rad] of the hip loops driven by ``reference`` (N, 2) [rad].

    ``cfg``: a LoopConfig (plants, PD gains, step dt). ``control`` False: the open loop u = r.
    ``rate`` [rad/s], ``acceleration`` [rad/s^2] (N, 2): the reference's, fed forward by a
    'dynamic' design (None: zero). Each axis starts at rest at the reference's first sample (the
    loop's equilibrium there). Sample k is the state before the step that applies r_k.
    """
    reference = np.asarray(reference, dtype=float)
    zero = np.zeros_like(reference)
    rate = zero if rate is None else np.asarray(rate, dtype=float)
    acceleration = zero if acceleration is None else np.asarray(acceleration, dtype=float)
    out = np.empty_like(reference)
    for k, axis in enumerate(AXES):
        gains = cfg.gains[axis] if control else OPEN_LOOP
        loop = SampledLoop(cfg.plants[axis], gains, cfg.dt)
        drive = reference[:, k] + gains.reference_offset(rate[:, k], acceleration[:, k])
        states = simulate(loop, loop.equilibrium(reference[0, k]), drive)
        out[:, k] = states[:-1, 0] - reference[:, k]
    return out


def deviation_summary(deviation):
    """Return {'rms': (2,), 'peak': (2,)} [rad] per axis of a deviation (N, 2)."""
    deviation = np.asarray(deviation, dtype=float)
    return {'rms': np.sqrt(np.mean(deviation ** 2, axis=0)),
            'peak': np.max(np.abs(deviation), axis=0)}
