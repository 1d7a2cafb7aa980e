"""Filtered finite differences on known signals: sinusoid steady state, constant acceleration."""

import doctest

from hubo_dynamics import differentiation
from hubo_dynamics.differentiation import differentiate, FilteredDifferentiator, steady_state_gain
import numpy as np
import pytest


def test_docstring_examples():
    assert doctest.testmod(differentiation).failed == 0


@pytest.mark.parametrize('tau_f', [0.0, 0.005, 0.02])
def test_sinusoid_steady_state_is_the_closed_form(tau_f):
    amp, omega, h = 0.3, 2 * np.pi * 1.5, 0.001
    t = np.arange(0.0, 3.0, h)
    q, qd = amp * np.sin(omega * t), amp * omega * np.cos(omega * t)
    _, acc, ready = differentiate(t, q, qd, time_constant=tau_f)
    gain = steady_state_gain(omega, h, tau_f)
    # estimate = Re(gain * true complex acceleration), true = -amp w^2 e^{j w t} . j^2 ...
    expected = np.real(gain * (1j * omega) * amp * omega * np.exp(1j * omega * t))
    settled = t > 1.0  # (1 - beta)^k < 1e-20 for every tau_f above
    np.testing.assert_allclose(acc[settled, 0], expected[settled], atol=1e-9)
    assert ready[1:].all() and not ready[0]
    # and it approximates the true acceleration with a lag of about h/2 + tau_f
    lag = h / 2 + tau_f
    true_lagged = -amp * omega ** 2 * np.sin(omega * (t - lag))
    assert np.max(np.abs(acc[settled, 0] - true_lagged[settled])) < 0.02 * amp * omega ** 2


@pytest.mark.parametrize('tau_f', [0.0, 0.01])
def test_constant_acceleration_exact_on_irregular_stamps(tau_f):
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.0005, 0.004, 400))
    accel = np.array([2.0, -0.5])
    qd = np.outer(t, accel) + [0.1, 0.2]
    q = 0.5 * np.outer(t * t, accel)
    _, acc, _ = differentiate(t, q, qd, time_constant=tau_f)
    np.testing.assert_allclose(acc[1:], np.broadcast_to(accel, acc[1:].shape), atol=1e-9)


def test_positions_only_regular_stamps():
    h, accel = 0.002, 3.0
    t = np.arange(0.0, 0.5, h)
    q = 0.5 * accel * t * t
    vel, acc, ready = differentiate(t, q, time_constant=0.0)
    np.testing.assert_allclose(vel[1:, 0], accel * (t[1:] - h / 2), atol=1e-9)
    np.testing.assert_allclose(acc[2:, 0], accel, atol=1e-7)
    assert not ready[:2].any() and ready[2:].all()


def test_non_increasing_stamp_and_gap():
    diff = FilteredDifferentiator(1, 0.0, max_gap=0.1)
    diff.update(0.0, [0.0], [0.0])
    _, a1, ok1 = diff.update(0.01, [0.0], [0.01])
    np.testing.assert_allclose(a1, [1.0])
    _, a2, ok2 = diff.update(0.01, [0.0], [5.0])  # duplicate stamp: ignored
    assert ok1 and not ok2 and a2[0] == pytest.approx(1.0)
    _, a3, ok3 = diff.update(1.0, [0.0], [7.0])  # long gap: restart
    assert not ok3 and a3[0] == 0.0
    _, a4, ok4 = diff.update(1.01, [0.0], [7.02])
    assert ok4 and a4[0] == pytest.approx(2.0)


def test_bad_construction():
    with pytest.raises(ValueError):
        FilteredDifferentiator(3, -1.0)
    with pytest.raises(ValueError):
        FilteredDifferentiator(3, 0.1, max_gap=0.0)
