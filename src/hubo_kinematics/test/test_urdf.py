"""The URDF (hubo_description.urdf) loaded by pinocchio: its soles are the suite's DH foot tips."""

from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_kinematics.kinematics import forward_kinematics
import numpy as np
import pinocchio as pin
import pytest

MODEL = load_model()
N_CONFIGURATIONS = 1000


@pytest.fixture(scope='module')
def urdf_model():
    return pin.buildModelFromXML(robot_urdf(MODEL))


def test_pinocchio_builds_both_legs(urdf_model):
    names = [urdf_model.names[j] for j in range(1, urdf_model.njoints)]
    assert sorted(names) == sorted(MODEL.joint_names) and urdf_model.nq == 12
    for side in registry.LEGS:
        assert urdf_model.existFrame(MODEL.leg(side).sole_frame)
        leg = MODEL.leg(side)
        for name, lower, upper in zip(leg.joint_names, leg.lower, leg.upper):
            idx = urdf_model.idx_qs[urdf_model.getJointId(name)]
            assert urdf_model.lowerPositionLimit[idx] == lower
            assert urdf_model.upperPositionLimit[idx] == upper


@pytest.mark.parametrize('side', registry.LEGS)
def test_sole_pose_equals_the_dh_foot_tip_in_base_link(urdf_model, side):
    leg = MODEL.leg(side)
    rng = np.random.default_rng(21 if side == 'left' else 22)
    Q = rng.uniform(leg.lower, leg.upper, (N_CONFIGURATIONS, 6))
    expected = frames.transform_from_dh_base(forward_kinematics(side, Q),
                                             registry.FRAME_BASE_LINK)
    data = urdf_model.createData()
    sole = urdf_model.getFrameId(leg.sole_frame)
    idx = [urdf_model.idx_qs[urdf_model.getJointId(name)] for name in leg.joint_names]
    q_full = pin.neutral(urdf_model)
    position_error = rotation_error = 0.0
    for q, T in zip(Q, expected):
        q_full[idx] = q
        pin.framesForwardKinematics(urdf_model, data, q_full)
        placement = data.oMf[sole]           # the root link is base_link: world = base_link
        position_error = max(position_error, np.max(np.abs(placement.translation - T[:3, 3])))
        rotation_error = max(rotation_error, np.max(np.abs(placement.rotation - T[:3, :3])))
    assert position_error <= 1e-12, position_error
    assert rotation_error <= 1e-12, rotation_error
