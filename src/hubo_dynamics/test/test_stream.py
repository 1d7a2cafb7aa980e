"""The torque stream's per-message logic: joint order, sample arrays, acceleration source."""

import doctest

from builtin_interfaces.msg import Duration
from hubo_common.params import defaults
from hubo_description.model import load_model
from hubo_dynamics import stream
from hubo_dynamics.differentiation import FilteredDifferentiator
from hubo_dynamics.leg_dynamics import LegDynamics
from hubo_dynamics.plan import Plan
from hubo_dynamics.robot import rnea_robot
from hubo_dynamics.stream import (AccelerationSource, joint_arrays, JointOrder, LegTorques,
                                  model_defaults, plan_arrays, Rejected, sample_motion, SPECS)
import numpy as np
import pytest
from trajectory_msgs.msg import JointTrajectoryPoint

MODEL = load_model()


def test_docstring_examples():
    result = doctest.testmod(stream)
    assert result.attempted > 0 and result.failed == 0


def test_defaults_come_from_the_table_and_the_model():
    values = {**defaults(SPECS), **model_defaults(MODEL)}
    assert values['gravity'] == MODEL.gravity and values['acceleration_source'] == 'auto'
    assert values['link_masses_right'] == MODEL.legs['right'].link_mass.tolist()
    assert all(v is not None for v in values.values())


def test_joint_order_and_arrays():
    order = JointOrder(MODEL.joint_names)
    names = list(reversed(MODEL.joint_names))
    index = order(names)
    assert order(names) is index                                   # cached
    q, qd = joint_arrays(index, list(range(12)), [])
    assert q.tolist() == list(range(11, -1, -1)) and qd is None
    for args, kind in (((names[:-1],), 'missing or duplicate joints'),
                       ((names[:-1] + names[:1],), 'missing or duplicate joints'),
                       ((names[:-1] + ['tail_wag'],), 'unknown joint names')):
        with pytest.raises(Rejected, match=kind):
            order(*args)
    with pytest.raises(Rejected, match='wrong array lengths'):
        joint_arrays(index, [0.0] * 11, [])
    with pytest.raises(Rejected, match='non-finite'):
        joint_arrays(index, [0.0] * 12, [float('nan')] * 12)


def test_acceleration_source():
    plan = Plan([0.0, 2.0], [[0.0] * 12, [3.0] * 12], [[0.0] * 12, [3.0] * 12],
                [[1.5] * 12, [1.5] * 12])
    q, qd = np.full(12, 0.75), np.full(12, 1.5)               # on the plan at t = 1
    diff = FilteredDifferentiator(12, 0.01)
    _, qdd = sample_motion(AccelerationSource.AUTO, diff, plan, 1.0, q, qd)
    np.testing.assert_allclose(qdd, 1.5)
    _, qdd = sample_motion(AccelerationSource.FINITE_DIFFERENCE, diff, plan, 1.01, q, qd)
    assert not np.allclose(qdd, 1.5)
    with pytest.raises(Rejected, match='does not match'):
        sample_motion(AccelerationSource.PLAN, diff, plan, 1.02, q + 1.0, qd)
    with pytest.raises(Rejected, match='no plan'):
        sample_motion(AccelerationSource.PLAN, diff, None, 1.03, q, qd)


def test_leg_torques_equal_the_robot_torques():
    rng = np.random.default_rng(5)
    masses = {'left': rng.uniform(1.0, 9.0, 6), 'right': rng.uniform(1.0, 9.0, 6)}
    legs = {side: LegDynamics.from_leg(MODEL.leg(side), masses[side]) for side in masses}
    torques = LegTorques(legs, 7.5)
    for q, qd, qdd in rng.uniform(-2.0, 2.0, (200, 3, 12)):
        np.testing.assert_allclose(torques(q, qd, qdd),
                                   rnea_robot(MODEL, q, qd, qdd, 7.5, legs)[0], atol=1e-9)


def test_plan_arrays_in_suite_order():
    points = [JointTrajectoryPoint(positions=[float(k), 10.0 + k], velocities=[0.0, 1.0],
                                   accelerations=[2.0, 3.0],
                                   time_from_start=Duration(sec=k, nanosec=500_000_000))
              for k in range(3)]
    times, q, qd, qdd = plan_arrays(points, np.array([1, 0]))
    assert times == [0.5, 1.5, 2.5] and q[:, 0].tolist() == [10.0, 11.0, 12.0]
    assert qd[0].tolist() == [1.0, 0.0] and qdd.shape == (3, 2)
    points[1].velocities = [0.0]
    with pytest.raises(ValueError):
        plan_arrays(points, np.array([1, 0]))


def test_plan_of_message_rejects_what_a_node_cannot_use():
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    names = list(load_model().joint_names)
    order = JointOrder(names)

    def message(joints, times, width=12):
        points = [JointTrajectoryPoint(positions=[0.0] * width, velocities=[0.0] * width,
                                       accelerations=[0.0] * width,
                                       time_from_start=Duration(sec=int(t))) for t in times]
        return JointTrajectory(joint_names=joints, points=points)

    plan = stream.plan_of_message(message(names, [0, 1]), order, (1e-5, 1e-4), 3.0)
    assert plan.duration == 1.0 and plan.start_stamp == 3.0
    assert stream.plan_of_message(message(names, [0, 1]), order, (1e-5, 1e-4),
                                  0.0).start_stamp is None
    for msg, kind in ((message(names[:11] + ['x'], [0, 1]), 'plan: unknown joint names'),
                      (message(names, [1, 1]), 'plan: PlanError (lengths, NaN or times)'),
                      (message(names, [0, 1], width=11), 'plan: IndexError')):
        with pytest.raises(stream.Rejected) as err:
            stream.plan_of_message(msg, order, (1e-5, 1e-4), 0.0)
        assert str(err.value).startswith(kind), str(err.value)


def test_stream_input_counts_what_it_cannot_use_and_reads_the_rest():
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    names = list(load_model().joint_names)
    kinds = []
    source = stream.StreamInput(names, kinds.append)
    source.configure(defaults(stream.SPECS))
    assert source.sample(b'\x00\x01', None) is None
    bad = serialize_message(JointState(name=names[:3], position=[0.0] * 3))
    assert source.sample(bad, None) is None
    assert kinds == ['malformed message', 'missing or duplicate joints']
    good = JointState(name=names[::-1], position=[float(k) for k in range(12)][::-1])
    fields, q, qd, qdd = source.sample(serialize_message(good), None)
    assert q.tolist() == [float(k) for k in range(12)] and qd.shape == qdd.shape == (12,)
    from trajectory_msgs.msg import JointTrajectory
    assert source.plan_of(JointTrajectory(joint_names=names[:11] + ['x']), 0.0) is None
    assert kinds[-1] == 'plan: unknown joint names'
