"""The page's requests: every field checked before anything is sent."""

import math

from hubo_dashboard import inputs
from hubo_dashboard.inputs import InputError
import pytest


def test_fk_request_converts_degrees_and_checks_each_box():
    leg, q, frame = inputs.fk_request({'leg': 'right', 'joints_deg': ['10', 0, 0, 90, -45.5, 0],
                                       'frame': 'dh_base'})
    assert (leg, frame) == ('right', 'dh_base')
    assert q == [math.radians(10.0), 0.0, 0.0, math.pi / 2, math.radians(-45.5), 0.0]


@pytest.mark.parametrize('payload, match', [
    ({'leg': 'left', 'joints_deg': [0, 0, 'abc', 0, 0, 0]}, "joint 3: 'abc' is not a number"),
    ({'leg': 'left', 'joints_deg': [0, 0, 0, 'NaN', 0, 0]}, 'joint 4: .* not a finite number'),
    ({'leg': 'left', 'joints_deg': [0, 'inf', 0, 0, 0, 0]}, 'joint 2: .* not a finite number'),
    ({'leg': 'left', 'joints_deg': [0, 0, 0, 0, 0, 1e9]}, 'joint 6: 1e\\+09 is outside'),
    ({'leg': 'left', 'joints_deg': [0, 0, 0, 0, 0, True]}, 'joint 6: True is not a number'),
    ({'leg': 'left', 'joints_deg': [0, 0, 0]}, '6 values needed'),
    ({'leg': 'middle', 'joints_deg': [0] * 6}, "leg: 'middle' is not one of"),
    ({'leg': 'left', 'joints_deg': [0] * 6, 'frame': 'map'}, "frame: 'map' is not one of"),
    ([1, 2], 'must be a JSON object'),
])
def test_bad_fk_requests_are_refused_with_the_field(payload, match):
    with pytest.raises(InputError, match=match):
        inputs.fk_request(payload)


def test_ik_request():
    assert inputs.ik_request({'leg': 'left', 'x': '0.1', 'y': -0.15, 'z': -1.1}) == \
        ('left', (0.1, -0.15, -1.1), '', '')
    with pytest.raises(InputError, match='z: .* not a number'):
        inputs.ik_request({'leg': 'left', 'x': 0, 'y': 0, 'z': ''})
    with pytest.raises(InputError, match='x: 1000 is outside'):
        inputs.ik_request({'leg': 'left', 'x': 1000, 'y': 0, 'z': 0})
    with pytest.raises(InputError, match="method: 'fast' is not one of"):
        inputs.ik_request({'leg': 'left', 'x': 0, 'y': 0, 'z': -1, 'method': 'fast'})


def test_play_and_disturbance_requests():
    assert inputs.play_request({'motion': 'walk', 'loop': True, 'speed': '2'}) == \
        ('walk', True, 2.0)
    for bad, match in (({'motion': 'dance'}, "motion: 'dance'"),
                       ({'motion': 'walk', 'speed': 0}, 'speed: 0 must be > 0'),
                       ({'motion': 'walk', 'speed': -1}, 'speed: -1 must be > 0'),
                       ({'motion': 'walk', 'loop': 'yes'}, "loop: 'yes' is not true or false")):
        with pytest.raises(InputError, match=match):
            inputs.play_request(bad)
    assert inputs.disturbance_request({'axis': 'roll', 'kind': 'impulse', 'magnitude': 0.5}) == \
        ('roll', 'impulse', 0.5)
    with pytest.raises(InputError, match='magnitude'):
        inputs.disturbance_request({'magnitude': 'big'})


def test_the_core_imports_no_ros():
    import subprocess
    import sys
    code = ('import sys, hubo_dashboard.inputs, hubo_dashboard.live, hubo_dashboard.web, '
            'hubo_dashboard.settings; '
            'sys.exit(any(m.split(".")[0] in ("rclpy", "rcl_interfaces") for m in sys.modules))')
    assert subprocess.run([sys.executable, '-c', code], timeout=60).returncode == 0
