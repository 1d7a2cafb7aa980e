"""
System test: hostile requests to every service of the suite (property-based, hypothesis).

The kinematics, trajectory and vibration nodes run as real processes (private DDS domain 26,
discovery on this machine). Hypothesis generates requests for ``/hubo/compute_fk``,
``/hubo/solve_ik``, ``/hubo/play_motion`` and ``/hubo/vibration/inject_disturbance``, valid and
hostile: NaN, inf, huge and subnormal numbers, empty and over-long arrays, unknown legs, frames,
methods, motions, axes and kinds, negative timeouts and speeds, very long strings. Checked for
every request: it is answered within ``CALL_TIMEOUT_S``; a refusal (success false) carries a
non-empty message; every node process is still alive. Afterwards valid requests still succeed
and every node exits with code 0 on SIGTERM. The number of requests tried is printed.

Reproducible: ``derandomize=True`` (examples derived from the test, no database); no shrinking
(a dead node would make every shrink step fail for the same reason), so a failure shows the
first failing request as generated.
"""

import collections
import contextlib
import math
import os
import signal
import time

from hubo_description import registry
from hypothesis import given, HealthCheck, Phase, settings, strategies as st
import pytest
from suite_run import drain, stop

DOMAIN = 26
CALL_TIMEOUT_S = 20.0      # [s] bound on the answer of any one request (IK budget is 0.5 s)
STARTUP_TIMEOUT_S = 30.0   # [s] for the services to be discovered
STOP_TIMEOUT_S = 10.0      # [s] for a node to exit after SIGTERM
_SCALE = float(os.environ.get('HUBO_BAD_INPUT_SCALE', '1'))   # < 1 for a quick local try
EXAMPLES = {k: max(1, int(n * _SCALE)) for k, n in
            {'fk': 400, 'ik': 600, 'play': 300, 'inject': 400}.items()}
NODES = ('hubo_kinematics.node', 'hubo_trajectory.node', 'hubo_vibration.node')
LONG = 'x' * 65_536        # a very long string (64 KiB)

HYPOTHESIS = {'deadline': None, 'derandomize': True, 'database': None, 'print_blob': False,
              'phases': (Phase.explicit, Phase.generate),
              'suppress_health_check': (HealthCheck.too_slow, HealthCheck.data_too_large)}

# ---------------------------------------------------------------------------- strategies
HOSTILE_FLOATS = (math.nan, math.inf, -math.inf, 1e300, -1e300, 5e-324, -5e-324, -0.0,
                  1.7976931348623157e308, -1.7976931348623157e308)
hostile_float = st.one_of(st.sampled_from(HOSTILE_FLOATS),
                          st.floats(allow_nan=True, allow_infinity=True))
any_float = st.one_of(hostile_float, st.floats(-10.0, 10.0))
MISSES = ('', ' ', 'LEFT', 'Left', 'left ', 'middle', 'base', 'world', 'map', 'dh_base ',
          '/base_link', 'none', 'robust ', 'Paper', 'STAND', 'jump', 'yaw', 'Roll', 'force', '*',
          '\u00e9\u4e2d\u6587', 'a' * 1000, LONG)


def _misses(valid):
    """Unknown names: near misses, unicode, very long strings, random text."""
    return st.one_of(st.sampled_from(MISSES), st.text(max_size=40)).filter(
        lambda v: v not in valid)


def _hostile_arrays(length):
    """Hostile values at the right length, wrong lengths, empty, very long, one NaN."""
    return st.one_of(
        st.lists(hostile_float, min_size=length, max_size=length),
        st.lists(any_float, max_size=2 * length + 3).filter(lambda v: len(v) != length),
        st.just([]), st.just([0.0] * 100_000),
        st.lists(st.floats(-0.5, 0.5), min_size=length - 1, max_size=length - 1).map(
            lambda q: q + [math.nan]))


def _mix(valid, bad):
    """
    Draw requests as field dicts: all valid, exactly one field hostile, or any of both.

    ``valid`` and ``bad`` map each field to a strategy. The all-valid branch is listed twice,
    so about a quarter of the requests are valid.
    """
    branches = [st.fixed_dictionaries(valid)] * 2
    branches += [st.fixed_dictionaries({**valid, name: strategy}) for name, strategy in
                 bad.items()]
    branches.append(st.fixed_dictionaries({k: st.one_of(valid[k], bad[k]) for k in valid}))
    return st.one_of(*branches)


