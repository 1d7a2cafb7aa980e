"""Swing-leg reference: hip angles from JointState, swing-leg selection with hysteresis."""

from hubo_description.model import load_model
from hubo_vibration.reference import hip_angles, hip_joint_names, SwingLegSelector
import numpy as np
import pytest

NAMES = hip_joint_names(load_model())


def test_hip_joint_names():
    assert NAMES == {'left': ('l_hip_roll', 'l_hip_pitch'),
                     'right': ('r_hip_roll', 'r_hip_pitch')}


def test_hip_angles_from_a_full_message():
    names = list(load_model().joint_names)
    q = np.arange(12) * 0.01
    hips = hip_angles(names, q, NAMES)
    assert hips['left'].tolist() == [0.01, 0.02]
    assert hips['right'].tolist() == [0.07, 0.08]


@pytest.mark.parametrize('names,positions,reason', [
    (['l_hip_roll'], [0.0, 1.0], 'names but'),
    (['l_hip_roll', 'l_hip_pitch'], [0.0, 1.0], 'missing'),
    (['l_hip_roll', 'l_hip_pitch', 'r_hip_roll', 'r_hip_pitch'], [0.0, np.nan, 0, 0],
     'not finite'),
])
def test_bad_messages_raise(names, positions, reason):
    with pytest.raises(ValueError, match=reason):
        hip_angles(names, positions, NAMES)


def test_selector_follows_the_moving_hip_with_hysteresis():
    sel = SwingLegSelector('auto', window=0.5)
    still = np.zeros(2)
    assert sel.update({'left': still, 'right': still}, 0.0) == 'left'
    for k in range(1, 50):                       # right hip swings, left holds
        leg = sel.update({'left': still, 'right': np.array([0.01 * k, 0.0])}, 0.01)
    assert leg == 'right'
    for k in range(1, 5):                        # a small left motion does not switch back
        leg = sel.update({'left': np.array([1e-4 * k, 0.0]), 'right': np.array([0.49, 0.0])},
                         0.01)
    assert leg == 'right'
    for k in range(1, 200):                      # left swings for 2 s: switches
        leg = sel.update({'left': np.array([0.0, 0.01 * k]), 'right': np.array([0.49, 0.0])},
                         0.01)
    assert leg == 'left'


def test_fixed_modes_and_validation():
    sel = SwingLegSelector('right')
    for k in range(20):
        assert sel.update({'left': np.array([0.1 * k, 0.0]), 'right': np.zeros(2)}, 0.01) \
            == 'right'
    with pytest.raises(ValueError):
        SwingLegSelector('both')
