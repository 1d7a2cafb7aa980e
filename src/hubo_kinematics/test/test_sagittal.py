"""The analytic sagittal leg IK against the forward kinematics, and its refusals."""

from hubo_description import registry
from hubo_description.frames import point_to_dh_base
from hubo_description.model import load_model
from hubo_kinematics.exceptions import InvalidRequest, UnreachableTarget
from hubo_kinematics.kinematics import foot_position
from hubo_kinematics.sagittal import sagittal_leg_ik
import numpy as np
import pytest

MODEL = load_model()


@pytest.mark.parametrize('leg', registry.LEGS)
@pytest.mark.parametrize('forward, height', [(0.0, -1.2), (0.15, -1.15), (-0.1, -1.1)])
def test_round_trip_through_the_forward_kinematics(leg, forward, height):
    model_leg = MODEL.leg(leg)
    straight = foot_position(model_leg, np.zeros(6))
    target = point_to_dh_base([forward, 0.0, height], 'base_link')
    target[0] = straight[0]          # in the hip's sagittal plane
    q = sagittal_leg_ik(model_leg, target)
    np.testing.assert_allclose(foot_position(model_leg, q), target, atol=1e-12)
    assert q[0] == q[1] == q[5] == 0.0
    assert abs(q[2] + q[3] + q[4]) < 1e-12    # sole level


def test_refusals():
    leg = MODEL.leg('left')
    with pytest.raises(InvalidRequest, match='must equal the hip'):
        sagittal_leg_ik(leg, point_to_dh_base([0.0, 0.3, -1.2], 'base_link'))
    straight = foot_position(leg, np.zeros(6))
    with pytest.raises(UnreachableTarget, match='out of reach'):
        sagittal_leg_ik(leg, straight + np.array([0.0, 0.0, -0.01]))


def test_a_batch_of_targets_gives_each_target_its_joints():
    leg = MODEL.leg('left')
    straight = foot_position(leg, np.zeros(6))
    targets = straight + np.array([[0.0, y, dz] for y in (-0.2, 0.0, 0.15) for dz in (0.03, 0.1)])
    batch = sagittal_leg_ik(leg, targets.reshape(3, 2, 3))
    assert batch.shape == (3, 2, 6)
    for target, q in zip(targets, batch.reshape(-1, 6)):
        np.testing.assert_array_equal(q, sagittal_leg_ik(leg, target))
        assert np.linalg.norm(foot_position(leg, q) - target) < 1e-9
    with pytest.raises(UnreachableTarget, match='out of reach'):
        sagittal_leg_ik(leg, np.stack([targets[0], straight + [0.0, 0.0, -0.01]]))
