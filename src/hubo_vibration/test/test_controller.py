"""PD design: double real pole, damping ratio 1, no overshoot, settling time, tracking."""

import math

from hubo_description.model import load_model
from hubo_vibration.controller import (characteristic_polynomial, charpoly_at,
                                       closed_loop_frequency_min, closed_loop_matrices,
                                       closed_loop_poles, design_pd, DesignError, dominant_damping,
                                       settling_time_critical, steady_state_error, step_response)
from hubo_vibration.plant import AxisPlant, plants_from_model, roll_interpretations
import numpy as np
import pytest
import scipy.linalg

TOL = 1e-9
PLANTS = plants_from_model(load_model())
CASES = [(axis, wc, tau) for axis in ('roll', 'pitch') for wc in (25.0, 30.0, 60.0)
         for tau in (0.0, 0.001, 0.002)]


def settling_time(t, y, final=1.0, tol=0.02):
    """First time after which |y - final| <= tol |final| for good (linear interpolation)."""
    out = np.nonzero(np.abs(y - final) > tol * abs(final))[0]
    i = out[-1]
    e0, e1 = abs(y[i] - final) - tol, abs(y[i + 1] - final) - tol
    return t[i] + e0 / (e0 - e1) * (t[i + 1] - t[i])


def test_worked_example():
    g = design_pd(PLANTS['roll'], wc=30.0)
    assert g.kp == pytest.approx((900.0 - 496.4) / 469.4, rel=1e-15)
    assert (round(g.kp, 5), round(g.kd, 5), round(g.kff, 5)) == (0.85982, 0.12782, 1.05752)
    assert round(settling_time_critical(30.0), 5) == 0.19446


@pytest.mark.parametrize('axis,wc,tau', CASES)
def test_double_real_pole_at_minus_wc(axis, wc, tau):
    plant = PLANTS[axis]
    g = design_pd(plant, wc, tau)
    assert g.kp >= 0.0 and g.kd >= 0.0
    coeffs = characteristic_polynomial(plant, g)
    if tau > 0.0:
        p = 1.0 / tau - 2.0 * wc
        expected = np.polymul(np.polymul([1.0, wc], [1.0, wc]), [1.0, p])
    else:
        expected = np.polymul([1.0, wc], [1.0, wc])
    np.testing.assert_allclose(coeffs, expected, rtol=TOL)
    # from the state matrix itself: P(-wc) = P'(-wc) = 0 (double root), relative to |s|^n
    A, _ = closed_loop_matrices(plant, g)
    n = len(A)
    value, slope = charpoly_at(A, -wc)
    scale = max(wc, 1.0 / tau if tau else 0.0) ** n
    assert abs(value) <= TOL * scale and abs(slope) <= TOL * scale / wc
    s1 = -1.01 * wc                                      # and the matrix is the same P(s)
    assert charpoly_at(A, s1)[0] == pytest.approx(np.polyval(expected, s1), rel=1e-6)
    poles = closed_loop_poles(plant, g)
    assert np.all(np.real(poles) < 0.0)
    near = poles[np.argsort(np.abs(poles + wc))[:2]]
    np.testing.assert_allclose(near, -wc, rtol=1e-6)   # eigen-solvers split a double root
    wn, zeta = dominant_damping(poles, wc)
    assert wn == pytest.approx(wc, rel=TOL) and zeta == pytest.approx(1.0, abs=TOL)


@pytest.mark.parametrize('axis,wc,tau', CASES)
def test_step_response_closed_form_and_no_overshoot(axis, wc, tau):
    plant = PLANTS[axis]
    g = design_pd(plant, wc, tau)
    t = np.linspace(0.0, 20.0 / wc, 4001)
    y = step_response(plant, g, t)
    A, B = closed_loop_matrices(plant, g)
    n = len(A)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, B
    for k in (1, 500, 1500, 4000):
        assert y[k] == pytest.approx(scipy.linalg.expm(M * t[k])[0, n], abs=1e-10)
    assert y[0] == pytest.approx(0.0, abs=1e-12)
    assert np.max(y) <= 1.0 + 1e-12
    assert np.all(np.diff(y) >= -1e-14)
    assert y[-1] == pytest.approx(1.0, abs=1e-6)


def test_settling_time_closed_form():
    x = settling_time_critical(1.0)
    assert (1.0 + x) * math.exp(-x) == pytest.approx(0.02, rel=1e-12)
    assert round(x, 4) == 5.8339
    assert settling_time_critical(30.0) == pytest.approx(x / 30.0, rel=1e-15)


