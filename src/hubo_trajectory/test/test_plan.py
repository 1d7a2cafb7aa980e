"""Plan sampling, looping, published time grid and the limit/NaN check."""

from hubo_trajectory.exceptions import JointLimitError, PlanError
from hubo_trajectory.plan import HermiteSegment, Plan, SPLINE_PCHIP, SplineSegment
import numpy as np
import pytest

NAMES = ('a', 'b')
EXACT = 1e-12


def two_segment_plan(loop=False):
    up = HermiteSegment.between([0.0, 0.0], [1.0, -1.0], 2.0, label='up')
    down = HermiteSegment.between([1.0, -1.0], [0.0, 0.0], 1.0, label='down')
    return Plan(NAMES, [up, down], name='test', loop=loop)


def test_sample_is_vectorised_and_matches_segments():
    plan = two_segment_plan()
    s = plan.sample([0.0, 1.0, 2.0, 2.5, 3.0])
    assert s.q.shape == (5, 2)
    assert s.q[:, 0] == pytest.approx([0.0, 0.5, 1.0, 0.5, 0.0], abs=EXACT)
    assert s.q[:, 1] == pytest.approx([0.0, -0.5, -1.0, -0.5, 0.0], abs=EXACT)
    assert s.qd[2] == pytest.approx([0.0, 0.0], abs=EXACT)
    # mid-point velocity of the 1 s segment: 1.5 * delta / t_f
    assert s.qd[3] == pytest.approx([-1.5, 1.5], abs=EXACT)


def test_holds_outside_without_loop():
    plan = two_segment_plan()
    s = plan.sample([-1.0, 10.0])
    assert np.all(s.q == 0.0) and np.all(s.qd == 0.0) and np.all(s.qdd == 0.0)


def test_loop_maps_time_periodically():
    plan = two_segment_plan(loop=True)
    t = np.array([0.3, 1.7, 2.2, 2.9])
    for k in (1, 2, 5):
        assert np.allclose(plan.sample(t + k * plan.loop_period).q, plan.sample(t).q, atol=1e-9)
    assert plan.pass_index(2.9) == 0 and plan.pass_index(3.1) == 1 and plan.pass_index(6.5) == 2


def test_loop_from_skips_the_blend():
    blend = HermiteSegment.between([0.5, 0.5], [0.0, 0.0], 1.0, label='blend')
    body = two_segment_plan().segments
    plan = Plan(NAMES, [blend, *body], loop=True, loop_from=1)
    assert plan.loop_start == 1.0 and plan.loop_period == 3.0
    assert np.allclose(plan.sample(4.0 + 0.5).q, plan.sample(1.0 + 0.5).q, atol=1e-12)
    body_plan = plan.body()
    assert body_plan.duration == 3.0
    assert np.allclose(body_plan.sample(0.7).q, plan.sample(1.7).q, atol=EXACT)


def test_loop_refused_when_not_closed():
    up = HermiteSegment.between([0.0, 0.0], [1.0, 1.0], 1.0)
    with pytest.raises(PlanError, match='cannot loop'):
        Plan(NAMES, [up], name='open', loop=True)


def test_times_include_boundaries_and_knots():
    spline = SplineSegment(np.array([0.0, 0.013, 0.5]), np.zeros((3, 2)))
    plan = Plan(NAMES, [two_segment_plan().segments[0], spline])
    times = plan.times(0.1)
    assert times[0] == 0.0 and times[-1] == pytest.approx(2.5)
    for t in (2.0, 2.013, 2.5, 0.1, 1.9):
        assert np.min(np.abs(times - t)) < 1e-9
    assert np.all(np.diff(times) > 0)
    with pytest.raises(PlanError):
        plan.times(0.0)


def test_check_refuses_limits_and_nan_with_reason():
    plan = two_segment_plan()
    plan.check(np.array([-0.1, -1.1]), np.array([1.1, 0.1]), 0.01)
    with pytest.raises(JointLimitError, match=r"'a' reaches|a reaches"):
        plan.check(np.array([-0.1, -1.1]), np.array([0.9, 0.1]), 0.01)
    nan = Plan(NAMES, [HermiteSegment.between([0.0, np.nan], [0.0, 0.0], 1.0)], name='nan')
    with pytest.raises(PlanError, match='non-finite'):
        nan.check(np.array([-1.0, -1.0]), np.array([1.0, 1.0]), 0.1)


@pytest.mark.parametrize('method', ['spline', SPLINE_PCHIP])
def test_spline_segment_interpolates_with_zero_end_velocity(method):
    times = np.linspace(0.0, 1.0, 11)
    path = np.stack([np.sin(times) ** 2, np.minimum(times, 0.5)], axis=1)
    seg = SplineSegment(times, path, method=method)
    q, qd, _ = seg.evaluate(times)
    assert np.allclose(q, path, atol=EXACT)
    assert np.allclose(qd[[0, -1]], 0.0, atol=EXACT)
    if method == SPLINE_PCHIP:  # never above the flat 0.5 part
        assert seg.evaluate(np.linspace(0, 1, 1001))[0][:, 1].max() <= 0.5 + EXACT
    with pytest.raises(PlanError):
        SplineSegment(np.array([0.0, 0.0, 1.0]), np.zeros((3, 2)))


def test_player_uses_the_plan_started_by_each_stamp():
    from hubo_trajectory.player import Player
    first = two_segment_plan()
    second = Plan(NAMES, [HermiteSegment.between([1.0, 1.0], [1.0, 1.0], 1.0)])
    player = Player(2)
    assert player.state_at(0).q.tolist() == [0.0, 0.0]
    player.start(first, 1_000_000_000)
    player.start(second, 2_000_000_000)
    assert np.allclose(player.state_at(1_500_000_000).q, first.sample(0.5).q[0], atol=EXACT)
    assert np.allclose(player.state_at(2_500_000_000).q, [1.0, 1.0], atol=EXACT)
    looping = two_segment_plan(loop=True)
    player.start(looping, 0)
    assert player.new_pass(2_900_000_000) is None
    assert player.new_pass(3_100_000_000) == 3_000_000_000
    assert player.new_pass(3_200_000_000) is None
