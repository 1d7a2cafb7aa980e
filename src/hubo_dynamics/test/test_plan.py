"""Plan interpolation and matching of joint-state samples to a plan."""

import doctest

from hubo_description.errors import PlanError
from hubo_description.hermite import quintic_power_coefficients as quintic_coefficients
from hubo_dynamics import plan as plan_module
from hubo_dynamics.plan import Plan
import numpy as np
import pytest

T_SEG = 0.8


def _cubic_motion(n_joints=12, seed=0, n_poses=5):
    rng = np.random.default_rng(seed)
    poses = rng.uniform(-0.5, 0.5, (n_poses, n_joints))

    def state(t):
        k = min(int(t // T_SEG), n_poses - 2)
        s = (t - k * T_SEG) / T_SEG
        d = poses[k + 1] - poses[k]
        return (poses[k] + d * (3 * s * s - 2 * s ** 3), d * (6 * s - 6 * s * s) / T_SEG,
                d * (6 - 12 * s) / T_SEG ** 2)
    return state, (n_poses - 1) * T_SEG


def _plan_points(state, duration, step):
    times = np.arange(0.0, duration + step / 2, step)
    q, qd, qdd = (np.array(x) for x in zip(*(state(t) for t in times)))
    return times, q, qd, qdd


def test_docstring_examples():
    assert doctest.testmod(plan_module).failed == 0


def test_quintic_boundary_conditions():
    h, ends = 0.7, (0.2, -1.0, 3.0, 1.1, 0.4, -2.0)
    c = quintic_coefficients(h, *ends)
    s = np.polynomial.Polynomial(c)
    assert s(0) == pytest.approx(ends[0]) and s(1) == pytest.approx(ends[3])
    assert s.deriv()(0) / h == pytest.approx(ends[1])
    assert s.deriv()(1) / h == pytest.approx(ends[4])
    assert s.deriv(2)(0) / h ** 2 == pytest.approx(ends[2])
    assert s.deriv(2)(1) / h ** 2 == pytest.approx(ends[5])


@pytest.mark.parametrize('step', [T_SEG, T_SEG / 40])
def test_cubic_motion_reproduced_and_matched(step):
    state, duration = _cubic_motion()
    plan = Plan(*_plan_points(state, duration, step))
    for k, t in enumerate(np.arange(0.0013, duration, 0.0071)):
        q, qd, qdd = state(t)
        pq, pqd, pqdd = (x[0] for x in plan.state(t))
        np.testing.assert_allclose(np.concatenate([pq, pqd, pqdd]),
                                   np.concatenate([q, qd, qdd]), atol=1e-9)
        tm, acc = plan.match(q, qd, stamp=100.0 + t if k % 2 else None)
        assert tm == pytest.approx(t, abs=1e-8)
        np.testing.assert_allclose(acc, qdd, atol=1e-6)
        np.testing.assert_allclose(plan.state(tm)[0][0], q, atol=plan.position_tolerance)


def test_quintic_motion_reproduced():
    h = 0.5
    times = np.array([0.0, h, 2 * h])
    p = np.array([[0.0], [0.3], [1.0]])
    v = np.array([[0.0], [1.1], [0.0]])
    a = np.array([[0.0], [0.5], [0.0]])
    plan = Plan(times, p, v, a)
    coef = quintic_coefficients(h, p[0], v[0], a[0], p[1], v[1], a[1])
    s = 0.37
    expected = sum(c * s ** k for k, c in enumerate(coef))
    np.testing.assert_allclose(plan.state(s * h)[0][0], expected, atol=1e-12)


def test_stamp_time_first_and_holds():
    state, duration = _cubic_motion(seed=2)
    times, q, qd, qdd = _plan_points(state, duration, T_SEG / 8)
    plan = Plan(times, q, qd, qdd, start_stamp=500.0)
    t = 1.2345
    sq, sqd, sqdd = state(t)
    tm, acc = plan.match(sq, sqd, stamp=500.0 + t)
    assert tm == pytest.approx(t, abs=1e-12)
    np.testing.assert_allclose(acc, sqdd, atol=1e-9)
    # a stamp that does not fit (another stream) falls back to the state search
    tm, acc = plan.match(sq, sqd, stamp=7.0)
    assert tm == pytest.approx(t, abs=1e-8)
    # the pose held after the end (zero velocity): zero acceleration, by stamp or by state
    assert np.max(np.abs(qdd[-1])) > 0.1  # the cubic's one-sided end acceleration
    for stamp in (500.0 + duration + 2.0, None):
        tm, acc = plan.match(q[-1], np.zeros(12), stamp=stamp)
        assert tm is not None and tm >= duration
        np.testing.assert_array_equal(acc, np.zeros(12))
    # the start point keeps the motion's (right-sided) acceleration
    fresh = Plan(times, q, qd, qdd)
    tm, acc = fresh.match(q[0], qd[0])
    assert tm == pytest.approx(0.0)
    np.testing.assert_allclose(acc, qdd[0], atol=1e-9)


def test_non_matching_samples_and_holds():
    state, duration = _cubic_motion(seed=1)
    plan = Plan(*_plan_points(state, duration, T_SEG / 10))
    q, qd, _ = state(0.5)
    assert plan.match(q + 1e-3, qd) == (None, None)
    assert plan.match(q, qd + 1e-2) == (None, None)
    q_end, qd_end, qdd_end = plan.state(duration + 1.0)
    np.testing.assert_allclose(qd_end, 0.0)
    np.testing.assert_allclose(qdd_end, 0.0)


def test_bad_plans_raise():
    with pytest.raises(PlanError):
        Plan([0.0, 1.0], np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 2)))
    with pytest.raises(PlanError):
        Plan([0.0, 0.0], np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(PlanError):
        Plan([0.0, 1.0], np.full((2, 3), np.nan), np.zeros((2, 3)), np.zeros((2, 3)))
