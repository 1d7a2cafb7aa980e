"""Frame changes between dh_base and base_link."""

from hubo_description import frames
from hubo_kinematics.exceptions import InvalidRequest
from hubo_kinematics.kinematics import forward_kinematics, position_jacobian
import numpy as np
import pytest


def test_axes_map_as_documented():
    # dh_base x (left) = base_link +y, dh_base y (backward) = base_link -x, z = z.
    np.testing.assert_allclose(frames.point_from_dh_base(np.eye(3), 'base_link'),
                               [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose(frames.point_from_dh_base([1.0, 0.0, 0.0], ''), [0, 1, 0],
                               atol=1e-15)
    np.testing.assert_allclose(frames.point_to_dh_base([1.0, 0.0, 0.0], ''), [0, -1, 0],
                               atol=1e-15)


@pytest.mark.parametrize('frame', ['', 'base_link', 'dh_base'])
def test_round_trips(frame):
    rng = np.random.default_rng(0)
    p = rng.normal(size=(5, 3))
    np.testing.assert_allclose(frames.point_to_dh_base(frames.point_from_dh_base(p, frame),
                                                       frame), p, atol=1e-15)
    np.testing.assert_allclose(frames.vector_to_dh_base(frames.vector_from_dh_base(p, frame),
                                                        frame), p, atol=1e-15)
    T = forward_kinematics('left', rng.uniform(-1, 1, size=(4, 6)))
    np.testing.assert_allclose(frames.transform_to_dh_base(frames.transform_from_dh_base(T, frame),
                                                           frame), T, atol=1e-15)


def test_jacobian_rotates_like_points():
    q = np.array([0.1, -0.2, 0.3, 0.9, -0.4, 0.05])
    h = 1e-6
    J = frames.jacobian_from_dh_base(position_jacobian('right', q), 'base_link')
    dq = np.zeros(6)
    dq[3] = h
    fk = forward_kinematics
    fd = (frames.transform_from_dh_base(fk('right', q + dq), 'base_link')[:3, 3]
          - frames.transform_from_dh_base(fk('right', q - dq), 'base_link')[:3, 3]) / (2 * h)
    np.testing.assert_allclose(J[:, 3], fd, atol=1e-9)


@pytest.mark.parametrize('bad', ['map', 'world', 'BASE_LINK', None])
def test_unknown_frame_raises(bad):
    with pytest.raises(InvalidRequest, match='unknown frame'):
        frames.point_to_dh_base([0, 0, 0], bad)


def test_quaternion_matches_pinocchio_and_round_trips():
    import pinocchio as pin
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, size=(200, 6)):
        R = forward_kinematics('left', q)[:3, :3]
        quat = frames.quaternion_from_matrix(R)
        ref = pin.Quaternion(R).coeffs()  # (x, y, z, w)
        ref = -ref if ref[3] < 0 else ref
        np.testing.assert_allclose(quat, ref, atol=1e-12)
        np.testing.assert_allclose(frames.matrix_from_quaternion(quat), R, atol=1e-12)
    np.testing.assert_allclose(frames.quaternion_from_matrix(np.diag([1.0, -1.0, -1.0])),
                               [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(frames.quaternion_from_matrix(np.diag([-1.0, -1.0, 1.0])),
                               [0, 0, 1, 0], atol=1e-15)
