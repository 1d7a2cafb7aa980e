"""
Reference for the vibration loop: the swinging leg's commanded hip roll and pitch.

Pure Python: the node hands over the names and positions of each ``/joint_states`` message.
"""

import math

from hubo_description import registry
import numpy as np

from .plant import AXES

SWING_AUTO = 'auto'
SWING_MODES = (SWING_AUTO,) + registry.LEGS


def hip_joint_names(model):
    """{leg: (hip_roll name, hip_pitch name)} from the model's joint names (e.g. 'l_hip_roll')."""
    out = {}
    for leg in registry.LEGS:
        names = model.leg(leg).joint_names
        out[leg] = tuple(next(n for n in names if n.endswith('hip_' + axis)) for axis in AXES)
    return out


def hip_angles(names, positions, hip_names):
    """
    {leg: array (roll, pitch) [rad]} from one JointState's ``names`` and ``positions``.

    Raises ValueError when the lengths differ, a hip joint is missing or not finite.

    >>> hip_angles(['l_hip_roll', 'l_hip_pitch', 'r_hip_roll', 'r_hip_pitch'], [0.1, 0.2, 0, 0],
    ...            {'left': ('l_hip_roll', 'l_hip_pitch'), 'right': ('r_hip_roll', 'r_hip_pitch')}
    ...            )['left'].tolist()
    [0.1, 0.2]
    """
    if len(names) != len(positions):
        raise ValueError(f'{len(names)} names but {len(positions)} positions')
    index = {n: i for i, n in enumerate(names)}
    out = {}
    for leg, pair in hip_names.items():
        missing = [n for n in pair if n not in index]
        if missing:
            raise ValueError(f'joint(s) {", ".join(missing)} missing')
        q = np.array([float(positions[index[n]]) for n in pair])
        if not np.all(np.isfinite(q)):
            raise ValueError(f'{leg} hip angles not finite: {q.tolist()}')
        out[leg] = q
    return out


class SwingLegSelector:
    """
    Pick the swinging leg: the one whose hip (roll + pitch) moves most, with hysteresis.

    Activity per leg = sum of |delta hip angle| [rad] over the recent past, decayed with time
    constant ``window`` [s]. In 'auto' the selection switches when the other leg's activity
    exceeds ``ratio`` times the current one's and ``threshold`` [rad]; 'left'/'right' are fixed.
    Starts with ``initial`` ('left').
    """

    def __init__(self, mode=SWING_AUTO, window=0.5, ratio=1.5, threshold=1e-4,
                 initial=registry.LEG_LEFT):
        """Set the mode ('auto' | 'left' | 'right') and the hysteresis parameters."""
        if mode not in SWING_MODES:
            raise ValueError(f'swing_leg must be one of {SWING_MODES}, got {mode!r}')
        self.mode, self.window, self.ratio, self.threshold = mode, window, ratio, threshold
        self.leg = initial if mode == SWING_AUTO else mode
        self.activity = dict.fromkeys(registry.LEGS, 0.0)
        self._last = None

    def update(self, hips, dt):
        """Feed ``hips`` ({leg: (roll, pitch)} [rad]) ``dt`` [s] after the last; return the leg."""
        if self._last is not None:
            decay = math.exp(-max(dt, 0.0) / self.window)
            for leg in self.activity:
                step = float(np.sum(np.abs(hips[leg] - self._last[leg])))
                self.activity[leg] = decay * self.activity[leg] + step
        self._last = {leg: np.array(q, dtype=float) for leg, q in hips.items()}
        if self.mode == SWING_AUTO:
            other = registry.other_leg(self.leg)
            a_other, a_cur = self.activity[other], self.activity[self.leg]
            if a_other > self.threshold and a_other > self.ratio * a_cur:
                self.leg = other
        return self.leg
