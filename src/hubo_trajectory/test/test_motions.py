"""The motions stand/swing/kick/walk: continuity, limits, the kick line, errors, speed, blend."""

from hubo_description import registry
from hubo_description.frames import point_to_dh_base
from hubo_description.model import load_model
from hubo_kinematics.kinematics import foot_position
from hubo_trajectory.exceptions import JointLimitError, PlanError, UnknownMotion
from hubo_trajectory.motions import joint_limits, JointState, kick_line, plan_motion
from hubo_trajectory.settings import default_settings
import numpy as np
import pytest

MODEL = load_model()
LOWER, UPPER = joint_limits(MODEL)
CONT_TOL = 1e-9     # [rad], [rad/s] at segment boundaries
LINE_TOL = 1e-6     # [m] foot-tip distance from the kick line
INTERPS = ('cubic', 'quintic')


def boundary_states(plan):
    """(end state of segment i, start state of segment i + 1) for every boundary, + loop."""
    pairs = []
    for a, b in zip(plan.segments[:-1], plan.segments[1:]):
        pairs.append((a.evaluate([a.duration]), b.evaluate([0.0])))
    if plan.loop:
        last, first = plan.segments[-1], plan.segments[plan.loop_from]
        pairs.append((last.evaluate([last.duration]), first.evaluate([0.0])))
    return pairs


def assert_continuous(plan, acceleration=False):
    for end, start in boundary_states(plan):
        assert np.max(np.abs(end[0] - start[0])) < CONT_TOL
        assert np.max(np.abs(end[1] - start[1])) < CONT_TOL
        if acceleration:
            assert np.max(np.abs(end[2] - start[2])) < 1e-7
    # And through the sampling API, just around each boundary (and one loop period later).
    eps = 1e-7
    for t in plan.boundaries[1:-1]:
        before, after = plan.sample([t - eps, t + eps]).q
        assert np.max(np.abs(after - before)) < 1e-5


@pytest.mark.parametrize('interp', INTERPS)
@pytest.mark.parametrize('name', registry.MOTIONS)
def test_every_motion_is_continuous_and_inside_limits(name, interp):
    current = JointState(np.full(12, 0.05), np.zeros(12), np.zeros(12))
    plan = plan_motion(name, {'interpolation': interp}, current=current, loop=True)
    assert plan.joint_names == MODEL.joint_names
    assert_continuous(plan, acceleration=False)
    s = plan.sample(np.linspace(-0.5, 2.5 * plan.duration, 4001))
    assert np.all(np.isfinite(s.q)) and np.all(np.isfinite(s.qd))
    assert np.all(s.q >= LOWER) and np.all(s.q <= UPPER)
    # the body starts and ends at rest in the same pose
    ends = plan.body().sample([0.0, plan.body().duration])
    assert np.allclose(ends.q[0], ends.q[1], atol=CONT_TOL)
    assert np.allclose(ends.qd, 0.0, atol=CONT_TOL)
    # the blend starts exactly at the current state
    assert np.allclose(plan.sample(0.0).q[0], current.q, atol=CONT_TOL)


def test_stand_is_all_zero_held():
    plan = plan_motion('stand', {'stand.duration': 3.0})
    s = plan.sample(np.linspace(0, 3.0, 31))
    assert plan.duration == 3.0
    assert np.all(s.q == 0.0) and np.all(s.qd == 0.0)


def test_swing_reaches_the_target_and_returns():
    target = np.radians([10.0, 5.0, -30.0, 40.0, -10.0, 0.0])
    settings = {'swing.legs': 'left', 'swing.target_left': target.tolist(),
                'swing.duration': 1.0, 'swing.hold': 0.5}
    plan = plan_motion('swing', settings)
    s = plan.sample([0.0, 1.0, 1.25, 1.5, 2.5])
    assert np.allclose(s.q[1, :6], target, atol=1e-12) and np.allclose(s.q[1, 6:], 0.0)
    assert np.allclose(s.q[2, :6], target, atol=1e-12)
    assert np.allclose(s.q[[0, 4]], 0.0, atol=1e-12)
    assert plan.duration == pytest.approx(2.5)
    both = plan_motion('swing', {'swing.legs': 'both'})
    defaults = default_settings()
    peak = both.sample(defaults['swing.duration']).q[0]
    assert np.allclose(peak[:6], defaults['swing.target_left'], atol=1e-12)
    assert np.allclose(peak[6:], defaults['swing.target_right'], atol=1e-12)


def test_swing_target_outside_limits_is_refused_not_clipped():
    bad = [0.0, 0.0, 0.0, -0.2, 0.0, 0.0]  # knee below 0
    with pytest.raises(PlanError, match='l_knee_pitch'):
        plan_motion('swing', {'swing.legs': 'left', 'swing.target_left': bad})


