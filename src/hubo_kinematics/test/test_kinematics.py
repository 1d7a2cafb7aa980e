"""FK and position Jacobian: pinocchio cross-check, finite differences, facts of Fig. 2."""

from hubo_description import registry
from hubo_description.model import load_model
from hubo_kinematics.exceptions import InvalidRequest
from hubo_kinematics.kinematics import (dh_transform, foot_position, forward_kinematics,
                                        joint_axes, link_frames, position_jacobian)
from hubo_kinematics.pin_reference import PinLeg, raw_limits, raw_model
import numpy as np
import pytest

LEGS = registry.LEGS
EXACT = 1e-12


def random_q(leg, n, seed, wide=False):
    rng = np.random.default_rng(seed)
    if wide:
        return rng.uniform(-np.pi, np.pi, size=(n, 6))
    model_leg = load_model().leg(leg)
    return rng.uniform(model_leg.lower, model_leg.upper, size=(n, 6))


@pytest.mark.parametrize('leg', LEGS)
@pytest.mark.parametrize('wide', [False, True])
def test_fk_and_jacobian_match_pinocchio(leg, wide):
    ref = PinLeg(leg)
    qs = random_q(leg, 200, 1 + wide, wide)
    T = forward_kinematics(leg, qs)
    J = position_jacobian(leg, qs)
    for q, T_i, J_i in zip(qs, T, J):
        np.testing.assert_allclose(T_i, ref.foot_pose(q), rtol=0, atol=EXACT)
        np.testing.assert_allclose(J_i, ref.jacobian(q), rtol=0, atol=EXACT)


@pytest.mark.parametrize('leg', LEGS)
def test_jacobian_matches_central_differences(leg):
    h = 1e-6
    for q in random_q(leg, 20, 3):
        J = position_jacobian(leg, q)
        fd = np.empty((3, 6))
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = h
            fd[:, j] = (foot_position(leg, q + dq) - foot_position(leg, q - dq)) / (2 * h)
        np.testing.assert_allclose(J, fd, rtol=0, atol=1e-9)


def test_vectorised_shapes_and_consistency():
    qs = random_q('left', 12, 4).reshape(3, 4, 6)
    frames = link_frames('left', qs)
    assert frames.shape == (3, 4, 8, 4, 4)
    assert forward_kinematics('left', qs).shape == (3, 4, 4, 4)
    assert position_jacobian('left', qs).shape == (3, 4, 3, 6)
    np.testing.assert_allclose(frames[1, 2], link_frames('left', qs[1, 2]), rtol=0, atol=0)
    np.testing.assert_array_equal(frames[..., 0, :, :], np.broadcast_to(np.eye(4), (3, 4, 4, 4)))
    R = forward_kinematics('left', qs)[..., :3, :3]
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape),
                               atol=EXACT)


def test_axes_at_zero_as_found_from_the_table():
    # z1 = +z, z2 = -y, z3 = +x, z4 = +x, z5 = +x, z6 = -y (both legs).
    expected = np.array([[0, 0, 1], [0, -1, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0], [0, -1, 0]])
    for leg in LEGS:
        np.testing.assert_allclose(joint_axes(leg, np.zeros(6)), expected, rtol=0, atol=EXACT)


@pytest.mark.parametrize('leg, x', [('left', 0.125), ('right', -0.125)])
def test_zero_pose_and_lateral_sign(leg, x):
    # a_0 = +0.125 is the left leg (frame-0 x points left); the last 0.35 m link points down.
    frames = link_frames(leg, np.zeros(6))
    np.testing.assert_allclose(frames[1, :3, 3], [x, 0, 0], atol=EXACT)
    np.testing.assert_allclose(frames[4, :3, 3], [x, 0, -0.46], atol=EXACT)
    np.testing.assert_allclose(frames[6, :3, 3], [x, 0, -0.927], atol=EXACT)
    np.testing.assert_allclose(frames[7, :3, 3], [x, 0, -1.277], atol=EXACT)


