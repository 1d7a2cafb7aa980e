"""
System test: malformed parameter updates are rejected with a reason and change nothing.

The four nodes (kinematics, trajectory, dynamics, vibration) run as real processes on the
private DDS domain 27. For each node this test calls ``/<node>/set_parameters``
(rcl_interfaces/srv/SetParameters) with wrong types (string, bool, integer for double, double
for integer, arrays for scalars and back, NOT_SET) and out-of-range values (below and above the
range, NaN, inf, wrong array lengths, unknown choices, read-only and undeclared parameters).
Every one must answer ``successful=False`` with a non-empty reason, and ``get_parameters``
afterwards must show the value unchanged. A valid update succeeds and is read back, then the
original value is restored; an atomic update mixing a valid and a bad value changes nothing.
"""

import contextlib
import math
import time

import pytest
from suite_run import drain, stop

DOMAIN = 27
CALL_TIMEOUT_S = 10.0
STARTUP_TIMEOUT_S = 30.0
STOP_TIMEOUT_S = 10.0
NAN, INF = math.nan, math.inf

# ParameterType values (rcl_interfaces/msg/ParameterType).
NOT_SET, BOOL, INTEGER, DOUBLE, STRING = 0, 1, 2, 3, 4
BYTE_ARRAY, BOOL_ARRAY, INTEGER_ARRAY, DOUBLE_ARRAY, STRING_ARRAY = 5, 6, 7, 8, 9
_FIELD = {BOOL: 'bool_value', INTEGER: 'integer_value', DOUBLE: 'double_value',
          STRING: 'string_value', BYTE_ARRAY: 'byte_array_value',
          BOOL_ARRAY: 'bool_array_value', INTEGER_ARRAY: 'integer_array_value',
          DOUBLE_ARRAY: 'double_array_value', STRING_ARRAY: 'string_array_value'}


def value(kind, data=None):
    """Build an rcl_interfaces ParameterValue of type ``kind`` holding ``data``."""
    from rcl_interfaces.msg import ParameterValue
    out = ParameterValue(type=kind)
    if kind != NOT_SET:
        setattr(out, _FIELD[kind], data)
    return out


def D(x):  # noqa: N802 - short builders keep the tables readable
    return value(DOUBLE, float(x))


def I(x):  # noqa: E743, N802
    return value(INTEGER, int(x))


def S(x):  # noqa: N802
    return value(STRING, x)


def B(x):  # noqa: N802
    return value(BOOL, bool(x))


def DA(xs):  # noqa: N802
    return value(DOUBLE_ARRAY, [float(x) for x in xs])


def python_value(pv):
    """Plain Python value of a ParameterValue (lists for arrays), for comparisons."""
    if pv.type == NOT_SET:
        return None
    data = getattr(pv, _FIELD[pv.type])
    return list(data) if pv.type >= BYTE_ARRAY else data


LONG = 'y' * 10_000
WRONG_TYPES_DOUBLE = [S('1.0'), B(True), I(1), DA([1.0]), value(NOT_SET), S(LONG)]
WRONG_TYPES_INTEGER = [D(10.0), S('10'), B(False), value(INTEGER_ARRAY, [10]), value(NOT_SET)]
WRONG_TYPES_STRING = [I(1), D(1.0), B(True), value(STRING_ARRAY, ['auto']), value(NOT_SET)]
WRONG_TYPES_ARRAY = [D(1.0), S('1, 2, 3'), value(INTEGER_ARRAY, [1, 2, 3, 4, 5, 6]),
                     value(NOT_SET)]