def line_distance(points, p0, p1):
    u = (p1 - p0) / np.linalg.norm(p1 - p0)
    d = points - p0
    along = d @ u
    return np.linalg.norm(d - np.outer(along, u), axis=1), along


@pytest.mark.parametrize('interp', INTERPS)
def test_kick_foot_path_is_the_straight_line(interp):
    settings = dict(default_settings(), interpolation=interp)
    leg, p0, p1 = kick_line(MODEL, settings)
    plan = plan_motion('kick', settings)
    table = plan.tabulate(settings['plan_dt'])  # the published points
    cols = [MODEL.joint_names.index(n) for n in leg.joint_names]
    line_segments = [i for i, seg in enumerate(plan.segments) if seg.label in ('kick out',
                                                                               'kick back')]
    assert len(line_segments) == 2
    for i in line_segments:
        t0, t1 = plan.starts[i], plan.starts[i] + plan.segments[i].duration
        on = (table.t >= t0) & (table.t <= t1)
        assert on.sum() > 100
        feet = foot_position(leg, table.q[on][:, cols])
        dist, along = line_distance(feet, p0, p1)
        assert dist.max() < LINE_TOL
        length = np.linalg.norm(p1 - p0)
        assert along.min() > -LINE_TOL and along.max() < length + LINE_TOL
        # out: monotone toward the target; back: monotone toward the start
        step = np.diff(along) * (1 if plan.segments[i].label == 'kick out' else -1)
        assert np.all(step > -LINE_TOL)
    # the foot reaches the target, the other leg stands
    hold = next(i for i, seg in enumerate(plan.segments) if seg.label == 'kick hold')
    q_hold = plan.sample(plan.starts[hold]).q[0]
    assert np.linalg.norm(foot_position(leg, q_hold[cols]) - p1) < LINE_TOL
    other = [j for j in range(12) if j not in cols]
    assert np.all(plan.sample(np.linspace(0, plan.duration, 200)).q[:, other] == 0.0)


def test_kick_report_demo_line_in_dh_base():
    # Report section C / Fig. 5: right foot from (-0.125, 0.23, -1.21) to (-0.5, -0.6, -0.5),
    # frame 0. The IK solutions rest on the hip pitch limit: the PCHIP fallback keeps the
    # plan inside the limits; at the IK samples the foot is on the line.
    settings = dict(default_settings(), **{'kick.frame': 'dh_base',
                                           'kick.start': [-0.125, 0.23, -1.21],
                                           'kick.target': [-0.5, -0.6, -0.5]})
    leg, p0, p1 = kick_line(MODEL, settings)
    plan = plan_motion('kick', settings)
    out = next(seg for seg in plan.segments if seg.label == 'kick out')
    feet = foot_position(leg, out.evaluate(out.knots)[0][:, 6:])
    assert line_distance(feet, p0, p1)[0].max() < LINE_TOL
    assert np.allclose(feet[[0, -1]], [p0, p1], atol=LINE_TOL)
    between = foot_position(leg, out.evaluate(np.linspace(0, out.duration, 2001))[0][:, 6:])
    assert line_distance(between, p0, p1)[0].max() < 3e-3


def test_kick_frames_agree():
    base = default_settings()
    dh = dict(base, **{'kick.frame': 'dh_base',
                       'kick.start': point_to_dh_base(base['kick.start'], 'base_link').tolist(),
                       'kick.target': point_to_dh_base(base['kick.target'],
                                                       'base_link').tolist()})
    a, b = plan_motion('kick', base), plan_motion('kick', dh)
    t = np.linspace(0, a.duration, 301)
    assert np.allclose(a.sample(t).q, b.sample(t).q, atol=1e-9)


@pytest.mark.parametrize('target, reason', [
    ([2.0, 0.0, 0.0], 'unreachable'),
    ([0.45, -0.125, -0.3], 'jumps|unreachable|limit'),
])
def test_kick_unreachable_is_refused(target, reason):
    with pytest.raises(PlanError, match=reason):
        plan_motion('kick', {'kick.target': target})


def test_speed_scales_time_only():
    slow, fast = plan_motion('walk'), plan_motion('walk', speed=2.0)
    assert fast.duration == pytest.approx(slow.duration / 2.0)
    t = np.linspace(0, slow.duration, 97)
    a, b = slow.sample(t), fast.sample(t / 2.0)
    assert np.allclose(a.q, b.q, atol=1e-12)
    assert np.allclose(2.0 * a.qd, b.qd, atol=1e-12)
    assert np.allclose(4.0 * a.qdd, b.qdd, atol=1e-10)


@pytest.mark.parametrize('speed', [0.0, -1.0, float('nan'), float('inf'), '1', True])
def test_bad_speed_is_refused(speed):
    with pytest.raises(PlanError, match='speed'):
        plan_motion('stand', speed=speed)