LEGS, FRAMES, METHODS = registry.LEGS, ('', 'base_link', 'dh_base'), ('', 'paper')
MOTIONS, AXES, KINDS = registry.MOTIONS, ('', 'roll', 'pitch'), \
    ('angle', 'impulse')
# Joint angles [rad] inside both legs' limits (the knee's lower limit is 0).
joint_vector = st.tuples(*(st.floats(lo, hi) for lo, hi in (
    (-0.3, 0.3), (-0.3, 0.3), (-0.5, 0.5), (0.1, 1.5), (-0.5, 0.5), (-0.3, 0.3)))).map(list)
# Foot-tip target [m] near the stand pose, base_link: x forward, y left (feet at y = +-0.125).
near_foot = st.tuples(st.floats(-0.15, 0.15), st.floats(-0.06, 0.06), st.floats(-1.2, -1.0))
point = st.one_of(near_foot, st.tuples(any_float, any_float, any_float))
ik_timeouts = st.one_of(st.sampled_from([-1.0, -1e300, 1e300, 5e-324, -5e-324, math.nan,
                                         math.inf, -math.inf]),
                        st.floats(-1.0, 0.0, exclude_max=True), hostile_float)
bad_speeds = st.one_of(
    st.sampled_from([0.0, -0.0, -1.0, -1e300, 1e300, 5e-324, 1e-9, 1e-30, math.nan,
                     math.inf, -math.inf]),
    # Speeds in (1e-8, 0.2) are left to test_tiny_speed_answered_quickly (they stall the node).
    st.floats(-10.0, 0.0), hostile_float.filter(lambda v: not 1e-8 < v < 0.2))

FK_REQUESTS = _mix(
    {'leg': st.sampled_from(LEGS), 'joint_positions': joint_vector,
     'frame_id': st.sampled_from(FRAMES)},
    {'leg': _misses(LEGS), 'joint_positions': _hostile_arrays(6), 'frame_id': _misses(FRAMES)})
IK_REQUESTS = _mix(
    {'leg': st.sampled_from(LEGS), 'frame_id': st.sampled_from(FRAMES), 'point': near_foot,
     'seed': st.one_of(st.just([]), joint_vector), 'method': st.sampled_from(METHODS),
     'timeout': st.sampled_from([0.0, 0.05, 0.2])},
    {'leg': _misses(LEGS), 'frame_id': _misses(FRAMES), 'point': point,
     'seed': _hostile_arrays(6), 'method': _misses(METHODS), 'timeout': ik_timeouts})
PLAY_REQUESTS = _mix(
    {'motion': st.sampled_from(MOTIONS), 'loop': st.booleans(), 'speed': st.floats(0.5, 3.0)},
    {'motion': _misses(MOTIONS), 'loop': st.booleans(), 'speed': bad_speeds})
INJECT_REQUESTS = _mix(
    {'axis': st.sampled_from(AXES), 'kind': st.sampled_from(KINDS),
     'magnitude': st.floats(-0.5, 0.5)},
    {'axis': _misses(AXES), 'kind': _misses(KINDS),
     'magnitude': st.one_of(hostile_float, st.floats(-100.0, 100.0))})


# ---------------------------------------------------------------------------- fixtures
class Suite:
    """The node processes, one rclpy context in this process, and the clients."""

    def __init__(self, procs, context, node, executor, clients):
        self.procs, self.context, self.node, self.executor = procs, context, node, executor
        self.clients = clients
        self.counts = collections.Counter()     # (service, 'ok' | 'refused') -> requests
        self.slowest = collections.defaultdict(float)  # service -> slowest answer [s]

    def call(self, name, request, timeout=CALL_TIMEOUT_S):
        """Send ``request`` to service ``name``; return (response, seconds); assert the rest."""
        start = time.monotonic()
        future = self.clients[name].call_async(request)
        deadline = start + timeout
        while not future.done() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        elapsed = time.monotonic() - start
        self.assert_alive()
        assert future.done(), f'{name}: no answer within {timeout} s to {_short(request)}'
        response = future.result()
        self.counts[(name, 'ok' if response.success else 'refused')] += 1
        self.slowest[name] = max(self.slowest[name], elapsed)
        if not response.success:
            assert response.message.strip(), f'{name}: refusal without a message: ' \
                                             f'{_short(request)}'
        return response, elapsed

    def assert_alive(self):
        for module, proc in self.procs.items():
            assert proc.poll() is None, f'{module} died (exit {proc.returncode}): ' + ''.join(
                getattr(proc, 'lines', [])[-20:])

    def total(self):
        return sum(self.counts.values())


