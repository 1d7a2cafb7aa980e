"""The services' answers, called directly on message objects (no node, no DDS)."""

from geometry_msgs.msg import PointStamped
from hubo_common.params import defaults
from hubo_description import frames
from hubo_description.model import load_model
from hubo_interfaces.srv import ComputeFK, SolveIK
from hubo_kinematics import ik
from hubo_kinematics.answers import fk_answer, frame_transforms, ik_answer, SPECS
from hubo_kinematics.kinematics import forward_kinematics
import numpy as np
import pytest

Q = [0.1, -0.2, -0.4, 0.9, -0.3, 0.1]
MODEL = load_model()
TRANSFORMS = frame_transforms(MODEL)


def test_parameter_defaults_are_the_solver_defaults():
    assert defaults(SPECS) == {
        'ik_tolerance': ik.DEFAULT_TOL, 'ik_timeout': ik.DEFAULT_TIMEOUT,
        'ik_max_iterations': ik.DEFAULT_MAX_ITERATIONS, 'paper_steps': ik.DEFAULT_PAPER_STEPS,
        'path_duration': ik.DEFAULT_PATH_DURATION, 'rng_seed': ik.DEFAULT_RNG_SEED}


@pytest.mark.parametrize('frame', ['', 'dh_base'])
def test_fk_answer_fills_the_response_in_place(frame):
    response = ComputeFK.Response()
    request = ComputeFK.Request(leg='left', joint_positions=Q, frame_id=frame)
    assert fk_answer(request, response, MODEL, TRANSFORMS, lambda: 3_000_000_007) is response
    assert response.success, response.message
    T = frames.transform_from_dh_base(forward_kinematics('left', Q), frame)
    p = response.foot_pose.pose.position
    np.testing.assert_allclose([p.x, p.y, p.z], T[:3, 3], atol=1e-12)
    stamp = response.foot_pose.header.stamp
    assert (stamp.sec, stamp.nanosec) == (3, 7) and len(response.jacobian) == 18
    bad = fk_answer(ComputeFK.Request(leg='middle', joint_positions=Q), ComputeFK.Response(),
                    MODEL, TRANSFORMS, lambda: 0)
    assert not bad.success and 'unknown leg' in bad.message


def test_ik_answer_reaches_the_target_with_the_parameters():
    target = PointStamped()
    target.header.frame_id = 'dh_base'
    target.point.x, target.point.y, target.point.z = forward_kinematics('right', Q)[:3, 3]
    response = ik_answer(SolveIK.Request(leg='right', target=target), SolveIK.Response(), MODEL,
                         TRANSFORMS, defaults(SPECS))
    assert response.success and response.position_error < ik.DEFAULT_TOL, response.message
    assert list(response.path.joint_names) == list(MODEL.leg('right').joint_names)
    np.testing.assert_allclose(response.path.points[-1].positions, response.joint_positions)
    bad = ik_answer(SolveIK.Request(leg='right', target=target, timeout=-1.0),
                    SolveIK.Response(), MODEL, TRANSFORMS, defaults(SPECS))
    assert not bad.success and 'timeout' in bad.message