def test_unknown_motion_and_bad_setting():
    with pytest.raises(UnknownMotion, match='jump'):
        plan_motion('jump')
    with pytest.raises(PlanError, match='stand.duration'):
        plan_motion('stand', {'stand.duration': -1.0})
    with pytest.raises(PlanError, match='plan points'):
        plan_motion('stand', {'stand.duration': 3000.0})
    assert plan_motion('stand', {'stand.duration': 3000.0, 'plan_dt': 0.05}).duration == 3000.0
    with pytest.raises(PlanError, match='swing.target_left'):
        plan_motion('swing', {'swing.target_left': [0.0, float('nan'), 0, 0, 0, 0]})


@pytest.mark.parametrize('interp', INTERPS)
def test_switching_mid_motion_blends_from_position_and_velocity(interp):
    walk = plan_motion('walk', {'interpolation': interp}, loop=True)
    t_switch = walk.starts[2] + 0.37 * walk.segments[2].duration  # mid-transition, moving
    s = walk.sample(t_switch)
    current = JointState(s.q[0], s.qd[0], s.qdd[0])
    assert np.max(np.abs(current.qd)) > 0.1
    kick = plan_motion('kick', {'interpolation': interp}, current=current)
    start = kick.sample(0.0)
    assert np.allclose(start.q[0], current.q, atol=1e-12)
    assert np.allclose(start.qd[0], current.qd, atol=1e-10)
    if interp == 'quintic':
        assert np.allclose(start.qdd[0], current.qdd, atol=1e-8)
    assert kick.segments[0].label == 'blend'
    # no blend when already resting at the start
    assert plan_motion('stand', current=JointState.rest(np.zeros(12))).segments[0].label == 'stand'


def test_blend_that_would_leave_limits_is_shortened_or_refused():
    q = UPPER - 0.03  # near the upper limits, moving toward them at 0.5 rad/s
    toward = JointState(q, np.full(12, 0.5), np.zeros(12))
    plan = plan_motion('stand', {'blend_duration': 1.0}, current=toward)
    assert plan.segments[0].duration < 1.0  # retried shorter, still inside the limits
    hopeless = JointState(UPPER.copy(), np.full(12, 0.5), np.zeros(12))  # at the limits, moving on
    with pytest.raises(PlanError, match='blend'):
        plan_motion('stand', current=hopeless)


@pytest.mark.parametrize('interp', ['cubic', 'quintic'])
def test_a_fast_approach_to_a_limit_brakes_first_then_blends(interp):
    # A knee returning toward 0 (its lower limit) fast: every direct blend to the swing start
    # (knee 0) would overshoot below 0, so the plan brakes to rest inside the limits first.
    q = np.zeros(12)
    qd = np.zeros(12)
    knees = [3, 9]
    q[knees], qd[knees] = 0.01, -1.0
    q[2] = 0.3                   # a left hip pitch away from the start: a blend after the brake
    current = JointState(q, qd, np.zeros(12))
    plan = plan_motion('swing', {'interpolation': interp, 'blend_duration': 1.0},
                       current=current)
    assert [seg.label for seg in plan.segments[:2]] == ['brake', 'blend']
    start = plan.sample(0.0)
    assert np.allclose(start.q[0], q, atol=1e-12) and np.allclose(start.qd[0], qd, atol=1e-12)
    samples = plan.sample(np.linspace(0.0, plan.duration, 4001))
    assert np.all(samples.q >= LOWER - 1e-12) and np.all(samples.q <= UPPER + 1e-12)
    # The brake stops the knees without passing the limit: monotonic, at rest at its end.
    brake = plan.segments[0]
    q_end, qd_end, _ = brake.evaluate([brake.duration])
    assert np.all(q_end[0][knees] >= -1e-12) and np.allclose(qd_end, 0.0, atol=1e-12)


def test_plans_are_checked_against_limits():
    with pytest.raises((JointLimitError, PlanError)):
        plan_motion('swing', {'swing.target_right': [0.0, 0.0, -1.6, 0.0, 0.0, 0.0]})


@pytest.mark.parametrize('interp', INTERPS)
@pytest.mark.parametrize('name', registry.MOTIONS)
def test_scalar_fast_path_equals_vectorised_sampling(name, interp):
    current = JointState(np.full(12, 0.05), np.full(12, 0.1), np.zeros(12))
    plan = plan_motion(name, {'interpolation': interp}, current=current, loop=True)
    times = np.concatenate([np.linspace(-0.3, 2.7 * plan.duration, 523), plan.boundaries,
                            plan.boundaries + plan.loop_period])
    table = plan.sample(times)
    for k, t in enumerate(times):
        q, qd, qdd = plan.sample_one(float(t))
        assert np.allclose(q, table.q[k], atol=1e-12)
        assert np.allclose(qd, table.qd[k], atol=1e-10)
        assert np.allclose(qdd, table.qdd[k], atol=1e-8)
