"""Exact ZOH discretisation, sampled loop vs the continuous design, the real-time engine."""

import math

from hubo_description.model import load_model
from hubo_vibration.config import DEFAULTS, loop_config, plant_defaults
from hubo_vibration.controller import design_pd, DesignError, OPEN_LOOP, step_response
from hubo_vibration.plant import plants_from_model
from hubo_vibration.simulation import (disturbance_responses, matrix_powers, ROWS, sampled_step,
                                       SampledLoop, simulate, VibrationEngine, zoh_discretize)
import numpy as np
import pytest
import scipy.signal

PLANTS = plants_from_model(load_model())
GAINS = {axis: design_pd(p, 30.0, 0.002) for axis, p in PLANTS.items()}


def test_zoh_matches_cont2discrete_and_worked_example():
    A, B = PLANTS['roll'].state_space()
    Ad, Bd = zoh_discretize(A, B, 1e-3)
    ref = scipy.signal.cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), 1e-3, method='zoh')
    np.testing.assert_allclose(Ad, ref[0], atol=1e-14)
    np.testing.assert_allclose(Bd, ref[1], atol=1e-14)
    # closed form for the undamped plant: rotation by w_n dt, and (1 - cos) dc for a unit u
    wn, dt = PLANTS['roll'].natural_frequency, 1e-3
    np.testing.assert_allclose(Ad, [[math.cos(wn * dt), math.sin(wn * dt) / wn],
                                    [-wn * math.sin(wn * dt), math.cos(wn * dt)]], atol=1e-15)
    assert Bd[0, 0] == pytest.approx(PLANTS['roll'].dc_gain * (1 - math.cos(wn * dt)), rel=1e-12)
    Ad1, Bd1 = zoh_discretize(np.array([[0.0]]), np.array([[2.0]]), 0.5)
    assert (Ad1[0, 0], Bd1[0, 0]) == (1.0, 1.0)


@pytest.mark.parametrize('axis', ['roll', 'pitch'])
@pytest.mark.parametrize('tau', [0.0, 0.002])
def test_sampled_loop_converges_to_the_continuous_response(axis, tau):
    plant = PLANTS[axis]
    g = design_pd(plant, 30.0, tau)
    errors = []
    for dt in (1e-3, 1e-4, 1e-5):
        n = int(round(0.5 / dt))
        states = simulate(SampledLoop(plant, g, dt), [0.0, 0.0, 0.0], np.ones(n))
        t = np.arange(n + 1) * dt
        errors.append(np.max(np.abs(states[:, 0] - step_response(plant, g, t))))
        assert np.max(states[:, 0]) <= 1.0 + 1e-12           # no overshoot, sampled too
    assert errors[0] < 6e-3          # 1 kHz: within 0.6 % of the unit step
    assert errors[2] < 6e-5          # 100 kHz: within 6e-5
    assert errors[0] / errors[1] == pytest.approx(10.0, rel=0.15)   # first order in dt
    assert errors[1] / errors[2] == pytest.approx(10.0, rel=0.05)


def test_filter_passes_a_ramp_with_unit_gain():
    g = design_pd(PLANTS['pitch'], 30.0, 0.002)
    loop = SampledLoop(PLANTS['pitch'], g, 1e-3)
    # filter row with theta_k+1 = theta_k + v dt fed directly: z steady lag = v tau exactly
    a = math.exp(-1e-3 / 0.002)
    beta = 1.0 - 0.002 * (1.0 - a) / 1e-3
    v, z, theta = 0.7, 0.0, 0.0
    for _ in range(200):
        z = a * z + (1 - a) * theta + beta * v * 1e-3
        theta += v * 1e-3
    assert (theta - z) / 0.002 == pytest.approx(v, rel=1e-12)
    np.testing.assert_allclose(loop.phi[2], np.array([1 - a - beta, 0.0, a]) + beta * loop.phi[0],
                               atol=1e-15)           # the loop uses this very filter row
    assert loop.gamma[2] == pytest.approx(beta * loop.gamma[0], rel=1e-15)


def test_vectorised_simulation_equals_stepping():
    loop = SampledLoop(PLANTS['roll'], GAINS['roll'], 1e-3)
    rng = np.random.default_rng(5)
    r = rng.normal(0.0, 0.1, 700)
    xi = np.array([0.01, -0.2, 0.0])
    fast = simulate(loop, xi, r)
    slow = [xi]
    for rk in r:
        slow.append(sampled_step(loop.phi[None], loop.gamma[None], slow[-1][None], [rk])[0])
    np.testing.assert_allclose(fast, np.array(slow), atol=1e-13)
    powers = matrix_powers(loop.phi, 37)
    np.testing.assert_allclose(powers[37], np.linalg.matrix_power(loop.phi, 37), atol=1e-14)


