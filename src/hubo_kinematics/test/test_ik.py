"""Inverse kinematics: round trips, the report's demonstration, limits, bad input."""

from hubo_description import registry
from hubo_description.model import load_model
from hubo_kinematics import ik
from hubo_kinematics.exceptions import IKTimeout, InvalidRequest, UnreachableTarget
from hubo_kinematics.kinematics import foot_position, position_jacobian
from hubo_kinematics.workspace import sample_workspace
import numpy as np
import pytest

LEGS = registry.LEGS
TOL = 1e-6
DEMO_START = np.array([-0.125, 0.23, -1.21])   # report section C, right leg, dh_base [m]
DEMO_GOAL = np.array([-0.5, -0.6, -0.5])


def random_targets(leg, n, seed):
    return sample_workspace(leg, n, np.random.default_rng(seed), return_q=True)


@pytest.mark.parametrize('leg', LEGS)
def test_round_trip_random_in_limit_targets(leg):
    model_leg = load_model().leg(leg)
    targets, _ = random_targets(leg, 300, 10)
    for target in targets:
        res = ik.solve_ik(leg, target, tol=TOL)
        assert res.success and res.method == 'robust'
        assert np.linalg.norm(foot_position(leg, res.q) - target) < TOL
        assert res.position_error == pytest.approx(
            np.linalg.norm(foot_position(leg, res.q) - target), abs=1e-15)
        assert model_leg.within_limits(res.q) and res.within_limits
        assert np.all(model_leg.within_limits(res.path))
        np.testing.assert_array_equal(res.path[0], ik.default_seed())
        np.testing.assert_array_equal(res.path[-1], res.q)
        assert res.time.shape == (len(res.path),) and np.all(np.diff(res.time) > 0)


@pytest.mark.parametrize('leg', LEGS)
def test_round_trip_from_random_seeds(leg):
    targets, qs = random_targets(leg, 100, 11)
    seeds = np.roll(qs, 1, axis=0)
    for target, seed in zip(targets, seeds):
        res = ik.solve_ik(leg, target, seed=seed, tol=1e-9)
        assert res.position_error < 1e-9 and res.within_limits
        np.testing.assert_array_equal(res.path[0], seed)


def test_stays_at_the_seed_when_the_seed_already_solves():
    q = np.array([0.1, -0.2, -0.4, 0.9, -0.3, 0.1])
    res = ik.solve_ik('right', foot_position('right', q), seed=q)
    assert res.iterations == 0
    np.testing.assert_array_equal(res.q, q)


def test_secondary_objective_keeps_the_solution_near_the_seed():
    # A small target move from a seed: the solution moves little in joint space.
    q = np.array([0.2, -0.3, -0.5, 1.0, -0.4, 0.1])
    target = foot_position('left', q) + [0.01, -0.01, 0.01]
    res = ik.solve_ik('left', target, seed=q)
    assert np.max(np.abs(res.q - q)) < 0.1
    assert res.restarts == 0


def test_reproducible_with_the_same_rng_seed():
    target = np.array([0.3, 0.2, 0.3])  # above the hip: needs restarts
    a = ik.solve_ik('left', target, rng=5)
    b = ik.solve_ik('left', target, rng=5)
    np.testing.assert_array_equal(a.q, b.q)


def test_docstring_example():
    q = np.array([0.1, -0.2, -0.4, 0.9, -0.3, 0.1])
    res = ik.solve_ik('right', foot_position('right', q))
    assert res.position_error < 1e-6 and res.within_limits


def demo_start_configuration():
    start = ik.solve_ik('right', DEMO_START)
    assert start.position_error < TOL and start.within_limits
    return start.q


def test_paper_method_on_the_report_demo():
    # The start configuration q0 at P0 is found by the robust IK first (the report gives P0 only).
    q0 = demo_start_configuration()
    res = ik.solve_ik('right', DEMO_GOAL, seed=q0, method='paper', paper_steps=1000)
    assert res.method == 'paper' and res.iterations == 1000
    assert res.path.shape == (1001, 6)
    np.testing.assert_array_equal(res.path[0], q0)
    np.testing.assert_allclose(res.time[[0, -1]], [0.0, 1.0])
    # Honest figures: open loop ends about 1.1 mm off, and the hip pitch leaves its limit.
    assert res.position_error == pytest.approx(
        np.linalg.norm(foot_position('right', res.q) - DEMO_GOAL), abs=1e-15)
    assert 1e-4 < res.position_error < 3e-3
    assert not res.within_limits and not res.success
    # Error shrinks about linearly with the step count (first-order Euler drift).
    coarse = ik.solve_ik('right', DEMO_GOAL, seed=q0, method='paper', paper_steps=100)
    assert coarse.position_error == pytest.approx(10 * res.position_error, rel=0.1)


def test_paper_path_follows_the_straight_line_to_first_order():
    q0 = demo_start_configuration()
    res = ik.solve_ik('right', DEMO_GOAL, seed=q0, method='paper', paper_steps=200)
    p = foot_position('right', res.path)
    s = res.time[:, None] / res.time[-1]
    line = (1 - s) * foot_position('right', q0) + s * DEMO_GOAL
    assert np.max(np.linalg.norm(p - line, axis=1)) < 0.02


def test_robust_solves_the_demo_inside_the_limits():
    q0 = demo_start_configuration()
    res = ik.solve_ik('right', DEMO_GOAL, seed=q0)
    assert res.position_error < TOL and res.within_limits


@pytest.mark.parametrize('method', ['robust', 'paper'])
@pytest.mark.parametrize('target', [[0.0, 0.0, -3.0], [2.0, 0.0, 0.0], [1e10, 0.0, 0.0],
                                    [1e300, -1e300, 0.0]])
