"""hubo_dynamics node: a real process fed a plan and a /joint_states stream over DDS."""

import struct

from builtin_interfaces.msg import Duration, Time
from hubo_common.ros import PLAN_QOS, seconds_to_duration, STREAM_QOS
from hubo_common.testing import client_node, node_process, wait_for
from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics.differentiation import FilteredDifferentiator
from hubo_dynamics.node import DynamicsNode
from hubo_dynamics.robot import rnea_robot
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

T_SEG = 0.5
STEP = 0.05
TORQUE_TOL = 1e-6  # N m: the plan match stops at 1 ns of plan time
WARM_UP_T = -5.0   # [s] plan time of the warm-up samples: over max_gap (0.5 s) before the test's


@pytest.fixture
def ros():
    with client_node('dynamics_test_client') as (node, executor):
        yield node, executor


def _motion():
    rng = np.random.default_rng(12)
    poses = rng.uniform(-0.4, 0.4, (3, 12))
    poses[:, [3, 9]] = np.abs(poses[:, [3, 9]])  # knees flexed

    def state(t):
        k = min(int(t // T_SEG), 1)
        s = min((t - k * T_SEG) / T_SEG, 1.0)
        d = poses[k + 1] - poses[k]
        return (poses[k] + d * (3 * s * s - 2 * s ** 3), d * (6 * s - 6 * s * s) / T_SEG,
                d * (6 - 12 * s) / T_SEG ** 2)
    return state, 2 * T_SEG


def _stamp(t):
    return Time(sec=int(t), nanosec=int(round((t - int(t)) * 1e9)))


def _t(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _joint_state(names, t, q, qd, order=None):
    order = np.arange(len(names)) if order is None else order
    msg = JointState(name=[names[i] for i in order], position=[float(q[i]) for i in order],
                     velocity=[float(qd[i]) for i in order])
    msg.header.stamp = _stamp(t)
    return msg


def test_node_end_to_end(ros):
    node, executor = ros
    model = load_model()
    names = model.joint_names
    state, duration = _motion()
    times = np.arange(0.0, duration + STEP / 2, STEP)
    plan_q, plan_qd, plan_qdd = (np.array(x) for x in zip(*(state(t) for t in times)))

    torques, plans = [], []
    node.create_subscription(JointState, registry.JOINT_TORQUES, torques.append, STREAM_QOS)
    node.create_subscription(JointTrajectory, registry.TRAJECTORY_TORQUES, plans.append, PLAN_QOS)
    plan_pub = node.create_publisher(JointTrajectory, registry.TRAJECTORY, PLAN_QOS)
    js_pub = node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)

    def spin():
        executor.spin_once(timeout_sec=0.05)

    with node_process('hubo_dynamics.node') as proc:
        assert wait_for(lambda: js_pub.get_subscription_count() > 0
                        and plan_pub.get_subscription_count() > 0, 20.0, spin=spin), \
            'node did not subscribe'
        base = 1000.0  # stamp of plan time 0
        # Those counts are this side's view of the matches. Warm-up samples, long before the
        # test's (the node's differentiator restarts after the gap), until one comes back as
        # torques: then /joint_states and /hubo/joint_torques are matched at both ends.
        n_warm = 0
        while not torques and n_warm < 100:
            js_pub.publish(_joint_state(names, base + WARM_UP_T + 0.01 * n_warm, plan_q[0],
                                        np.zeros(12)))
            n_warm += 1
            wait_for(lambda: torques, 0.2, spin=spin)
        assert torques, 'no torques for the warm-up samples'
        plan = JointTrajectory(joint_names=list(names))
        plan.header.stamp = _stamp(base)
        plan.points = [JointTrajectoryPoint(positions=q.tolist(), velocities=v.tolist(),
                                            accelerations=a.tolist(),
                                            time_from_start=seconds_to_duration(t, Duration))
                       for q, v, a, t in zip(plan_q, plan_qd, plan_qdd, times)]
        plan_pub.publish(plan)
        assert wait_for(lambda: plans, 10.0, spin=spin), 'no /hubo/trajectory_torques'
        expected = rnea_robot(model, plan_q, plan_qd, plan_qdd)
        got = np.array([pt.effort for pt in plans[0].points])
        assert got.shape == expected.shape
        np.testing.assert_allclose(got, expected, atol=1e-9)
        assert list(plans[0].joint_names) == list(names)

        # On-plan samples (joints shuffled), bad messages in between, then off-plan samples.
        rng = np.random.default_rng(3)
        sent, bad_stamps = [], []
        for k, t in enumerate(np.arange(0.013, duration, 0.0173)):
            q, qd, qdd = state(t)
            js_pub.publish(_joint_state(names, base + t, q, qd, rng.permutation(12)))
            sent.append((base + t, q, qd, qdd, True))
            if k % 10 == 3:
                tb = base + t + 0.001
                bad = [_joint_state(names, tb, q, qd), _joint_state(names, tb + 1e-4, q, qd),
                       _joint_state(names, tb + 2e-4, q, qd)]
                bad[0].name[4] = 'tail_wag'
                bad[1].position = bad[1].position[:-1]
                bad[2].velocity[7] = float('nan')
                # Truncated bytes: the node reads raw messages itself (hubo_common.cdr).
                bad.append(serialize_message(_joint_state(names, tb + 3e-4, q, qd))[:150])
                for msg in bad:
                    js_pub.publish(msg)
                bad_stamps += [tb, tb + 1e-4, tb + 2e-4, tb + 3e-4]
        for t in np.arange(duration + 0.01, duration + 0.05, 0.01):  # the held end pose
            js_pub.publish(_joint_state(names, base + t, plan_q[-1], np.zeros(12)))
            sent.append((base + t, plan_q[-1], np.zeros(12), np.zeros(12), True))
        for t in np.arange(duration + 0.1, duration + 0.3, 0.01):  # off plan: 0.2 rad away
            q = plan_q[-1] + 0.2 + 0.1 * (t - duration) ** 2
            qd = np.full(12, 0.2 * (t - duration))
            js_pub.publish(_joint_state(names, base + t, q, qd))
            sent.append((base + t, q, qd, None, False))
        # The torques of the last sample: all earlier ones have come (one publisher, reliable,
        # in order), the torques of any bad message too.
        t_last = sent[-1][0]
        assert wait_for(lambda: torques and abs(_t(torques[-1]) - t_last) < 1e-9, 15.0,
                        spin=spin), f'received {len(torques)} of {len(sent)} torques'
        assert proc.poll() is None, 'node died'

    tested = [m for m in torques if _t(m) > base + WARM_UP_T / 2]   # the warm-up's left out
    assert len(tested) == len(sent), 'bad messages must be skipped'
    diff = FilteredDifferentiator(12, 0.01)
    for msg, (t, q, qd, qdd, on_plan) in zip(tested, sent):
        assert msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 == pytest.approx(t, abs=1e-9)
        assert list(msg.name) == list(names)
        _, qdd_fd, _ = diff.update(t, q, qd)
        acc = qdd if on_plan else qdd_fd
        np.testing.assert_allclose(msg.position, q, atol=1e-12)
        np.testing.assert_allclose(msg.effort, rnea_robot(model, q, qd, acc)[0], atol=TORQUE_TOL)
    assert 'unknown joint names' in proc.output
    assert 'skipped message: malformed message' in proc.output
    assert 'Traceback' not in proc.output and proc.returncode == 0, proc.output


def test_parameters_are_validated(ros):
    dyn = DynamicsNode()
    try:
        bad = [Parameter('acceleration_source', value='guess'),
               Parameter('link_masses_left', value=[1.0, 2.0]),
               Parameter('link_masses_right', value=[1.0, 2.0, 3.0, 4.0, 5.0, -6.0]),
               Parameter('gravity', value=-1.0),
               Parameter('filter_time_constant', value=50.0)]
        for param in bad:
            assert not dyn.set_parameters([param])[0].successful, param.name
        good = [Parameter('acceleration_source', value='finite_difference'),
                Parameter('link_masses_left', value=[1.0] * 6), Parameter('gravity', value=0.0)]
        assert all(r.successful for r in dyn.set_parameters(good))
        assert dyn._gravity == 0.0 and dyn._legs['left'].mass.tolist() == [1.0] * 6
    finally:
        dyn.destroy_node()


def test_bad_plans_are_counted_and_skipped(ros):
    dyn = DynamicsNode()
    try:
        names = list(load_model().joint_names)

        def plan(times, accelerations=True, value=0.1, joint_names=names):
            msg = JointTrajectory(joint_names=list(joint_names))
            msg.points = [JointTrajectoryPoint(
                positions=[value] * 12, velocities=[0.0] * 12,
                accelerations=[0.0] * 12 if accelerations else [],
                time_from_start=seconds_to_duration(t, Duration)) for t in times]
            return msg
        dyn._on_plan(serialize_message(plan([0.0, 1.0])))
        good = dyn._plan
        assert good is not None and good.duration == 1.0
        bad = [plan([0.0, 1.0], joint_names=names[:-1] + ['tail_wag']),
               plan([0.0, 1.0], accelerations=False), plan([0.0, 1.0], value=float('nan')),
               plan([0.0, 0.0]), plan([])]
        for msg in bad:
            dyn._on_plan(serialize_message(msg))
        assert dyn._plan is good
        assert sum(dyn._reject.counts.values()) == len(bad)
        assert all(kind.startswith('plan: ') for kind in dyn._reject.counts)
    finally:
        dyn.destroy_node()


def test_a_republished_plan_is_restamped_not_recomputed(ros, monkeypatch):
    import hubo_dynamics.node as dynamics_node
    computed = []
    real_rnea = dynamics_node.rnea_robot
    monkeypatch.setattr(dynamics_node, 'rnea_robot',
                        lambda *a, **k: computed.append(1) or real_rnea(*a, **k))
    dyn = DynamicsNode()
    try:
        published = []
        monkeypatch.setattr(dyn._plan_pub, 'publish', published.append)
        model = load_model()
        state, duration = _motion()
        times = np.arange(0.0, duration + STEP / 2, STEP)
        q, qd, qdd = (np.array(x) for x in zip(*(state(t) for t in times)))

        def plan(stamp, offset=0.0):
            msg = JointTrajectory(joint_names=list(model.joint_names))
            msg.header.stamp = _stamp(stamp)
            msg.points = [JointTrajectoryPoint(
                positions=(p + offset).tolist(), velocities=v.tolist(), accelerations=a.tolist(),
                time_from_start=seconds_to_duration(t, Duration))
                for p, v, a, t in zip(q, qd, qdd, times)]
            return serialize_message(msg)

        def restamped(raw, stamp):   # as hubo_trajectory republishes a looping plan
            return raw[:4] + struct.pack('<iI', int(stamp), round(stamp % 1 * 1e9)) + raw[12:]
        first = plan(1000.0)
        for raw in (first, restamped(first, 1003.5), restamped(first, 1007.0)):   # a loop
            dyn._on_plan(raw)
        # Serialized anew, the same plan may differ in its CDR padding bytes: recomputed.
        dyn._on_plan(plan(1010.0, offset=0.01))
        assert len(computed) == 2 and len(published) == 4
        out = [deserialize_message(raw, JointTrajectory) for raw in published]
        assert [_t(m) for m in out] == [1000.0, 1003.5, 1007.0, 1010.0]
        efforts = [np.array([pt.effort for pt in m.points]) for m in out]
        np.testing.assert_allclose(efforts[0], rnea_robot(model, q, qd, qdd), atol=1e-9)
        assert np.array_equal(efforts[1], efforts[0]) and np.array_equal(efforts[2], efforts[0])
        assert not np.array_equal(efforts[3], efforts[0])
        # A sample of the third pass matches the restamped plan by its stamp.
        dyn._on_plan(restamped(first, 1007.0))
        t = 0.6
        q_t, qd_t, qdd_t = state(t)
        t_match, acc = dyn._plan.match(q_t, qd_t, 1007.0 + t)
        assert t_match == pytest.approx(t, abs=1e-9)
        np.testing.assert_allclose(acc, qdd_t, atol=1e-6)
    finally:
        dyn.destroy_node()