def test_engine_batch_equals_single_steps_and_update_counts_due_steps():
    a = VibrationEngine(PLANTS, GAINS, 1e-3, max_batch=16)
    b = VibrationEngine(PLANTS, GAINS, 1e-3)
    for e in (a, b):
        e.inject('', 'angle', 0.05)
    r = (0.02, -0.01)
    batch = a.advance(40, r)                    # 40 > max_batch: three chunks
    single = np.array([b.step(r).copy() for _ in range(40)])
    np.testing.assert_allclose(batch, single, atol=1e-14)
    assert a.steps == b.steps == 40
    c = VibrationEngine(PLANTS, GAINS, 1e-3)
    counts = [len(c.update(0.0025, r)) for _ in range(3)]
    assert counts == [2, 3, 2] and c.steps == 7
    assert len(c.advance(0, r)) == 0


def test_engine_reset_is_an_equilibrium():
    e = VibrationEngine(PLANTS, GAINS, 1e-3)
    r = (0.1, -0.3)
    e.reset(r)
    out = e.advance(500, r)
    np.testing.assert_allclose(out[-1], e.xi, atol=0)
    np.testing.assert_allclose(out[:, :2, 0], np.broadcast_to(r, (500, 2)), atol=1e-12)
    dc = PLANTS['roll'].dc_gain
    np.testing.assert_allclose(out[:, 2, 0], dc * r[0], atol=1e-12)       # open loop: DC gain
    np.testing.assert_allclose(out[:, 3, 0], r[1], atol=1e-12)


def test_inject():
    e = VibrationEngine(PLANTS, GAINS, 1e-3)
    e.inject('roll', 'angle', 0.05)
    assert e.xi[:, 0].tolist() == [0.05, 0.0, 0.05, 0.0]
    assert e.xi[:, 2].tolist() == [0.05, 0.0, 0.05, 0.0]
    e.inject('', 'impulse', 1.5)
    assert e.xi[:, 1].tolist() == [1.5] * 4
    for args in (('yaw', 'angle', 0.1), ('roll', 'kick', 0.1), ('', 'angle', math.inf),
                 ('', 'angle', 0.6), ('pitch', 'impulse', -25.0)):
        with pytest.raises(ValueError):
            e.inject(*args)
    assert ROWS == ('closed_roll', 'closed_pitch', 'open_roll', 'open_pitch')


@pytest.mark.parametrize('kind', ['angle', 'impulse'])
def test_disturbance_decays_without_oscillation_at_1khz(kind):
    e = VibrationEngine(PLANTS, GAINS, 1e-3)
    e.inject('', kind, 0.05)
    out = e.advance(2000, (0.0, 0.0))
    closed, opened = out[:, :2, 0], out[:, 2:, 0]
    assert np.all(closed >= 0.0)                               # never crosses zero
    peak = np.argmax(closed, axis=0)
    for j in range(2):
        assert np.all(np.diff(closed[peak[j]:, j]) <= 0.0)     # monotone after the peak
    assert np.all(np.abs(closed[-1]) < 1e-6)
    sign_changes = np.sum(np.signbit(opened[1:]) != np.signbit(opened[:-1]), axis=0)
    assert np.all(sign_changes >= 10)                          # 2 s at 2.9-3.5 Hz
    e.configure(PLANTS, GAINS, 1e-3, control_enabled=False)    # control off: same as open loop
    e.reset()
    e.inject('', kind, 0.05)
    out = e.advance(500, (0.0, 0.0))
    np.testing.assert_allclose(out[:, :2, :2], out[:, 2:, :2], atol=1e-15)


def test_disturbance_responses_for_the_figure():
    t, resp = disturbance_responses(PLANTS, GAINS, 1e-3, 1.0, angle=0.05)
    assert len(t) == 1001 and t[-1] == pytest.approx(1.0)
    for axis in ('roll', 'pitch'):
        cl, ol = resp[axis]
        assert cl[0] == ol[0] == 0.05
        assert np.all(cl >= 0.0) and abs(cl[-1]) < 1e-6
        np.testing.assert_allclose(ol, PLANTS[axis].free_response(t, theta0=0.05)[0], atol=1e-12)


def test_loop_config_validation():
    base = {**DEFAULTS, **plant_defaults(load_model())}
    cfg = loop_config(base)
    assert cfg.dt == 1e-3 and cfg.gains['roll'].tau == 0.002
    assert cfg.plants['roll'].num == 469.4
    assert loop_config({**base, 'roll_num': 496.4}).gains['roll'].kff == 1.0
    for change, reason in (({'closed_loop_frequency': 20.0}, 'roll: closed-loop frequency'),
                           ({'roll_num': 0.0}, 'roll: plant num'),
                           ({'rate': 10.0}, 'sampled loop unstable'),
                           ({'rate': 0.0}, 'rate'),
                           ({'derivative_filter_tau': 0.05}, 'too slow')):
        with pytest.raises(DesignError, match=reason):
            loop_config({**base, **change})


def test_open_loop_gains():
    assert OPEN_LOOP.kr == 1.0 and OPEN_LOOP.kp == 0.0 and OPEN_LOOP.kd == 0.0