def test_unreachable_far_targets(target, method):
    # Both methods refuse a target beyond the leg's length (huge ones without overflow).
    with pytest.raises(UnreachableTarget, match='out of reach') as info:
        ik.solve_ik('right', target, method=method)
    assert info.value.position_error > 0.5


def test_unreachable_inside_the_sphere_but_not_within_limits():
    # Straight up from the hip at full reach needs the hip pitch beyond its limits.
    target = np.array([-0.125, 0.0, 1.2])
    with pytest.raises(UnreachableTarget, match='not reachable inside the joint limits') as info:
        ik.solve_ik('right', target, max_iterations=400)
    assert info.value.position_error > 1e-3
    best = info.value.result
    assert best is not None and best.within_limits and not best.success
    # The reported best configuration is the path's end and really is that far away.
    np.testing.assert_array_equal(best.path[-1], best.q)
    assert np.linalg.norm(foot_position('right', best.q) - target) == pytest.approx(
        info.value.position_error, abs=1e-15)


def test_timeout():
    with pytest.raises(IKTimeout, match='timeout') as info:
        ik.solve_ik('right', [-0.125, 0.0, 1.2], timeout=1e-3, max_iterations=10 ** 9)
    # Running out of time says nothing about reachability.
    assert not isinstance(info.value, UnreachableTarget)
    assert info.value.position_error > 0.0 and info.value.result is not None


def test_timeout_follows_the_callers_clock():
    """The budget is counted on the clock passed in: 1 s per reading runs out at once."""
    ticks = iter(range(10 ** 6))
    with pytest.raises(IKTimeout):
        ik.solve_ik('right', [-0.125, 0.0, 1.2], timeout=5.0, max_iterations=10 ** 9,
                    clock=lambda: float(next(ticks)))
    frozen = ik.solve_ik('right', [-0.125, 0.2, -1.2], clock=lambda: 7.0)
    assert frozen.success and frozen.solve_time == 0.0


@pytest.mark.parametrize('kwargs, match', [
    ({'leg': 'middle'}, 'unknown leg'),
    ({'target_dh': [0.0, 0.0]}, '3 values'),
    ({'target_dh': [0.0, np.nan, -1.0]}, 'NaN'),
    ({'target_dh': [0.0, np.inf, -1.0]}, 'NaN'),
    ({'seed': np.zeros(5)}, '6 joint values'),
    ({'seed': [0, 0, 0, np.nan, 0, 0]}, 'NaN'),
    ({'seed': [0, 0, 0, -0.1, 0, 0]}, 'seed outside the joint limits: r_knee_pitch'),
    ({'method': 'magic'}, 'unknown method'),
    ({'tol': 0.0}, 'tol'),
    ({'timeout': -1.0}, 'timeout'),
    ({'max_iterations': 0}, 'max_iterations'),
    ({'method': 'paper', 'paper_steps': 0}, 'paper_steps'),
])
def test_bad_input(kwargs, match):
    args = {'leg': 'right', 'target_dh': [-0.1, -0.1, -1.1]}
    args.update(kwargs)
    with pytest.raises(InvalidRequest, match=match):
        ik.solve_ik(**args)


def test_seed_limits_are_the_legs_own():
    # +70 deg hip yaw is outside the right leg's [-77, 60] but inside the left's [-60, 77].
    seed = np.deg2rad([70.0, 0, -20, 40, -20, 0])
    ik.solve_ik('left', [0.125, 0.0, -1.1], seed=seed)
    with pytest.raises(InvalidRequest, match='r_hip_yaw'):
        ik.solve_ik('right', [-0.125, 0.0, -1.1], seed=seed)


def test_sample_workspace_shapes_and_limits():
    p, q = sample_workspace('left', 1000, np.random.default_rng(0), return_q=True)
    assert p.shape == (1000, 3) and q.shape == (1000, 6)
    assert np.all(load_model().leg('left').within_limits(q))
    np.testing.assert_allclose(p, foot_position('left', q))
    # The foot never gets farther from its hip than the leg length (1.277 m).
    assert np.max(np.linalg.norm(p - [0.125, 0, 0], axis=1)) <= 1.277 + 1e-12


def test_plot_workspace(tmp_path):
    from hubo_kinematics.workspace import plot_workspace
    out = plot_workspace(tmp_path / 'ws.png', n=500)
    assert out.stat().st_size > 1000
    assert out.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def paper_reference(leg, target, q0, steps, duration=1.0):
    """Run the report's loop literally, with numpy's SVD pinv (slow, for comparison)."""
    q = np.array(q0, dtype=float)
    pdot = (np.asarray(target) - foot_position(leg, q)) / duration
    for _ in range(steps):
        q = q + duration / steps * (np.linalg.pinv(position_jacobian(leg, q)) @ pdot)
    return q


@pytest.mark.parametrize('steps', [10, 1000])
def test_paper_method_equals_the_literal_pinv_loop(steps):
    q0 = demo_start_configuration()
    res = ik.solve_ik('right', DEMO_GOAL, seed=q0, method='paper', paper_steps=steps)
    np.testing.assert_allclose(res.q, paper_reference('right', DEMO_GOAL, q0, steps), atol=1e-9)
    # From the straight-knee singular pose (rank-2 Jacobian) it takes numpy's pinv branch.
    target = [0.125, 0.1, -1.1]
    res = ik.solve_ik('left', target, seed=np.zeros(6), method='paper', paper_steps=steps)
    np.testing.assert_allclose(res.q, paper_reference('left', target, np.zeros(6), steps),
                               atol=1e-9)
