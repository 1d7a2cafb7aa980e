"""Parameter tables: validation without ROS, and NodeParameters on a real node."""

import math
import subprocess
import sys

from hubo_common.params import (BOOL, by_name, defaults, descriptor, DOUBLE, DOUBLE_ARRAY,
                                INTEGER, NodeParameters, ParamSpec, plain, reason, STRING,
                                validate)
from hubo_common.testing import client_node
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

SPECS = (
    ParamSpec('rate', DOUBLE, '[Hz] loop rate', 10.0, 100.0, default=50.0, read_only=True),
    ParamSpec('gain', DOUBLE, '[1] loop gain', 0.0, 5.0, default=1.0),
    ParamSpec('count', INTEGER, 'samples', 1, 9, default=3),
    ParamSpec('on', BOOL, 'enabled', default=True),
    ParamSpec('mode', STRING, 'a or b', choices=('a', 'b'), default='a'),
    ParamSpec('masses', DOUBLE_ARRAY, '[kg] >= 0', low=0.0, length=2, default=[1.0, 2.0]),
)
TABLE = by_name(SPECS)


@pytest.mark.parametrize('name, value, why', [
    ('gain', 5.5, 'gain = 5.5 outside [0.0, 5.0]'),
    ('gain', math.nan, 'finite'),
    ('gain', True, 'must be a number'),
    ('gain', '1', 'must be a number'),
    ('count', 2.0, 'must be an integer'),
    ('count', 0, 'outside [1, 9]'),
    ('on', 1, 'true or false'),
    ('mode', 'c', "mode = 'c' not one of 'a', 'b'"),
    ('mode', 3, 'must be a string'),
    ('mode', 'x' * 1000, '...'),
    ('masses', [1.0], 'must have 2 values, got 1'),
    ('masses', [1.0, math.inf], 'NaN or inf'),
    ('masses', [1.0, -0.5], 'masses[1] = -0.5 outside [0.0, inf]'),
    ('masses', '1, 2', 'list of numbers'),
    ('masses', 2.0, 'list of numbers'),
    ('nope', 1.0, "unknown parameter 'nope'"),
])
def test_bad_values_have_a_reason(name, value, why):
    assert why in validate(TABLE, name, value)


def test_good_values_and_long_values_are_shortened():
    for name, value in (('gain', 0.0), ('gain', 5), ('count', 9), ('on', False), ('mode', 'b'),
                        ('masses', (0.0, 3.5)), ('rate', 10.0)):
        assert validate(TABLE, name, value) is None, name
    assert len(reason(TABLE['mode'], 'x' * 10_000)) < 100


def test_defaults_from_a_mapping_and_the_specs():
    specs = (ParamSpec('angle', DOUBLE_ARRAY, '[rad]', key=('motion', 'angle_deg'),
                       degrees=True),
             ParamSpec('steps', INTEGER, 'n', key=('motion', 'steps')),
             ParamSpec('own', STRING, 'x', default='y'))
    out = defaults(specs, {'motion': {'angle_deg': [90, -45], 'steps': '7'}})
    assert out == {'angle': [math.pi / 2, -math.pi / 4], 'steps': 7, 'own': 'y'}
    assert defaults(SPECS)['masses'] == [1.0, 2.0]
    assert plain((1.0, 2.0)) == [1.0, 2.0] and plain('a') == 'a' and plain(3) == 3


def test_descriptors():
    d = descriptor(TABLE['rate'])
    assert d.type == ParameterType.PARAMETER_DOUBLE and d.read_only
    assert d.description == '[Hz] loop rate'
    assert [(r.from_value, r.to_value) for r in d.floating_point_range] == [(10.0, 100.0)]
    d = descriptor(TABLE['count'])
    assert [(r.from_value, r.to_value, r.step) for r in d.integer_range] == [(1, 9, 1)]
    d = descriptor(TABLE['mode'])
    assert d.type == ParameterType.PARAMETER_STRING and d.additional_constraints == \
        "one of: 'a', 'b'"
    d = descriptor(TABLE['masses'])
    assert d.type == ParameterType.PARAMETER_DOUBLE_ARRAY and not d.floating_point_range
    assert descriptor(TABLE['on']).type == ParameterType.PARAMETER_BOOL


def test_the_table_and_its_checks_import_no_ros():
    code = ('import sys, hubo_common.params, hubo_common.timing, hubo_common.cdr; '
            'sys.exit(any(m.split(".")[0] in ("rclpy", "rcl_interfaces") for m in sys.modules))')
    assert subprocess.run([sys.executable, '-c', code], timeout=60).returncode == 0


@pytest.fixture
def node():
    with client_node('params_test') as (test_node, _):
        yield test_node


def test_node_parameters_declare_validate_and_track(node):
    changes = []
    params = NodeParameters(node, SPECS, {'gain': 2.0},
                            check=lambda v: 'gain * count > 10' if v['gain'] * v['count'] > 10
                            else None, on_change=changes.append)
    values = params.values
    assert values == {'rate': 50.0, 'gain': 2.0, 'count': 3, 'on': True, 'mode': 'a',
                      'masses': [1.0, 2.0]}
    assert node.describe_parameter('mode').additional_constraints == "one of: 'a', 'b'"

    def set_(*pairs):
        return node.set_parameters_atomically([Parameter(n, value=v) for n, v in pairs])

    for pairs, why in (((('mode', 'c'),), 'not one of'), ((('masses', [1.0, -1.0]),), 'outside'),
                       ((('count', 6),), 'gain * count'), ((('rate', 20.0),), 'read-only'),
                       ((('gain', 1.0), ('mode', 'z')), 'not one of'),
                       ((('gain', 9.0),), 'out of range')):
        result = set_(*pairs)
        assert not result.successful and why in result.reason, (pairs, result.reason)
    assert changes == [] and params.values is values and values['gain'] == 2.0
    assert set_(('gain', 1.0), ('count', 9)).successful        # 9 passes once gain is 1
    assert set_(('masses', [0.0, 4.0]), ('use_sim_time', False)).successful
    assert changes == [{'gain', 'count'}, {'masses'}]
    assert params.values is values and values['gain'] == 1.0 and values['count'] == 9
    assert values['masses'] == [0.0, 4.0] and type(values['masses']) is list
    assert set_(('use_sim_time', False)).successful and len(changes) == 2
