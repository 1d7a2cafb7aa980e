"""Hermite-basis cubic/quintic (report section D) against closed forms and finite differences."""

from hubo_description.hermite import (hermite_basis, hermite_coefficients, hermite_evaluate,
                                      hermite_to_power, Interpolation)
from hubo_trajectory.exceptions import PlanError
import numpy as np
import pytest

EXACT = 1e-12
RNG = np.random.default_rng(3)


def he(x):
    """H_0..H_5 written out (probabilists' Hermite), shape (n, 6)."""
    x = np.asarray(x, dtype=float)
    return np.stack([np.ones_like(x), x, x ** 2 - 1, x ** 3 - 3 * x,
                     x ** 4 - 6 * x ** 2 + 3, x ** 5 - 10 * x ** 3 + 15 * x], axis=-1)


def he_prime(x):
    x = np.asarray(x, dtype=float)
    return np.stack([np.zeros_like(x), np.ones_like(x), 2 * x, 3 * x ** 2 - 3,
                     4 * x ** 3 - 12 * x, 5 * x ** 4 - 30 * x ** 2 + 15], axis=-1)


def test_basis_matches_written_out_polynomials():
    x = np.linspace(-2.0, 2.0, 41)
    assert np.allclose(hermite_basis(x, 5), he(x), atol=EXACT)
    assert np.allclose(hermite_basis(x, 5, 1), he_prime(x), atol=1e-11)
    h = 1e-5
    assert np.allclose(hermite_basis(x, 5, 2),
                       (he_prime(x + h) - he_prime(x - h)) / (2 * h), atol=1e-6)


def test_basis_is_rodrigues_formula():
    # Differentiating H_n(x) = (-1)^n e^{x^2/2} d^n/dx^n e^{-x^2/2} once more gives
    # H_{n+1} = x H_n - H_n' (with H_0 = 1): the basis must satisfy it.
    x = np.linspace(-1.5, 1.5, 13)
    v, d = hermite_basis(x, 5), hermite_basis(x, 5, 1)
    for n in range(5):
        assert np.allclose(v[:, n + 1], x * v[:, n] - d[:, n], atol=EXACT)


def test_worked_example():
    a = hermite_coefficients(0.0, 1.0, 2.0)
    assert a[:, 0].tolist() == pytest.approx([3.0, -6.0, 3.0, -2.0], abs=EXACT)
    q, qd, qdd = hermite_evaluate(a, 2.0, [1.0])
    assert (q[0, 0], qd[0, 0], qdd[0, 0]) == pytest.approx((0.5, 0.75, 0.0), abs=EXACT)


def test_coefficients_solve_the_four_boundary_conditions():
    theta0, thetaf = RNG.uniform(-1, 1, 12), RNG.uniform(-1, 1, 12)
    tf = 1.7
    a = hermite_coefficients(theta0, thetaf, tf)
    assert a.shape == (4, 12)
    # theta(t) = sum a_k H_k(t / tf): theta(0), theta(tf), theta'(0) tf, theta'(tf) tf.
    assert np.allclose(he(0.0)[:4] @ a, theta0, atol=EXACT)
    assert np.allclose(he(1.0)[:4] @ a, thetaf, atol=EXACT)
    assert np.allclose(he_prime(0.0)[:4] @ a, 0.0, atol=EXACT)
    assert np.allclose(he_prime(1.0)[:4] @ a, 0.0, atol=EXACT)


def test_cubic_equals_standard_blend():
    theta0, thetaf = RNG.uniform(-1, 1, 12), RNG.uniform(-1, 1, 12)
    tf = 2.3
    t = np.linspace(0.0, tf, 101)
    q, qd, qdd = hermite_evaluate(hermite_coefficients(theta0, thetaf, tf), tf, t)
    s = (t / tf)[:, None]
    delta = thetaf - theta0
    assert q.shape == qd.shape == qdd.shape == (101, 12)
    assert np.allclose(q, theta0 + delta * (3 * s ** 2 - 2 * s ** 3), atol=EXACT)
    assert np.allclose(qd, delta * (6 * s - 6 * s ** 2) / tf, atol=EXACT)
    assert np.allclose(qdd, delta * (6 - 12 * s) / tf ** 2, atol=EXACT)


def test_quintic_equals_minimum_jerk_blend():
    theta0, thetaf, tf = -0.4, 0.9, 1.25
    t = np.linspace(0.0, tf, 51)
    a = hermite_coefficients(theta0, thetaf, tf, interpolation=Interpolation.QUINTIC)
    assert a.shape == (6, 1)
    q, qd, qdd = hermite_evaluate(a, tf, t)
    s = t / tf
    delta = thetaf - theta0
    assert np.allclose(q[:, 0], theta0 + delta * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5),
                       atol=EXACT)
    assert np.allclose(qd[:, 0], delta * (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / tf,
                       atol=EXACT)
    assert abs(qdd[0, 0]) < EXACT and abs(qdd[-1, 0]) < EXACT


@pytest.mark.parametrize('interp', list(Interpolation))
def test_non_zero_end_conditions_and_finite_differences(interp):
    v0, vf, acc0, accf = 0.8, -0.3, 2.0, -1.0
    tf = 0.9
    a = hermite_coefficients(0.2, -0.5, tf, v0, vf, acc0, accf, interp)
    q, qd, qdd = hermite_evaluate(a, tf, [0.0, tf])
    assert q[:, 0] == pytest.approx([0.2, -0.5], abs=EXACT)
    assert qd[:, 0] == pytest.approx([v0, vf], abs=1e-11)
    if interp is Interpolation.QUINTIC:
        assert qdd[:, 0] == pytest.approx([acc0, accf], abs=1e-10)
    t = np.linspace(0.1, 0.8, 8)
    h = 1e-6
    qp, qm = hermite_evaluate(a, tf, t + h)[0], hermite_evaluate(a, tf, t - h)[0]
    _, qd, qdd = hermite_evaluate(a, tf, t)
    assert np.allclose((qp - qm) / (2 * h), qd, atol=1e-7)
    vp, vm = hermite_evaluate(a, tf, t + h)[1], hermite_evaluate(a, tf, t - h)[1]
    assert np.allclose((vp - vm) / (2 * h), qdd, atol=1e-6)


def test_holds_before_start_and_after_end():
    a = hermite_coefficients([0.1, 0.2], [0.5, -0.4], 1.0, v0=[1.0, 1.0])
    q, qd, qdd = hermite_evaluate(a, 1.0, [-0.5, 1.5])
    assert np.allclose(q, [[0.1, 0.2], [0.5, -0.4]], atol=EXACT)
    assert np.all(qd == 0.0) and np.all(qdd == 0.0)


def test_bad_inputs():
    with pytest.raises(PlanError, match='duration'):
        hermite_coefficients(0.0, 1.0, 0.0)
    with pytest.raises(PlanError, match='duration'):
        hermite_coefficients(0.0, 1.0, float('nan'))
    with pytest.raises(PlanError, match='interpolation'):
        Interpolation.parse('linear')
    assert Interpolation.parse('Cubic') is Interpolation.CUBIC


def test_power_form_is_the_same_polynomial():
    a = hermite_coefficients(RNG.uniform(-1, 1, 5), RNG.uniform(-1, 1, 5), 0.7, v0=0.3,
                             interpolation=Interpolation.QUINTIC)
    x = np.linspace(0.0, 1.0, 17)
    assert np.allclose(np.polynomial.polynomial.polyval(x, hermite_to_power(a)).T,
                       hermite_basis(x, 5) @ a, atol=EXACT)