# node -> {parameter: (bad values, a valid new value)}
CASES = {
    'hubo_kinematics': {
        'ik_tolerance': (WRONG_TYPES_DOUBLE + [D(0.0), D(-1e-6), D(1.0), D(NAN), D(INF),
                                               D(-INF), D(1e300)], D(2e-6)),
        'ik_timeout': ([D(0.0), D(-1.0), D(61.0), D(NAN), D(INF), S('fast')], D(0.25)),
        'ik_max_iterations': (WRONG_TYPES_INTEGER + [I(0), I(-5), I(10 ** 8), I(2 ** 62)],
                              I(3000)),
        'paper_steps': ([I(0), I(-1), I(100_001), D(1000.0)], I(500)),
        'path_duration': ([D(0.0), D(-1.0), D(3601.0), D(NAN)], D(2.0)),
        'rng_seed': ([I(-1), I(2 ** 31), D(1.0)], I(7)),
    },
    'hubo_trajectory': {
        'rate': (WRONG_TYPES_DOUBLE + [D(0.0), D(-200.0), D(2001.0), D(NAN), D(INF)], None),
        'blend_duration': ([D(0.0), D(-1.0), D(61.0), D(NAN), S('1')], D(0.5)),
        'plan_dt': ([D(0.0), D(1e-5), D(1.0), D(INF)], D(0.01)),
        'interpolation': (WRONG_TYPES_STRING + [S('linear'), S('CUBIC '), S(''), S(LONG)],
                          S('quintic')),
        'initial_motion': ([S('dance'), S('STAND'), I(0)], S('walk')),
        'swing.target_left': (WRONG_TYPES_ARRAY + [DA([0.1] * 5), DA([0.1] * 7), DA([]),
                                                   DA([0.1] * 5 + [NAN]),
                                                   DA([0.1] * 5 + [INF])],
                              DA([0.0, 0.1, -0.3, 0.6, -0.3, 0.0])),
        'kick.leg': ([S('middle'), S('both'), B(True)], None),
        'kick.samples': (WRONG_TYPES_INTEGER + [I(1), I(4), I(5001), I(-41)], I(81)),
        'walk.step_length': ([D(-0.1), D(1.5), D(NAN)], D(0.1)),
    },
    'hubo_dynamics': {
        'gravity': (WRONG_TYPES_DOUBLE + [D(-1.0), D(101.0), D(NAN), D(INF)], D(9.81)),
        'link_masses_left': (WRONG_TYPES_ARRAY + [DA([1.0] * 5), DA([1.0] * 7), DA([]),
                                                  DA([-1.0] + [1.0] * 5),
                                                  DA([NAN] + [1.0] * 5),
                                                  DA([INF] + [1.0] * 5)],
                             DA([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])),
        'acceleration_source': (WRONG_TYPES_STRING + [S('magic'), S(''), S('AUTO'), S(LONG)],
                                S('finite_difference')),
        'filter_time_constant': ([D(-0.01), D(10.5), D(NAN), S('0.01')], D(0.02)),
        'plan_position_tolerance': ([D(0.0), D(-1.0), D(2.0)], D(1e-4)),
    },
    'hubo_vibration': {
        'rate': ([D(500.0), D(1000.0), D(0.0), S('fast')], None),       # read-only
        'publish_rate': ([D(50.0)], None),                                 # read-only
        'closed_loop_frequency': (WRONG_TYPES_DOUBLE + [D(-1.0), D(1001.0), D(NAN), D(INF),
                                                        D(0.5)],             # below w_n
                                  D(40.0)),
        'derivative_filter_tau': ([D(-0.001), D(1.5), D(0.5), D(NAN)], D(0.003)),
        'feedforward': (WRONG_TYPES_STRING + [S('bogus'), S(''), S(LONG)], S('unity')),
        'swing_leg': ([S('middle'), S(''), B(True), I(0)], S('left')),
        'control_enabled': ([S('yes'), I(1), D(1.0), value(NOT_SET)], B(False)),
    },
}
UNDECLARED = 'no_such_parameter'


class Nodes:
    """The four node processes and parameter clients of one rclpy context."""

    def __init__(self, procs, executor, node):
        from rcl_interfaces.srv import GetParameters, SetParameters, SetParametersAtomically
        self.procs, self.executor, self.node = procs, executor, node
        self.clients = {}
        for name in CASES:
            self.clients[name] = {
                'set': node.create_client(SetParameters, f'/{name}/set_parameters'),
                'atomic': node.create_client(SetParametersAtomically,
                                             f'/{name}/set_parameters_atomically'),
                'get': node.create_client(GetParameters, f'/{name}/get_parameters')}
        self.calls = 0

    def wait(self):
        for name, clients in self.clients.items():
            for kind, client in clients.items():
                assert client.wait_for_service(timeout_sec=STARTUP_TIMEOUT_S), \
                    f'/{name} {kind} parameter service not found'

    def _call(self, client, request):
        future = client.call_async(request)
        deadline = time.monotonic() + CALL_TIMEOUT_S
        while not future.done() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        assert future.done(), f'no answer within {CALL_TIMEOUT_S} s from {client.srv_name}'
        self.calls += 1
        return future.result()

    def set_one(self, node_name, name, pv, atomic=False):
        """Return the SetParametersResult of setting ``name`` to ParameterValue ``pv``."""
        return self.set_many(node_name, [(name, pv)], atomic)[0]

    def set_many(self, node_name, pairs, atomic=False):
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import SetParameters, SetParametersAtomically
        srv = SetParametersAtomically if atomic else SetParameters
        request = srv.Request(parameters=[Parameter(name=n, value=v) for n, v in pairs])
        response = self._call(self.clients[node_name]['atomic' if atomic else 'set'], request)
        return [response.result] if atomic else list(response.results)

    def get(self, node_name, names):
        from rcl_interfaces.srv import GetParameters
        response = self._call(self.clients[node_name]['get'], GetParameters.Request(names=names))
        return [python_value(v) for v in response.values]

    def assert_alive(self):
        for module, proc in self.procs.items():
            assert proc.poll() is None, f'{module} died (exit {proc.returncode}): ' + ''.join(
                proc.lines[-20:])


