"""The level-foot leg IK against the forward kinematics, the sagittal IK, and its refusals."""

import doctest

from hubo_description import registry
from hubo_description.frames import point_from_dh_base, point_to_dh_base
from hubo_description.model import load_model
from hubo_kinematics import level_foot
from hubo_kinematics.exceptions import InvalidRequest, UnreachableTarget
from hubo_kinematics.kinematics import foot_position, forward_kinematics, link_frames
from hubo_kinematics.level_foot import level_foot_ik
from hubo_kinematics.sagittal import sagittal_leg_ik
import numpy as np
import pytest

MODEL = load_model()
TOL = 1e-9          # [m] and rotation-matrix entries


def _random_reachable_targets(leg, n, rng):
    """Foot-tip targets (n, 3) [m] in base_link whose ankle is within the leg's reach."""
    model_leg = MODEL.leg(leg)
    thigh, shank, foot = (abs(float(model_leg.a[i])) for i in (3, 4, 6))
    hip = point_from_dh_base(link_frames(leg, np.zeros(6))[1, :3, 3], registry.FRAME_BASE_LINK)
    ankle = np.column_stack([rng.uniform(-0.4, 0.4, 4 * n), rng.uniform(-0.3, 0.3, 4 * n),
                             rng.uniform(-thigh - shank, -0.2, 4 * n)])
    reach = np.linalg.norm(ankle, axis=-1)
    ankle = ankle[(reach < thigh + shank - 1e-6) & (reach > 0.3)][:n]
    assert len(ankle) == n
    targets = hip + ankle - [0.0, 0.0, foot]
    return targets, level_foot_ik(leg, targets)


@pytest.mark.parametrize('leg', registry.LEGS)
def test_forward_kinematics_of_the_solution_is_the_target_with_a_level_unyawed_sole(leg):
    rng = np.random.default_rng(20030914)
    targets, q = _random_reachable_targets(leg, 2000, rng)
    T = forward_kinematics(leg, q)
    reached = point_from_dh_base(T[:, :3, 3], registry.FRAME_BASE_LINK)
    assert np.max(np.linalg.norm(reached - targets, axis=-1)) < TOL
    zero_pose_rotation = forward_kinematics(leg, np.zeros(6))[:3, :3]
    assert np.max(np.abs(T[:, :3, :3] - zero_pose_rotation)) < TOL
    assert np.all(q[:, 0] == 0.0)                                   # no hip yaw
    np.testing.assert_allclose(q[:, 5], -q[:, 1], atol=1e-15)       # ankle roll = -hip roll
    np.testing.assert_allclose(q[:, 2] + q[:, 3] + q[:, 4], 0.0, atol=1e-12)
    assert abs(q[:, 1]).max() > 0.1                                  # the rolls were exercised


def test_roll_sign_from_the_model_moves_the_foot_to_the_left():
    # Both legs share the roll axes (-y of dh_base): +roll moves either foot to the left.
    for leg in registry.LEGS:
        straight = point_from_dh_base(foot_position(leg, np.zeros(6)), registry.FRAME_BASE_LINK)
        left = level_foot_ik(leg, straight + [0.0, 0.05, 0.1])
        right = level_foot_ik(leg, straight + [0.0, -0.05, 0.1])
        assert left[1] > 0.0 > right[1]


@pytest.mark.parametrize('leg', registry.LEGS)
def test_equals_the_sagittal_ik_in_the_sagittal_plane(leg):
    rng = np.random.default_rng(7)
    straight = foot_position(leg, np.zeros(6))
    targets_dh = straight + np.column_stack([np.zeros(200), rng.uniform(-0.3, 0.3, 200),
                                             rng.uniform(0.02, 0.4, 200)])
    expected = sagittal_leg_ik(MODEL.leg(leg), targets_dh)
    np.testing.assert_allclose(level_foot_ik(leg, targets_dh, frame=registry.FRAME_DH_BASE),
                               expected, atol=1e-12, rtol=0.0)
    targets = point_from_dh_base(targets_dh, registry.FRAME_BASE_LINK)
    np.testing.assert_allclose(level_foot_ik(leg, targets), expected, atol=1e-12, rtol=0.0)


def test_batch_shape_and_worked_example():
    leg = MODEL.leg('right')
    straight = point_from_dh_base(foot_position(leg, np.zeros(6)), registry.FRAME_BASE_LINK)
    targets = straight + np.array([[x, y, 0.08] for x in (-0.1, 0.2) for y in (-0.1, 0.0, 0.1)])
    batch = level_foot_ik(leg, targets.reshape(2, 3, 3))
    assert batch.shape == (2, 3, 6)
    for target, q in zip(targets, batch.reshape(-1, 6)):
        np.testing.assert_array_equal(q, level_foot_ik(leg, target))
    result = doctest.testmod(level_foot)
    assert result.attempted > 0 and result.failed == 0
    # The docstring's example, by hand: atan2(0.1 m beside, 0.85 m below the hip).
    q = level_foot_ik('left', [0.0, 0.225, -1.2])
    assert abs(q[1] - np.arctan2(0.1, 0.85)) < 1e-15


def test_refusals():
    leg = MODEL.leg('left')
    straight = point_from_dh_base(foot_position(leg, np.zeros(6)), registry.FRAME_BASE_LINK)
    with pytest.raises(UnreachableTarget, match='out of reach'):
        level_foot_ik(leg, straight + [0.0, 0.0, -0.001])          # below the straight leg
    with pytest.raises(UnreachableTarget, match='out of reach'):
        level_foot_ik(leg, straight + [0.0, 0.3, 0.0])             # beside it at full length
    with pytest.raises(UnreachableTarget, match='out of reach'):  # one bad target in a batch
        level_foot_ik(leg, np.stack([straight + [0.0, 0.0, 0.1], straight + [0.5, 0.0, 0.0]]))
    with pytest.raises(InvalidRequest, match='finite points'):
        level_foot_ik(leg, [0.0, 0.1])
    with pytest.raises(InvalidRequest, match='finite points'):
        level_foot_ik(leg, [0.0, np.nan, -1.0])
    with pytest.raises(InvalidRequest, match='unknown frame'):
        level_foot_ik(leg, straight, frame='odom')
    # Targets just inside the reach are solved (the straight leg itself: all joints zero).
    assert np.abs(level_foot_ik(leg, straight)).max() < 1e-7
    assert np.linalg.norm(foot_position(leg, level_foot_ik(
        leg, point_to_dh_base(straight, registry.FRAME_BASE_LINK), frame='dh_base'))
        - point_to_dh_base(straight, registry.FRAME_BASE_LINK)) < TOL