@pytest.mark.parametrize('axis,wc,tau', CASES)
def test_settling_time_matches_within_one_percent(axis, wc, tau):
    plant = PLANTS[axis]
    g = design_pd(plant, wc, tau)
    t = np.linspace(0.0, 12.0 / wc, 200001)
    ts = settling_time(t, step_response(plant, g, t))
    assert ts == pytest.approx(settling_time_critical(wc), rel=0.01)
    if tau == 0.0:
        assert ts == pytest.approx(settling_time_critical(wc), rel=1e-6)


def test_steady_state_error():
    roll, pitch = PLANTS['roll'], PLANTS['pitch']
    for plant in (roll, pitch):
        for tau in (0.0, 0.002):
            assert abs(steady_state_error(plant, design_pd(plant, 30.0, tau))) < 1e-15
    unity = design_pd(roll, 30.0, 0.0, feedforward='unity')
    assert unity.kff == 1.0
    assert steady_state_error(roll, unity) == pytest.approx((496.4 - 469.4) / 900.0, rel=1e-12)
    assert round(steady_state_error(roll, unity), 4) == 0.03
    assert steady_state_error(pitch, design_pd(pitch, 30.0, feedforward='unity')) == 0.0
    t = np.array([50.0])
    assert step_response(roll, unity, t)[0] == pytest.approx(1.0 - 0.03, rel=1e-12)


def test_roll_reading_changes_the_gains():
    gains = {k: design_pd(p, 30.0) for k, p in roll_interpretations(469.4, 496.4).items()}
    assert gains['as_printed'].kp == pytest.approx(403.6 / 469.4, rel=1e-12)
    assert gains['numerator_typo'].kp == pytest.approx(403.6 / 496.4, rel=1e-12)
    assert gains['denominator_typo'].kp == pytest.approx(430.6 / 469.4, rel=1e-12)
    assert gains['numerator_typo'].kd == pytest.approx(60.0 / 496.4, rel=1e-12)
    assert gains['numerator_typo'].kff == 1.0 and gains['denominator_typo'].kff == 1.0
    assert gains['as_printed'].kff == pytest.approx(496.4 / 469.4, rel=1e-12)


@pytest.mark.parametrize('kwargs,reason', [
    ({'wc': 20.0}, 'too low'),
    ({'wc': 23.0, 'tau': 0.002}, 'too low'),
    ({'wc': 30.0, 'tau': 1.0 / 60.0}, 'derivative filter too slow'),
    ({'wc': -5.0}, '> 0'),
    ({'wc': math.nan}, '> 0'),
    ({'wc': 30.0, 'tau': -0.001}, '>= 0'),
    ({'wc': 30.0, 'feedforward': 'none'}, 'feedforward'),
])
def test_invalid_designs_are_rejected_with_a_reason(kwargs, reason):
    with pytest.raises(DesignError, match=reason):
        design_pd(PLANTS['roll'], **kwargs)


def test_minimum_frequency():
    roll = PLANTS['roll']
    assert closed_loop_frequency_min(roll) == pytest.approx(math.sqrt(496.4), rel=1e-15)
    w = closed_loop_frequency_min(roll, 0.002)
    assert w ** 2 * (1 - 2 * w * 0.002) == pytest.approx(496.4, rel=1e-12)
    assert design_pd(roll, w, 0.002).kp == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(DesignError):
        design_pd(roll, w * (1 - 1e-9), 0.002)
    assert closed_loop_frequency_min(AxisPlant(num=1.0, den=1e6), 0.002) == math.inf


def test_wc_at_the_natural_frequency_is_the_least_effort_design():
    """At wc = w_n: Kp = 0, Kd = 2 w_n / num, a double pole at -w_n (issue 15)."""
    roll = PLANTS['roll']
    w_n = roll.natural_frequency
    assert w_n * w_n < roll.den                      # 496.3999999999999: rounding, not a refusal
    gains = design_pd(roll, w_n)
    assert gains.kp == 0.0
    assert gains.kd == pytest.approx(2.0 * w_n / roll.num, rel=1e-15)
    np.testing.assert_allclose(closed_loop_poles(roll, gains), [-w_n, -w_n], rtol=1e-6)
    with pytest.raises(DesignError, match=r'need wc >= 22\.2800\d+ rad/s .*accepted within'):
        design_pd(roll, 22.28)                      # w_n rounded down: below it, refused