@pytest.mark.parametrize('leg', LEGS)
def test_knee_flexion_swings_the_shank_to_plus_y(leg):
    for knee in np.deg2rad([10.0, 45.0, 90.0, 150.0]):
        q = np.array([0, 0, 0, knee, 0, 0])
        frames = link_frames(leg, q)
        ankle = frames[6, :3, 3] - frames[4, :3, 3]
        np.testing.assert_allclose(ankle, 0.467 * np.array([0, np.sin(knee), -np.cos(knee)]),
                                   atol=EXACT)
        assert ankle[1] > 0


def test_legs_are_mirror_images():
    # Mirror x -> -x: the left leg with (yaw, roll, ankle roll) negated is the right leg mirrored.
    flip = np.array([-1, -1, 1, 1, 1, -1])
    for q in random_q('right', 50, 5, wide=True):
        p_right = foot_position('right', q)
        p_left = foot_position('left', q * flip)
        np.testing.assert_allclose(p_left, p_right * [-1, 1, 1], atol=EXACT)


def test_limits_from_table_2_and_mirrored_for_left():
    model = load_model()
    deg = np.rad2deg
    right, left = model.leg('right'), model.leg('left')
    np.testing.assert_allclose(deg(right.lower), [-77, -90, -90, 0, -90, -40], atol=1e-12)
    np.testing.assert_allclose(deg(right.upper), [60, 38, 90, 150, 90, 20], atol=1e-12)
    np.testing.assert_allclose(deg(left.lower), [-60, -38, -90, 0, -90, -20], atol=1e-12)
    np.testing.assert_allclose(deg(left.upper), [77, 90, 90, 150, 90, 40], atol=1e-12)
    flip = np.array([-1, -1, 1, 1, 1, -1])
    np.testing.assert_allclose(np.where(flip < 0, -right.upper, right.lower), left.lower)
    raw = raw_model()
    for name in LEGS:
        lo, hi = raw_limits(raw, name)
        np.testing.assert_allclose(model.leg(name).lower, lo, atol=1e-15)
        np.testing.assert_allclose(model.leg(name).upper, hi, atol=1e-15)


def test_docstring_examples():
    np.testing.assert_allclose(forward_kinematics('left', np.zeros(6))[:3, 3],
                               [0.125, 0, -1.277], atol=EXACT)
    np.testing.assert_allclose(position_jacobian('right', np.zeros(6))[:, :2],
                               [[0, 1.277], [0, 0], [0, 0]], atol=EXACT)
    np.testing.assert_allclose(dh_transform(0.0, 0.5, np.pi / 2, 0.0)[:3, :],
                               [[0, -1, 0, 0.5], [1, 0, 0, 0], [0, 0, 1, 0]], atol=EXACT)


@pytest.mark.parametrize('leg, q, match', [
    ('middle', np.zeros(6), 'unknown leg'),
    ('left', np.zeros(5), '6 joint values'),
    ('left', [0, 0, 0, np.nan, 0, 0], 'NaN'),
    ('left', [0, 0, 0, np.inf, 0, 0], 'NaN or inf'),
    ('left', ['a', 0, 0, 0, 0, 0], 'not numeric'),
])
def test_bad_input(leg, q, match):
    with pytest.raises(InvalidRequest, match=match):
        forward_kinematics(leg, q)


@pytest.mark.parametrize('leg', LEGS)
def test_scalar_kinematics_match_the_vectorised_ones(leg):
    from hubo_kinematics.scalar import scalar_leg
    fast = scalar_leg(load_model().leg(leg))
    for q in random_q(leg, 100, 6, wide=True):
        T, J = fast.pose_and_jacobian(q)
        np.testing.assert_allclose(T, forward_kinematics(leg, q), rtol=0, atol=1e-14)
        np.testing.assert_allclose(J, position_jacobian(leg, q), rtol=0, atol=1e-14)
    T, _ = fast.pose_and_jacobian([0.0] * 6)
    np.testing.assert_allclose(T[:3, 3], [0.125 if leg == 'left' else -0.125, 0, -1.277],
                               atol=EXACT)
