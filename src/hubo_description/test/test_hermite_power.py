"""Cubic and quintic Hermite segments in the power basis, many segments at once."""

from hubo_description.hermite import (cubic_power_coefficients, hermite_coefficients,
                                      hermite_to_power, Interpolation, quintic_power_coefficients)
import numpy as np
import pytest

RNG = np.random.default_rng(7)
SEGMENTS, JOINTS = 9, 4


def _ends():
    """Durations (S, 1) [s] and end positions, velocities, accelerations (S, J) of S segments."""
    h = RNG.uniform(0.005, 2.0, (SEGMENTS, 1))
    p0, p1 = RNG.uniform(-1, 1, (2, SEGMENTS, JOINTS))
    v0, v1 = RNG.uniform(-3, 3, (2, SEGMENTS, JOINTS))
    a0, a1 = RNG.uniform(-30, 30, (2, SEGMENTS, JOINTS))
    return h, p0, v0, a0, p1, v1, a1


def _time_derivatives(c, h, s):
    """Position, velocity, acceleration of sum c_k s^k (c (m, S, J)) at s, in time units."""
    q = np.polynomial.polynomial.polyval(s, c)
    d1 = np.polynomial.polynomial.polyval(s, np.polynomial.polynomial.polyder(c))
    d2 = np.polynomial.polynomial.polyval(s, np.polynomial.polynomial.polyder(c, 2))
    return q, d1 / h, d2 / (h * h)


def test_quintic_meets_all_six_boundary_conditions_per_segment():
    h, p0, v0, a0, p1, v1, a1 = _ends()
    c = quintic_power_coefficients(h, p0, v0, a0, p1, v1, a1)
    assert c.shape == (6, SEGMENTS, JOINTS)
    for s, ends in ((0.0, (p0, v0, a0)), (1.0, (p1, v1, a1))):
        for got, expected in zip(_time_derivatives(c, h, s), ends):
            np.testing.assert_array_less(np.abs(got - expected), 1e-9 * (1 + np.abs(expected)))


def test_cubic_meets_its_four_boundary_conditions_per_segment():
    h, p0, v0, _, p1, v1, _ = _ends()
    c = cubic_power_coefficients(h, p0, v0, p1, v1)
    assert c.shape == (4, SEGMENTS, JOINTS)
    for s, ends in ((0.0, (p0, v0)), (1.0, (p1, v1))):
        for got, expected in zip(_time_derivatives(c, h, s), ends):
            np.testing.assert_array_less(np.abs(got - expected), 1e-12 * (1 + np.abs(expected)))


@pytest.mark.parametrize('interp', list(Interpolation))
def test_same_polynomial_as_the_hermite_basis(interp):
    h, p0, v0, a0, p1, v1, a1 = _ends()
    if interp is Interpolation.CUBIC:
        power = cubic_power_coefficients(h, p0, v0, p1, v1)
    else:
        power = quintic_power_coefficients(h, p0, v0, a0, p1, v1, a1)
    for k in range(SEGMENTS):
        a = hermite_coefficients(p0[k], p1[k], h[k, 0], v0[k], v1[k], a0[k], a1[k], interp)
        np.testing.assert_allclose(power[:, k], hermite_to_power(a), rtol=0, atol=1e-12)


def test_quintic_with_the_cubic_end_accelerations_is_that_cubic():
    h, p0, v0, _, p1, v1, _ = _ends()
    cubic = cubic_power_coefficients(h, p0, v0, p1, v1)
    _, _, cubic_acc0 = _time_derivatives(cubic, h, 0.0)
    _, _, cubic_acc1 = _time_derivatives(cubic, h, 1.0)
    quintic = quintic_power_coefficients(h, p0, v0, cubic_acc0, p1, v1, cubic_acc1)
    np.testing.assert_allclose(quintic[:4], cubic, rtol=0, atol=1e-12)
    np.testing.assert_allclose(quintic[4:], 0.0, rtol=0, atol=1e-12)


def test_scalars_and_broadcasting():
    assert cubic_power_coefficients(1.0, 0.0, 0.0, 1.0, 0.0).shape == (4,)
    c = quintic_power_coefficients(np.array([[0.5], [1.0]]), 0.0, 0.0, 0.0, np.ones((2, 3)),
                                   0.0, 0.0)
    assert c.shape == (6, 2, 3)
    np.testing.assert_allclose(c[:, 0, 0], [0.0, 0.0, 0.0, 10.0, -15.0, 6.0])  # minimum jerk