@pytest.fixture(scope='module')
def nodes():
    """Start the four nodes on domain 27 (trajectory idle), with parameter clients ready."""
    from hubo_common.testing import node_process, private_ros_domain
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    modules = {'hubo_kinematics': [], 'hubo_trajectory': ['-p', 'initial_motion:=""'],
               'hubo_dynamics': [], 'hubo_vibration': []}
    with contextlib.ExitStack() as stack:
        domain_id = stack.enter_context(private_ros_domain(DOMAIN))
        procs = {}
        for name, ros_args in modules.items():
            procs[name] = drain(stack.enter_context(node_process(
                f'{name}.node', ros_args=ros_args, stop_timeout=STOP_TIMEOUT_S)))
            stack.callback(stop, procs[name], STOP_TIMEOUT_S)
        rclpy.init(context=context, domain_id=domain_id)
        try:
            node = rclpy.create_node('parameter_client', context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            suite = Nodes(procs, executor, node)
            suite.wait()
            yield suite
        finally:
            rclpy.try_shutdown(context=context)


def _same(a, b):
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize('node_name', list(CASES))
def test_malformed_updates_rejected_with_reason_and_change_nothing(nodes, node_name):
    cases = CASES[node_name]
    names = list(cases)
    before = dict(zip(names, nodes.get(node_name, names)))
    assert all(v is not None for v in before.values()), before
    accepted = []
    for name, (bad_values, _) in cases.items():
        for pv in bad_values:
            result = nodes.set_one(node_name, name, pv)
            shown = python_value(pv)
            shown = shown[:40] + '...' if isinstance(shown, str) and len(shown) > 40 else shown
            if result.successful or not result.reason.strip():
                accepted.append((name, pv.type, shown, result.successful, result.reason))
            after = nodes.get(node_name, [name])[0]
            assert _same(after, before[name]), (name, shown, 'changed to', after)
    nodes.assert_alive()
    assert not accepted, f'{node_name}: accepted, or rejected without a reason: {accepted}'


@pytest.mark.parametrize('node_name', list(CASES))
def test_undeclared_parameter_rejected(nodes, node_name):
    result = nodes.set_one(node_name, UNDECLARED, D(1.0))
    assert not result.successful and result.reason.strip(), result
    assert nodes.get(node_name, [UNDECLARED]) in ([], [None])


@pytest.mark.parametrize('node_name', list(CASES))
def test_valid_update_succeeds_and_can_be_restored(nodes, node_name):
    for name, (_, good) in CASES[node_name].items():
        if good is None:
            continue
        old = nodes.get(node_name, [name])[0]
        result = nodes.set_one(node_name, name, good)
        assert result.successful, (name, python_value(good), result.reason)
        assert _same(nodes.get(node_name, [name])[0], python_value(good)), name
        restore = value({bool: BOOL, int: INTEGER, float: DOUBLE, str: STRING}.get(
            type(old), DOUBLE_ARRAY), old)
        assert nodes.set_one(node_name, name, restore).successful, name
        assert _same(nodes.get(node_name, [name])[0], old), name
    nodes.assert_alive()


@pytest.mark.parametrize('node_name', list(CASES))
def test_atomic_update_with_one_bad_value_changes_nothing(nodes, node_name):
    cases = CASES[node_name]
    good_name = next(n for n, (_, good) in cases.items() if good is not None)
    bad_name = next(n for n in cases if n != good_name)
    before = nodes.get(node_name, [good_name, bad_name])
    result = nodes.set_many(node_name, [(good_name, cases[good_name][1]),
                                        (bad_name, cases[bad_name][0][0])], atomic=True)[0]
    assert not result.successful and result.reason.strip(), result
    assert _same(nodes.get(node_name, [good_name, bad_name]), before)


def test_nodes_still_work_and_exit_cleanly(nodes, capsys):
    nodes.assert_alive()
    with capsys.disabled():
        print(f'\nparameters: {nodes.calls} parameter service calls, '
              f'{sum(len(b) for c in CASES.values() for b, _ in c.values())} malformed updates')
    codes = {name: stop(proc, STOP_TIMEOUT_S) for name, proc in nodes.procs.items()}
    assert codes == dict.fromkeys(CASES, 0), codes
