"""The 3D view's robot from the URDF (pinocchio) against the suite's DH model."""

from hubo_dashboard.view import RobotView
from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_kinematics.kinematics import forward_kinematics
import numpy as np
import pinocchio as pin
import pytest

MODEL = load_model()
VIEW = RobotView(robot_urdf(MODEL))


def random_configuration(rng, leg):
    lower, upper = np.asarray(leg.lower), np.asarray(leg.upper)
    return lower + rng.random(6) * (upper - lower)


def test_the_bodies_are_the_urdf_joints_with_their_cylinders_and_soles():
    assert [body.name for body in VIEW.bodies] == list(MODEL.joint_names)
    for k, body in enumerate(VIEW.bodies):
        assert body.parent == (-1 if k % 6 == 0 else k - 1)       # two chains from base_link
        assert body.leg == registry.LEGS[k // 6] and len(body.cylinders) == 1
        assert len(body.soles) == (1 if k % 6 == 5 else 0)
        np.testing.assert_allclose(body.rotation @ body.rotation.T, np.eye(3), atol=1e-12)


def test_the_feet_are_the_dh_forward_kinematics():
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = {leg: random_configuration(rng, MODEL.leg(leg)) for leg in registry.LEGS}
        feet = VIEW.feet(VIEW.configuration(MODEL.joint_names, np.concatenate(
            [q[leg] for leg in registry.LEGS])))
        for leg in registry.LEGS:
            T = frames.transform_from_dh_base(forward_kinematics(leg, q[leg]),
                                              registry.FRAME_BASE_LINK)
            np.testing.assert_allclose(feet[leg], T[:3, 3], atol=1e-12)


def test_chaining_origins_and_motions_gives_pinocchios_frames():
    """What the page draws: each body = parent * origin * motion (no translation moves)."""
    rng = np.random.default_rng(3)
    q = np.concatenate([random_configuration(rng, MODEL.leg(leg)) for leg in registry.LEGS])
    q_pin = VIEW.configuration(MODEL.joint_names, q)
    motions = VIEW.motions(q_pin)
    data = VIEW.model.createData()
    pin.forwardKinematics(VIEW.model, data, q_pin)
    poses = []
    for k, body in enumerate(VIEW.bodies):
        R_parent, p_parent = (np.eye(3), np.zeros(3)) if body.parent < 0 else poses[body.parent]
        R = R_parent @ body.rotation @ motions[k]
        p = p_parent + R_parent @ body.position
        poses.append((R, p))
        np.testing.assert_allclose(R, data.oMi[k + 1].rotation, atol=1e-12)
        np.testing.assert_allclose(p, data.oMi[k + 1].translation, atol=1e-12)


def test_unknown_joint_names_are_ignored_and_missing_ones_are_zero():
    q = VIEW.configuration(['l_knee_pitch', 'not_a_joint'], [0.5, 3.0])
    assert q.shape == (12,) and q[3] == 0.5 and np.count_nonzero(q) == 1


def test_straight_legs_stand_on_the_ground_under_base_link():
    assert VIEW.standing_height() == pytest.approx(
        -frames.transform_from_dh_base(forward_kinematics('left', np.zeros(6)),
                                       registry.FRAME_BASE_LINK)[2, 3], abs=1e-12)


def test_a_broken_urdf_is_a_clear_error():
    with pytest.raises(ValueError, match='the URDF cannot be read'):
        RobotView('<robot name="x"><link name="a"/><joint name="j" type="revolute"/></robot>')
