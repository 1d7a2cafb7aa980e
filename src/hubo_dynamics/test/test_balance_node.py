"""hubo_balance node: a real process fed a walk plan and its /joint_states over DDS."""

from builtin_interfaces.msg import Time
from hubo_common.ros import PLAN_QOS, seconds_to_duration, STREAM_QOS
from hubo_common.testing import client_node, node_process, wait_for
from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics.balance import balance_samples
from hubo_interfaces.msg import Balance, BalancePlan
from hubo_trajectory.motions import plan_motion
import numpy as np
import pytest
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

PLAN_DT = 0.02
SAMPLE_TOL = 1e-6   # [m], [N m]: the plan match stops at 1 ns of plan time
START = 100.0       # [s] stamp of the plan's start


@pytest.fixture
def ros():
    with client_node('balance_test_client') as (node, executor):
        yield node, executor


def _stamp(t):
    return Time(sec=int(t), nanosec=int(round((t - int(t)) * 1e9)))


def _warm_up(js_pub, names, samples, spin):
    # Until one sample comes back, the node's publishers may not be matched with ours yet.
    for k in range(100):
        js = JointState(name=list(names), position=[0.0] * 12, velocity=[0.0] * 12)
        js.header.stamp = _stamp(1.0 + 0.01 * k)
        js_pub.publish(js)
        if wait_for(lambda: samples, 0.2, spin):
            return
    raise AssertionError('no /hubo/balance for the warm-up samples')


def _walk_points():
    plan = plan_motion(registry.MOTION_WALK)
    times = np.arange(0.0, plan.duration + PLAN_DT / 2, PLAN_DT)
    sample = plan.sample(times)
    return times, sample.q, sample.qd, sample.qdd


def test_node_publishes_the_balance_of_the_plan_and_of_each_sample(ros):
    node, executor = ros
    model = load_model()
    names = model.joint_names
    times, q, qd, qdd = _walk_points()
    expected = balance_samples(model, q, qd, qdd)

    samples, plans, loaded = [], [], []
    node.create_subscription(Balance, registry.BALANCE, samples.append, STREAM_QOS)
    node.create_subscription(BalancePlan, registry.BALANCE_PLAN, plans.append, PLAN_QOS)
    node.create_subscription(JointState, registry.LOADED_TORQUES, loaded.append, STREAM_QOS)
    plan_pub = node.create_publisher(JointTrajectory, registry.TRAJECTORY, PLAN_QOS)
    js_pub = node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)

    def spin():
        executor.spin_once(timeout_sec=0.05)

    with node_process('hubo_dynamics.balance_node') as proc:
        assert wait_for(lambda: js_pub.get_subscription_count() > 0
                        and plan_pub.get_subscription_count() > 0, 30.0, spin), 'no subscriber'
        _warm_up(js_pub, names, samples, spin)
        msg = JointTrajectory(joint_names=list(names))
        msg.header.stamp, msg.header.frame_id = _stamp(START), registry.MOTION_WALK
        msg.points = [JointTrajectoryPoint(positions=a.tolist(), velocities=b.tolist(),
                                           accelerations=c.tolist(),
                                           time_from_start=seconds_to_duration(t, type(
                                               JointTrajectoryPoint().time_from_start)))
                      for t, a, b, c in zip(times, q, qd, qdd)]
        plan_pub.publish(msg)
        assert wait_for(lambda: plans, 30.0, spin), 'no /hubo/balance_plan'
        samples.clear()
        loaded.clear()
        picks = np.linspace(1, len(times) - 2, 12).astype(int)
        for k in picks:
            js = JointState(name=list(names), position=q[k].tolist(), velocity=qd[k].tolist())
            js.header.stamp = _stamp(START + times[k])
            js_pub.publish(js)

        def ours(msgs):   # not a late warm-up sample
            return [m for m in msgs if m.header.stamp.sec >= START - 1]
        assert wait_for(lambda: len(ours(samples)) >= len(picks)
                        and len(ours(loaded)) >= len(picks), 30.0, spin), \
            'no balance of the samples'
        assert proc.poll() is None
    samples, loaded = ours(samples), ours(loaded)

    out = plans[-1]
    assert (out.header.stamp.sec, out.header.frame_id) == (int(START), registry.FRAME_BASE_LINK)
    assert len(out.samples) == len(times) == len(out.base_position)
    margins = np.array([s.zmp_margin for s in out.samples])
    np.testing.assert_allclose(margins, expected.margin, atol=1e-12)
    assert out.min_zmp_margin == pytest.approx(expected.margin.min(), abs=1e-12)
    zmp = np.array([[s.zmp.x, s.zmp.y, s.zmp.z] for s in out.samples])
    np.testing.assert_allclose(zmp, expected.zmp, atol=1e-12)
    for msg_in, k in zip(samples, picks):
        assert (msg_in.header.stamp.sec, msg_in.header.stamp.nanosec) == \
            (_stamp(START + times[k]).sec, _stamp(START + times[k]).nanosec)
        assert msg_in.header.frame_id == registry.FRAME_BASE_LINK
        got = [msg_in.zmp.x, msg_in.zmp.y, msg_in.zmp.z, msg_in.com.x, msg_in.com.y,
               msg_in.com.z, msg_in.zmp_margin]
        want = [*expected.zmp[k], *expected.com[k], expected.margin[k]]
        np.testing.assert_allclose(got, want, atol=SAMPLE_TOL)
        assert [msg_in.left_contact, msg_in.right_contact] == expected.contact[k].tolist()
        assert len(msg_in.support_polygon) >= 4
    for msg_in, k in zip(loaded, picks):
        assert list(msg_in.name) == list(names)
        np.testing.assert_allclose(msg_in.effort, expected.loaded_torques[k], atol=SAMPLE_TOL)


def test_node_skips_bad_samples_and_keeps_running(ros):
    node, executor = ros
    samples = []
    node.create_subscription(Balance, registry.BALANCE, samples.append, STREAM_QOS)
    js_pub = node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)
    names = list(load_model().joint_names)

    def spin():
        executor.spin_once(timeout_sec=0.05)

    with node_process('hubo_dynamics.balance_node') as proc:
        assert wait_for(lambda: js_pub.get_subscription_count() > 0, 30.0, spin), 'no subscriber'
        _warm_up(js_pub, names, samples, spin)
        samples.clear()
        for bad in (JointState(name=names[:3], position=[0.0] * 3),
                    JointState(name=names, position=[float('nan')] * 12, velocity=[0.0] * 12)):
            js_pub.publish(bad)
        good = JointState(name=names, position=[0.0] * 12, velocity=[0.0] * 12)
        good.header.stamp = _stamp(50.0)
        js_pub.publish(good)
        assert wait_for(lambda: any(m.header.stamp.sec == 50 for m in samples), 30.0, spin), \
            'no balance of the good sample'
        assert proc.poll() is None
    samples = [m for m in samples if m.header.stamp.sec >= 2]   # not a late warm-up sample
    assert len(samples) == 1
    # Standing still on both feet: the ZMP is under the COM, 175 mm from the hull's front edge.
    assert samples[0].zmp.x == pytest.approx(samples[0].com.x, abs=1e-9)
    assert samples[0].zmp_margin == pytest.approx(0.175, abs=1e-9)
