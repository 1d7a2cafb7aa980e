"""The node's real-time loop without ROS, and its parameters' one source of defaults."""

import doctest
from pathlib import Path

from hubo_common.params import by_name, reason
from hubo_description import registry
from hubo_description.model import load_model
from hubo_vibration import loop as loop_module
from hubo_vibration.config import (config_file, DEFAULTS, defaults, design_reason, loop_config,
                                   PLANT_KEYS, SPECS)
from hubo_vibration.loop import decimation, HipLoop
from hubo_vibration.reference import hip_joint_names
from hubo_vibration.simulation import VibrationEngine
import numpy as np
import pytest
import yaml

MODEL = load_model()
HIPS = hip_joint_names(MODEL)
MS = 1_000_000
ORIGIN = 5_000 * MS


def test_docstring_examples():
    result = doctest.testmod(loop_module)
    assert result.attempted > 0 and result.failed == 0


def test_defaults_are_written_once_in_the_yaml_file():
    raw = yaml.safe_load(Path(config_file()).read_text())
    assert DEFAULTS == raw[registry.NODE_VIBRATION]['ros__parameters']
    names = [spec.name for spec in SPECS]
    assert sorted(names) == sorted([*DEFAULTS, *PLANT_KEYS])
    table, values = by_name(SPECS), defaults(MODEL)
    assert all(reason(table[name], values[name]) is None for name in names)
    assert design_reason(values) is None
    assert 'too low' in design_reason({**values, 'closed_loop_frequency': 1.0})


def make_loop(**overrides):
    values = {**defaults(MODEL), **overrides}
    cfg = loop_config(values)
    steps = decimation(values['rate'], values['publish_rate'])
    return HipLoop(cfg, HIPS, values['control_enabled'], values['swing_leg'], steps, ORIGIN), cfg


def test_each_step_once_on_the_grid_and_the_decimated_samples_out():
    hip, cfg = make_loop()
    twin = VibrationEngine(cfg.plants, cfg.gains, cfg.dt)
    hip.engine.inject('', 'angle', 0.05)
    twin.inject('', 'angle', 0.05)
    stamps, states = hip.tick(ORIGIN + 200_000)               # first tick: the state now
    assert stamps == [ORIGIN] and hip.engine.steps == 0
    np.testing.assert_array_equal(states[0], twin.xi)
    stamps, states = hip.tick(ORIGIN + 10 * MS + 300_000)     # 10 steps, one sample
    assert stamps == [ORIGIN + 10 * MS] and hip.engine.steps == 10
    np.testing.assert_allclose(states[0], twin.advance(10, (0.0, 0.0))[-1], atol=1e-15)
    stamps, states = hip.tick(ORIGIN + 45 * MS)               # late: catches up 35 steps
    assert stamps == [ORIGIN + k * MS for k in (20, 30, 40)] and hip.engine.steps == 45
    np.testing.assert_allclose(states, twin.advance(35, (0.0, 0.0))[[9, 19, 29]], atol=1e-15)
    stamps, states = hip.tick(ORIGIN + 45 * MS)               # nothing new due
    assert stamps == [] and states.shape == (0, 4, 3)
    stats = hip.stats()
    assert 'loop stats: steps=45 ' in stats and 'batch_max=35' in stats and 'jumps=0' in stats


def test_a_clock_jump_restarts_the_grid_and_keeps_the_state():
    hip, _ = make_loop()
    hip.tick(ORIGIN)
    hip.engine.inject('roll', 'impulse', 1.0)
    hip.tick(ORIGIN + 10 * MS)
    xi = hip.engine.xi.copy()
    stamps, states = hip.tick(ORIGIN + 10 * MS + 3 * 10 ** 9)   # sim time paused, resumed
    assert stamps == [ORIGIN + 10 * MS + 3 * 10 ** 9] and hip.grid.jumps == 1
    np.testing.assert_array_equal(states[0], xi)
    assert hip.engine.steps == 10 and hip.skipped_steps == 0


def test_reference_and_swing_leg():
    hip, _ = make_loop()
    names = list(MODEL.joint_names)
    q = np.zeros(12)
    with pytest.raises(ValueError):
        hip.follow(['l_hip_roll'], [0.1, 0.2], ORIGIN)
    assert hip.bad_messages == 1
    for k in range(30):                                        # the right hip moves
        q[names.index('r_hip_roll')] = 0.003 * k
        hip.follow(names, q.tolist(), ORIGIN + k * 10 * MS)
    assert hip.joint_names() == list(HIPS['right'])
    np.testing.assert_allclose(hip.ref, [0.003 * 29, 0.0])
    hip.set_swing_leg('left')                                  # fixed: starts at rest at r
    assert hip.joint_names() == list(HIPS['left'])
    np.testing.assert_allclose(hip.engine.xi[:, 1], 0.0)


def test_the_reference_rate_and_acceleration_come_from_the_velocities():
    hip, _ = make_loop(swing_leg='left')
    names = list(MODEL.joint_names)
    q, qd = np.zeros(12), np.zeros(12)
    pitch = names.index('l_hip_pitch')
    for k in range(3):                          # 5 ms apart, the left hip pitch accelerating
        qd[pitch] = 0.4 * k
        hip.follow(names, q.tolist(), ORIGIN + k * 5 * MS, qd.tolist())
    np.testing.assert_allclose(hip.ref_rate, [0.0, 0.8])
    np.testing.assert_allclose(hip.ref_acc, [0.0, 0.4 / 0.005])
    hip.follow(names, q.tolist(), ORIGIN + 20 * MS)          # no velocities: nothing fed forward
    np.testing.assert_allclose([hip.ref_rate, hip.ref_acc], 0.0)


def test_configure_keeps_the_state():
    hip, _ = make_loop()
    hip.engine.inject('', 'angle', 0.02)
    xi = hip.engine.xi.copy()
    hip.configure(loop_config({**defaults(MODEL), 'closed_loop_frequency': 40.0}), False)
    np.testing.assert_array_equal(hip.engine.xi, xi)
    assert not hip.engine.control_enabled
