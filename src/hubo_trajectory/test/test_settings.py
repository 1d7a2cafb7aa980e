"""Settings table: defaults from the YAML files, validation of every kind."""

import math

from hubo_trajectory.settings import default_settings, motion_settings, SPECS, validate
import pytest


def test_every_default_is_valid():
    defaults = default_settings()
    assert set(defaults) == {spec.name for spec in SPECS}
    for name, value in defaults.items():
        assert validate(name, value) is None, name
    assert defaults['swing.target_right'][2] == pytest.approx(math.radians(-45.0))


@pytest.mark.parametrize('name, value, reason', [
    ('rate', 0.0, 'outside'),
    ('rate', float('nan'), 'finite'),
    ('rate', 'fast', 'number'),
    ('kick.samples', 2, 'outside'),
    ('interpolation', 'linear', 'not one of'),
    ('initial_motion', 'jump', 'not one of'),
    ('kick.target', [0.0, 0.0], '3 values'),
    ('kick.target', [0.0, float('inf'), 0.0], 'NaN or inf'),
    ('swing.legs', 'middle', 'not one of'),
    ('nope', 1.0, 'unknown'),
])
def test_bad_values_have_a_reason(name, value, reason):
    assert reason in validate(name, value)


def test_motion_settings_leave_out_the_node_only_parameters():
    defaults = default_settings()
    assert set(motion_settings(defaults)) == set(defaults) - {'rate', 'initial_motion'}
    assert validate('kick.frame', 'dh_base') is None
    assert 'not one of' in validate('kick.frame', 'world')