def start(stack, module, **kwargs):
    """node_process(module) in ``stack``, its output drained, stopped by :func:`stop` first."""
    from hubo_common.testing import node_process
    proc = drain(stack.enter_context(node_process(module, stop_timeout=STOP_TIMEOUT_S,
                                                  **kwargs)))
    stack.callback(stop, proc, STOP_TIMEOUT_S)
    return proc


def _short(request, limit=300):
    text = repr(request)
    return text if len(text) <= limit else text[:limit] + '...'


@pytest.fixture(scope='module')
def suite():
    """Start the nodes on domain 26, wait for their services; stop everything afterwards."""
    from hubo_common.testing import private_ros_domain
    from hubo_interfaces.srv import ComputeFK, InjectDisturbance, PlayMotion, SolveIK
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    with contextlib.ExitStack() as stack:
        domain_id = stack.enter_context(private_ros_domain(DOMAIN))
        procs = {m: start(stack, m)
                 for m in NODES}
        rclpy.init(context=context, domain_id=domain_id)
        try:
            node = rclpy.create_node('bad_input_client', context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            clients = {name: node.create_client(srv, name) for name, srv in (
                (registry.COMPUTE_FK, ComputeFK), (registry.SOLVE_IK, SolveIK),
                (registry.PLAY_MOTION, PlayMotion),
                (registry.INJECT_DISTURBANCE, InjectDisturbance))}
            for name, client in clients.items():
                assert client.wait_for_service(timeout_sec=STARTUP_TIMEOUT_S), \
                    f'{name} not found: ' + '; '.join(
                        f'{m} alive={p.poll() is None}' for m, p in procs.items())
            yield Suite(procs, context, node, executor, clients)
        finally:
            rclpy.try_shutdown(context=context)


# ---------------------------------------------------------------------------- valid requests
def _valid_fk():
    from hubo_interfaces.srv import ComputeFK
    return ComputeFK.Request(leg='left', joint_positions=[0.0, 0.0, -0.3, 0.6, -0.3, 0.0],
                             frame_id='base_link')


def _valid_ik():
    from hubo_interfaces.srv import SolveIK
    request = SolveIK.Request(leg='right')
    request.target.header.frame_id = 'base_link'
    request.target.point.x, request.target.point.y, request.target.point.z = 0.05, -0.125, -1.2
    return request


def _check_valid(suite):
    """Check that valid requests of every service succeed, with the right answers."""
    from hubo_interfaces.srv import InjectDisturbance, PlayMotion
    fk, _ = suite.call(registry.COMPUTE_FK, _valid_fk())
    assert fk.success, fk.message
    assert len(fk.jacobian) == 18 and all(math.isfinite(v) for v in fk.jacobian)
    ik, _ = suite.call(registry.SOLVE_IK, _valid_ik())
    assert ik.success, ik.message
    assert ik.position_error < 1e-5 and len(ik.joint_positions) == 6
    back = _valid_fk()
    back.leg, back.joint_positions = 'right', list(ik.joint_positions)
    fk2, _ = suite.call(registry.COMPUTE_FK, back)
    p = fk2.foot_pose.pose.position
    assert math.dist((p.x, p.y, p.z), (0.05, -0.125, -1.2)) < 1e-5
    play, _ = suite.call(registry.PLAY_MOTION, PlayMotion.Request(motion='stand', speed=1.0))
    assert play.success and play.duration > 0.0, play.message
    inject, _ = suite.call(registry.INJECT_DISTURBANCE,
                           InjectDisturbance.Request(axis='roll', kind='angle', magnitude=0.01))
    assert inject.success, inject.message


# ---------------------------------------------------------------------------- tests
def test_valid_requests_succeed_before(suite):
    _check_valid(suite)


def _finite(values):
    return all(math.isfinite(v) for v in values)


def _base_link(leg, frame, xyz):
    """Target near the ``leg`` foot, given in ``frame`` (dh_base: p = RotZ(-90 deg) p_base)."""
    x, y, z = xyz
    y += 0.125 if leg == 'left' else -0.125
    return (y, -x, z) if frame == 'dh_base' else (x, y, z)


@settings(max_examples=EXAMPLES['fk'], **HYPOTHESIS)
@given(fields=FK_REQUESTS)
def test_compute_fk_answers_everything(suite, fields):
    from hubo_interfaces.srv import ComputeFK
    response, _ = suite.call(registry.COMPUTE_FK, ComputeFK.Request(**fields))
    q = fields['joint_positions']
    valid = fields['leg'] in LEGS and fields['frame_id'] in FRAMES and len(q) == 6 and \
        _finite(q)
    assert response.success == valid, (response.message, _short(fields))
    if response.success:
        assert len(response.jacobian) == 18 and _finite(response.jacobian)


@settings(max_examples=EXAMPLES['ik'], **HYPOTHESIS)
@given(fields=IK_REQUESTS)
def test_solve_ik_answers_everything(suite, fields):
    from hubo_interfaces.srv import SolveIK
    f = dict(fields)
    point, frame = f.pop('point'), f.pop('frame_id')
    request = SolveIK.Request(**f)
    request.target.header.frame_id = frame
    p = request.target.point
    p.x, p.y, p.z = _base_link(f['leg'], frame, point) if _finite(point) else point
    response, _ = suite.call(registry.SOLVE_IK, request)
    seed, timeout = f['seed'], f['timeout']
    valid = f['leg'] in LEGS and frame in FRAMES and f['method'] in METHODS and \
        _finite(point) and len(seed) in (0, 6) and _finite(seed) and \
        math.isfinite(timeout) and timeout >= 0.0
    if not valid:
        assert not response.success, (response.message, _short(request))
    if response.success:
        assert len(response.joint_positions) == 6 and _finite(response.joint_positions)
        if f['method'] == '':
            assert response.position_error <= 1e-6, response.message


@settings(max_examples=EXAMPLES['play'], **HYPOTHESIS)
@given(fields=PLAY_REQUESTS)
def test_play_motion_answers_everything(suite, fields):
    from hubo_interfaces.srv import PlayMotion
    response, _ = suite.call(registry.PLAY_MOTION, PlayMotion.Request(**fields))
    speed = fields['speed']
    if fields['motion'] not in MOTIONS or not math.isfinite(speed) or speed <= 0.0:
        assert not response.success, (response.message, _short(fields))
    if response.success:
        assert math.isfinite(response.duration) and response.duration > 0.0, response.message


@settings(max_examples=EXAMPLES['inject'], **HYPOTHESIS)
@given(fields=INJECT_REQUESTS)
def test_inject_disturbance_answers_everything(suite, fields):
    from hubo_interfaces.srv import InjectDisturbance
    response, _ = suite.call(registry.INJECT_DISTURBANCE,
                             InjectDisturbance.Request(**fields))
    limit = {'angle': 0.5, 'impulse': 20.0}.get(fields['kind'])
    magnitude = fields['magnitude']
    valid = fields['axis'] in AXES and limit is not None and math.isfinite(magnitude) and \
        abs(magnitude) <= limit
    assert response.success == valid, (response.message, _short(fields))


REFUSED_PLAYS = (('stand', 1e-9), ('stand', 1e-30), ('walk', 5e-324), ('dance', 1.0),
                 ('swing', -1.0), ('kick', math.nan))


@contextlib.contextmanager
def _joint_states(suite):
    """Yield the list that a /joint_states subscription fills: (stamp [s], max |velocity|)."""
    from hubo_common.ros import STREAM_QOS
    from sensor_msgs.msg import JointState
    samples = []
    sub = suite.node.create_subscription(
        JointState, registry.JOINT_STATES, lambda msg: samples.append((
            msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
            max(abs(v) for v in msg.velocity))), STREAM_QOS)
    try:
        yield samples
    finally:
        suite.node.destroy_subscription(sub)


def _spin(suite):
    suite.executor.spin_once(timeout_sec=0.05)


def _watch(suite, samples, seconds):
    """
    Return the largest /joint_states velocity [rad/s] over the next ``seconds`` of samples.

    The window is in sample time (stamps from now on, on the node's clock: system time), on a
    subscription (``samples`` of :func:`_joint_states`) that has received samples already, so
    it is the whole window whatever the delivery delay.
    """
    from hubo_common.testing import wait_for
    samples.clear()
    t0 = time.time()
    assert wait_for(lambda: samples and samples[-1][0] >= t0 + seconds, 30.0,
                    spin=lambda: _spin(suite)), f'no /joint_states stamped {seconds} s from now'
    return max([v for t, v in samples if t0 <= t <= t0 + seconds], default=0.0)


def test_refused_play_motion_changes_nothing(suite):
    """A looping swing keeps moving after refused requests (tiny speeds among them)."""
    from hubo_common.testing import wait_for
    from hubo_interfaces.srv import PlayMotion
    with _joint_states(suite) as samples:
        response, _ = suite.call(registry.PLAY_MOTION,
                                 PlayMotion.Request(motion='swing', loop=True, speed=1.0))
        assert response.success, response.message
        # Samples come in: the subscription has matched the node's publisher.
        assert wait_for(lambda: samples, STARTUP_TIMEOUT_S, spin=lambda: _spin(suite))
        assert _watch(suite, samples, 1.2) > 0.05    # swinging (1.5 s strokes, 0.5 s hold)
        frozen = []
        for motion, speed in REFUSED_PLAYS:
            response, _ = suite.call(registry.PLAY_MOTION,
                                     PlayMotion.Request(motion=motion, speed=speed))
            assert not response.success, (motion, speed, response.message)
            # A 1.2 s window of the looping swing always moves.
            speed_seen = _watch(suite, samples, 1.2)
            if speed_seen <= 0.05:
                frozen.append((motion, speed, response.message[:80], speed_seen))
    assert not frozen, frozen


def test_valid_requests_still_succeed_afterwards(suite, capsys, record_property):
    _check_valid(suite)
    suite.assert_alive()
    counts = {f'{name} {kind}': n for (name, kind), n in sorted(suite.counts.items())}
    slowest = {name: round(s, 3) for name, s in sorted(suite.slowest.items())}
    record_property('requests_tried', suite.total())
    lines = [f'bad input: {suite.total()} requests tried, every one answered',
             f'bad input: per service and outcome {counts}',
             f'bad input: slowest answer per service [s] {slowest}']
    with capsys.disabled():
        print('\n' + '\n'.join(lines))


def test_nodes_exit_cleanly_on_sigterm(suite):
    suite.assert_alive()
    for proc in suite.procs.values():
        proc.send_signal(signal.SIGTERM)
    codes = {module: stop(proc, STOP_TIMEOUT_S) for module, proc in suite.procs.items()}
    assert codes == dict.fromkeys(NODES, 0), codes


def test_tiny_speed_answered_quickly(suite):
    """Run last, on a fresh trajectory node (a stall would spoil other tests): swing, then 1e-4."""
    from hubo_common.testing import wait_for
    from hubo_interfaces.srv import PlayMotion
    old = suite.procs.get('hubo_trajectory.node')
    if old is not None and old.poll() is None:            # this test run alone: one server
        stop(old, STOP_TIMEOUT_S)
    with contextlib.ExitStack() as stack:
        proc = start(stack, 'hubo_trajectory.node')
        suite.procs = {'hubo_trajectory.node': proc}
        samples = stack.enter_context(_joint_states(suite))
        assert suite.clients[registry.PLAY_MOTION].wait_for_service(timeout_sec=STARTUP_TIMEOUT_S)
        response, _ = suite.call(registry.PLAY_MOTION,
                                 PlayMotion.Request(motion='swing', loop=True, speed=1.0))
        assert response.success, response.message
        # Moving (the blend is not trivial): a sample of the swing with some speed came.
        assert wait_for(lambda: samples and samples[-1][1] > 0.05, STARTUP_TIMEOUT_S,
                        spin=lambda: _spin(suite)), samples[-5:]
        response, elapsed = suite.call(registry.PLAY_MOTION,
                                       PlayMotion.Request(motion='stand', speed=1e-4),
                                       timeout=CALL_TIMEOUT_S)
        assert elapsed < 2.0, (elapsed, response.message)
