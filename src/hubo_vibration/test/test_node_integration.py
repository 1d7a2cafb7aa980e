"""
Integration over DDS: the node as a process, disturbed through its service.

With control on, an injected angle decays without oscillation while the open-loop topic keeps
oscillating; with control off (parameter) the state oscillates too; bad parameter values and
requests are rejected; the swing leg and the reference follow /joint_states.
"""

from hubo_common.ros import STREAM_QOS
from hubo_common.testing import node_process, wait_for
from hubo_description import registry
from hubo_description.model import load_model
from hubo_interfaces.srv import InjectDisturbance
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

NOISE = 1e-6     # [rad] values this small count as zero (a decayed loop sits at ~1e-20)
RATE = 100.0     # [Hz] the node's default publish rate: samples are stamped 1 / RATE apart


class Probe:
    """Test-side node: records both topics, calls the service and sets parameters."""

    def __init__(self):
        self.node = rclpy.create_node('vibration_probe')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.samples = {'state': [], 'open_loop': []}
        for topic, buf in self.samples.items():
            self.node.create_subscription(JointState, f'/hubo/vibration/{topic}',
                                          lambda m, b=buf: b.append(m), STREAM_QOS)
        self.client = self.node.create_client(InjectDisturbance,
                                              registry.INJECT_DISTURBANCE)
        self.params = AsyncParameterClient(self.node, 'hubo_vibration')
        self.pub = self.node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)

    def spin(self, seconds=0.05):
        self.executor.spin_once(timeout_sec=seconds)

    def record(self, seconds, timeout=30.0):
        """Record the next ``seconds`` of samples (counted: RATE per second) of both topics."""
        n = int(round(seconds * RATE))
        for buf in self.samples.values():
            buf.clear()
        assert wait_for(lambda: all(len(b) >= n for b in self.samples.values()), timeout,
                        spin=self.spin), {k: len(v) for k, v in self.samples.items()}
        return {k: (np.array([m.position for m in v[:n]]), [tuple(m.name) for m in v[:n]],
                    np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
                              for m in v[:n]]))
                for k, v in self.samples.items()}

    def settled(self, n=10):
        """Tell whether the last ``n`` state samples are all within NOISE of zero."""
        last = self.samples['state'][-n:]
        return len(last) == n and all(np.max(np.abs(m.position)) < NOISE for m in last)

    def call(self, future, timeout=10.0):
        assert wait_for(future.done, timeout, spin=self.spin), 'no answer'
        return future.result()

    def inject(self, axis, kind, magnitude):
        req = InjectDisturbance.Request(axis=axis, kind=kind, magnitude=magnitude)
        return self.call(self.client.call_async(req))

    def set_param(self, name, value):
        return self.call(self.params.set_parameters([Parameter(name, value=value)])).results[0]


def sign_changes(x):
    """Zero crossings of each column, ignoring values within NOISE of zero."""
    out = []
    for col in x.T:
        s = np.sign(col[np.abs(col) > NOISE])
        out.append(int(np.sum(s[1:] != s[:-1])))
    return out


@pytest.fixture(scope='module')
def probe():
    rclpy.init()
    try:
        with node_process('hubo_vibration.node') as proc:
            p = Probe()
            try:
                ready = wait_for(lambda: p.client.service_is_ready() and len(
                    p.samples['state']) > 5 and p.params.services_are_ready()
                    and p.pub.get_subscription_count() > 0, 20.0, spin=p.spin)
                assert ready, 'node did not come up'
                yield p
            finally:
                p.node.destroy_node()
        assert 'Traceback' not in proc.output, proc.output
        assert 'loop stats' in proc.output
    finally:
        rclpy.try_shutdown()


