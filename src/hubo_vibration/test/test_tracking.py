"""The swing hip's deviation from its command: the analytic ramp lag, the reference, a motion."""

from hubo_description.model import load_model
from hubo_vibration.config import DEFAULTS, loop_config, plant_defaults
from hubo_vibration.reference import hip_joint_names
from hubo_vibration.simulation import SampledLoop
from hubo_vibration.tracking import deviation_summary, hip_deviation, swing_hip_reference
import numpy as np
import pytest

MODEL = load_model()


def config(**overrides):
    return loop_config({**DEFAULTS, **plant_defaults(MODEL), **overrides})


def test_at_rest_the_loop_stays_at_its_equilibrium():
    cfg = config(derivative_filter_tau=0.0)
    r = np.full((500, 2), 0.2)
    np.testing.assert_allclose(hip_deviation(cfg, r), 0.0, atol=1e-12)   # Kff: unit DC gain
    open_loop = hip_deviation(cfg, r, control=False)
    plants = [cfg.plants[axis] for axis in ('roll', 'pitch')]
    # Without control the joint rests at num/den of the command (roll 0.9456, pitch 1).
    np.testing.assert_allclose(open_loop, np.broadcast_to(
        [0.2 * (p.dc_gain - 1.0) for p in plants], open_loop.shape), atol=1e-12)


@pytest.mark.parametrize('wc', [25.0, 30.0, 40.0])
def test_a_ramp_lags_by_num_kd_v_over_the_loop_stiffness(wc):
    """Type-0 loop, rate on theta only: lag num Kd v / (den + num Kp) (module controller)."""
    cfg = config(derivative_filter_tau=0.0, closed_loop_frequency=wc)
    v, n = 0.5, 3000                                     # [rad/s], 3 s at 1 kHz
    t = np.arange(n) * cfg.dt
    r = np.column_stack([v * t, v * t])
    lag = -hip_deviation(cfg, r)[-1]
    for k, axis in enumerate(('roll', 'pitch')):
        p, g = cfg.plants[axis], cfg.gains[axis]
        expected = p.num * g.kd * v / (p.den + p.num * g.kp)
        assert expected == pytest.approx(2 * v / wc, rel=1e-12)       # ideal PD, tau = 0
        # The sampled loop (reference held over each step) lags a little more, O(v dt).
        assert 0.0 < lag[k] - expected < v * cfg.dt, axis
        # Its exact steady state: xi_k = a k + b with (I - phi) a = gamma v dt, (I - phi) b = -a.
        loop = SampledLoop(p, g, cfg.dt)
        a = np.linalg.solve(np.eye(3) - loop.phi, loop.gamma * v * cfg.dt)
        b = np.linalg.solve(np.eye(3) - loop.phi, -a)
        assert a[0] == pytest.approx(v * cfg.dt, rel=1e-9)            # it moves with r
        assert lag[k] == pytest.approx(-b[0], abs=1e-9), axis


def test_the_reference_follows_the_swing_leg():
    hips = hip_joint_names(MODEL)
    names = list(MODEL.joint_names)
    q = np.zeros((2000, len(names)))
    t = np.arange(2000) * 1e-3
    q[:500, names.index(hips['left'][1])] = 0.3 * np.sin(20 * t[:500])   # left swings first
    q[500:, names.index(hips['right'][0])] = 0.3 * np.sin(20 * t[500:])  # then the right
    r, legs = swing_hip_reference(names, q, hips, 1e-3)
    assert legs[100] == 'left' and legs[-1] == 'right'
    np.testing.assert_array_equal(r[100], q[100, [names.index(n) for n in hips['left']]])
    np.testing.assert_array_equal(r[-1], q[-1, [names.index(n) for n in hips['right']]])


def test_summary_gives_rms_and_peak_per_axis():
    s = deviation_summary([[1.0, -2.0], [-1.0, 0.0]])
    np.testing.assert_allclose(s['rms'], [1.0, np.sqrt(2.0)])
    np.testing.assert_allclose(s['peak'], [1.0, 2.0])


@pytest.mark.parametrize('tau', [0.0, 0.002])
def test_the_dynamic_feedforward_follows_a_ramp_and_a_sine(tau):
    """The plant's inverse on r, r', r'': the error obeys a homogeneous loop (tau = 0)."""
    cfg = config(derivative_filter_tau=tau, feedforward='dynamic')
    static = config(derivative_filter_tau=tau, feedforward='inverse')
    n, v, w = 3000, 0.5, 6.0
    t = np.arange(n) * cfg.dt
    ramp = np.column_stack([v * t] * 2)
    rate = np.full_like(ramp, v)
    lag = -hip_deviation(cfg, ramp, True, rate, np.zeros_like(ramp))[-1]
    lag_static = -hip_deviation(static, ramp, True, rate, np.zeros_like(ramp))[-1]
    assert np.all(np.abs(lag) < v * cfg.dt) and np.all(lag_static > 1e2 * np.abs(lag))
    # A sine from rest at 0 (r' = A w at t = 0: a start transient, then it tracks).
    sine = np.column_stack([0.1 * np.sin(w * t)] * 2)
    dev = hip_deviation(cfg, sine, True, np.column_stack([0.1 * w * np.cos(w * t)] * 2),
                        np.column_stack([-0.1 * w * w * np.sin(w * t)] * 2))
    dev_static = hip_deviation(static, sine, True)
    tail = slice(n // 2, None)
    # With the derivative filter, the rate fed forward is unfiltered: an O(tau) rest (1.3 %).
    bound = 0.01 if tau == 0.0 else 0.05
    assert np.max(np.abs(dev[tail])) < bound * np.max(np.abs(dev_static[tail]))


def test_dynamic_design_gains():
    plant = config().plants['roll']
    g = config(derivative_filter_tau=0.0, feedforward='dynamic').gains['roll']
    assert (g.kv, g.ka, g.kff) == (g.kd, 1.0 / plant.num, plant.den / plant.num)
    assert g.reference_offset(2.0, 3.0) == pytest.approx((2.0 * g.kd + 3.0 / plant.num) / g.kr)
    static = config(feedforward='inverse').gains['roll']
    assert (static.kv, static.ka, static.reference_offset(2.0, 3.0)) == (0.0, 0.0, 0.0)