def test_control_on_disturbance_decays_without_oscillation(probe):
    assert probe.inject('', 'angle', 0.05).success
    rec = probe.record(1.5)
    closed, names, stamps = rec['state']
    opened, _, _ = rec['open_loop']
    assert names[0] == ('l_hip_roll', 'l_hip_pitch')
    assert np.allclose(np.diff(stamps), 1.0 / RATE, atol=1e-6)   # 100 Hz default publish rate
    assert np.max(np.abs(closed)) == pytest.approx(0.05, rel=0.3)
    assert sign_changes(closed) == [0, 0]
    tail = np.abs(closed[len(closed) // 2:])    # decayed after 0.75 s (t_s = 0.195 s)
    assert np.all(tail < 0.001)
    env = np.maximum.accumulate(np.abs(closed)[::-1], axis=0)[::-1]
    assert np.all(np.diff(env, axis=0) <= 0.0)  # monotone envelope (true of any envelope)
    peak = np.argmax(np.abs(closed), axis=0)
    for j in range(2):
        assert np.all(np.diff(np.abs(closed[peak[j]:, j])) <= 1e-12)   # decays monotonically
    assert min(sign_changes(opened)) >= 6       # open loop: ~3 Hz for 1.5 s
    assert np.max(np.abs(opened[-30:])) > 0.03


def test_bad_requests_and_parameters_are_rejected(probe):
    for axis, kind in (('yaw', 'angle'), ('roll', 'push')):
        res = probe.inject(axis, kind, 0.01)
        assert not res.success and res.message
    res = probe.set_param('closed_loop_frequency', 10.0)
    assert not res.successful and 'too low' in res.reason
    res = probe.set_param('derivative_filter_tau', 0.5)
    assert not res.successful and 'too slow' in res.reason
    res = probe.set_param('swing_leg', 'both')
    assert not res.successful
    probe.pub.publish(JointState(name=['l_hip_roll'], position=[0.1, 0.2]))   # bad: skipped
    probe.pub.publish(serialize_message(JointState(name=['l_hip_roll']))[:14])  # truncated too
    assert probe.set_param('closed_loop_frequency', 40.0).successful
    assert probe.set_param('closed_loop_frequency', 30.0).successful


def test_control_off_keeps_oscillating(probe):
    assert probe.set_param('control_enabled', False).successful
    try:
        assert probe.inject('roll', 'angle', 0.05).success
        rec = probe.record(1.5)
        closed, _, _ = rec['state']
        assert sign_changes(closed)[0] >= 6
        assert np.max(np.abs(closed[-30:, 0])) > 0.03
    finally:
        assert probe.set_param('control_enabled', True).successful
    assert wait_for(probe.settled, 10.0, spin=probe.spin), 'did not decay again'


def test_reference_and_swing_leg_follow_joint_states(probe):
    names = list(load_model().joint_names)
    q = np.zeros(12)
    i_roll, i_pitch = names.index('r_hip_roll'), names.index('r_hip_pitch')
    for k in range(60):                          # the right hip moves for 0.6 s, then holds
        q[i_roll], q[i_pitch] = 0.002 * min(k, 50), -0.003 * min(k, 50)
        probe.pub.publish(JointState(name=names, position=q.tolist()))
        wait_for(lambda: False, 0.01, spin=probe.spin)
    rec = probe.record(1.0)
    closed, got, _ = rec['state']
    assert got[-1] == ('r_hip_roll', 'r_hip_pitch')
    np.testing.assert_allclose(closed[-1], [0.1, -0.15], atol=1e-6)   # zero static error
    opened, _, _ = rec['open_loop']
    assert abs(np.mean(opened[:, 0]) - 0.1 * 469.4 / 496.4) < 0.02    # DC gain 0.9456
    assert probe.set_param('swing_leg', 'left').successful        # fixed: the left leg at rest
    try:
        closed, got, _ = probe.record(0.5)['state']
        assert got[-1] == ('l_hip_roll', 'l_hip_pitch')
        np.testing.assert_allclose(closed[-1], [0.0, 0.0], atol=1e-12)
    finally:
        assert probe.set_param('swing_leg', 'auto').successful


def test_hubo_cli_disturb_subcommand(probe):
    """``hubo disturb`` (registered through the hubo.cli entry point) reaches the node."""
    import subprocess
    import sys

    from hubo_common.testing import child_env
    cmd = [sys.executable, '-c', 'import sys; from hubo_kinematics.cli import main; '
           'sys.exit(main(sys.argv[1:]))']
    ok = subprocess.run(cmd + ['disturb', '0.01', '--axis', 'roll'],
                        env=child_env('hubo_vibration.node'), capture_output=True, text=True,
                        timeout=60)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert 'success: true' in ok.stdout
    bad = subprocess.run(cmd + ['disturb', '0.01', '--axis', 'yaw'],
                         env=child_env('hubo_vibration.node'), capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert 'success: false' in bad.stdout
