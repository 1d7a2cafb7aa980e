"""
Issue 15: a foot on the ground at every 1 ms sample, from stand into the walk and back.

Fixed-base view (the hip frame does not move, the feet move in base_link). The ground is the one
of :func:`hubo_trajectory.gait.ground_contact`: at the first sample the lower sole's height;
after that it stays, except while both soles are on it and move by the same vector (a squat or
a rise: in the world both feet stay put and the pelvis moves), when it goes with them. Each test
also checks that this ground is the designed one: stand's (q = 0) in stand, swing and kick,
stand's + walk.crouch in the walk's loop.
"""

from hubo_description import registry
from hubo_description.model import load_model
from hubo_kinematics.kinematics import forward_kinematics
from hubo_trajectory.exceptions import PlanError
from hubo_trajectory.gait import (entry_exit_poses, exit_transition_count, feet_positions,
                                  ground_contact, straight_leg_feet)
from hubo_trajectory.motions import crouch_pose, JointState, plan_motion, walk_poses
from hubo_trajectory.plan import HermiteSegment, Plan
from hubo_trajectory.player import plan_request, Player
from hubo_trajectory.settings import default_settings
import numpy as np
import pytest

MODEL = load_model()
TOL = MODEL.sole.contact_tolerance          # 0.5 mm
DT = 1e-3                                   # [s] every millisecond
GROUND_TOL = 1e-9                           # [m] the tracked ground vs the designed one
S = default_settings()
STAND_Z = straight_leg_feet(MODEL)['left'][2]
WALK_Z = STAND_Z + S['walk.crouch']
INTERPS = ('cubic', 'quintic')
AT_STAND = JointState.rest(np.zeros(12))
ENTRY_LABELS = ['walk entry: stand -> crouch', 'walk entry: crouch -> pose 5',
                'walk entry: pose 5 -> pose 6', 'walk entry: pose 6 -> pose 1']
BODY_LABELS = [f'walk pose {k} -> {k % 6 + 1}' for k in range(1, 7)]
EXIT_LABELS = ['walk exit: pose 1 -> pose 2', 'walk exit: pose 2 -> crouch',
               'walk exit: crouch -> stand']


def contact(plan, t_end=None):
    """Return the ground contact of ``plan`` at every 1 ms of [0, t_end] (default: its end)."""
    t = np.arange(0.0, (plan.duration if t_end is None else t_end) + DT / 2, DT)
    return ground_contact(t, feet_positions(MODEL, plan.sample(t).q), TOL)


def segment_mask(plan, gc, k):
    a = plan.starts[k]
    return (gc.t >= a) & (gc.t <= a + plan.segments[k].duration)


def double_support_phases(gc):
    """[(t_first, t_last)] [s] of each run of samples with both soles on the ground."""
    both = np.concatenate(([0], np.all(gc.contact, axis=1).astype(int), [0]))
    edges = np.flatnonzero(np.diff(both))
    return [(gc.t[a], gc.t[b - 1]) for a, b in zip(edges[::2], edges[1::2])]


def assert_squat(plan, gc, k):
    """Segment k moves both soles together, level, from one ground to the other."""
    on = segment_mask(plan, gc, k)
    feet = feet_positions(MODEL, plan.sample(gc.t[on]).q)
    apart = feet['left'] - feet['right']
    assert np.abs(apart - apart[0]).max() < 1e-12              # same relative placement
    assert np.allclose(apart[0], [0.0, 0.25, 0.0], atol=1e-12)  # side by side under the hips
    assert np.abs(gc.height[on]).max() < 1e-12                 # both on the (moving) ground
    q = plan.sample(gc.t[on]).q
    for name, cols in (('left', slice(0, 6)), ('right', slice(6, 12))):
        rotation = forward_kinematics(name, q[:, cols])[:, :3, :3]
        assert np.abs(rotation - forward_kinematics(name, np.zeros(6))[:3, :3]).max() < 1e-12
    return gc.ground[on][[0, -1]]


@pytest.mark.parametrize('interp', INTERPS)
def test_stand_into_the_walk_and_two_passes_of_the_loop(interp):
    plan = plan_motion('walk', {'interpolation': interp}, current=AT_STAND, loop=True)
    labels = [seg.label for seg in plan.segments]
    assert labels == ENTRY_LABELS + BODY_LABELS and plan.loop_from == len(ENTRY_LABELS)
    gc = contact(plan, plan.loop_start + 2.0 * plan.loop_period)       # entry + two passes
    assert gc.problems() == []
    assert np.allclose(assert_squat(plan, gc, 0), [STAND_Z, WALK_Z], atol=GROUND_TOL)
    after_squat = gc.t >= plan.starts[1]
    assert np.abs(gc.ground[after_squat] - WALK_Z).max() < GROUND_TOL   # one ground: the walk's
    # Every segment is single support somewhere but the squat, the lift only starts at 0: the
    # check is not vacuous (a swing foot is up, 1 mm and more, inside each transition).
    for k in range(1, len(plan.segments)):
        middle = segment_mask(plan, gc, k) & (gc.t > plan.starts[k] + 0.15) & (
            gc.t < plan.starts[k] + plan.segments[k].duration - 0.15)
        assert gc.height[middle].max(axis=1).min() > 1e-3, labels[k]
    # Double support: stand and the squat until the lift into pose 5, then around pose 6 of the
    # entry, then poses 3 and 6 of each pass; the support passes in each of them.
    phases = double_support_phases(gc)
    assert len(phases) == 6 and all(b - a > 0.02 for a, b in phases), phases
    assert phases[0][0] == 0.0 and phases[0][1] > plan.starts[1]
    changes = [plan.starts[3]] + [plan.loop_start + plan.starts[k] - plan.starts[plan.loop_from]
                                  + p * plan.loop_period for p in (0, 1) for k in (6, 9)]
    assert all(a <= c <= b for c, (a, b) in zip(changes, phases[1:])), (changes, phases)


@pytest.mark.parametrize('interp', INTERPS)
def test_walk_that_does_not_loop_goes_back_to_stand(interp):
    plan = plan_motion('walk', {'interpolation': interp})              # from stand (no current)
    assert [seg.label for seg in plan.segments] == ENTRY_LABELS + BODY_LABELS + EXIT_LABELS
    assert exit_transition_count() == len(EXIT_LABELS)
    end = plan.sample(plan.duration)
    assert np.abs(end.q).max() < 1e-12 and np.abs(end.qd).max() < 1e-12   # rest in stand
    gc = contact(plan)
    assert gc.problems() == []
    assert np.allclose(assert_squat(plan, gc, len(plan.segments) - 1), [WALK_Z, STAND_Z],
                       atol=GROUND_TOL)
    loop = (gc.t >= plan.starts[1]) & (gc.t <= plan.starts[-1])
    assert np.abs(gc.ground[loop] - WALK_Z).max() < GROUND_TOL
    assert abs(gc.ground[-1] - STAND_Z) < GROUND_TOL
    # ... and what is requested after it starts where the walk ended: no blend, stand's ground.
    after = JointState(end.q[0], end.qd[0], end.qdd[0])
    stand = plan_motion('stand', {'interpolation': interp}, current=after)
    assert [seg.label for seg in stand.segments] == [registry.MOTION_STAND]
    assert contact(stand).problems() == []
    again = plan_motion('walk', {'interpolation': interp}, current=after)
    assert [seg.label for seg in again.segments] == [seg.label for seg in plan.segments]


@pytest.mark.parametrize('interp', INTERPS)
@pytest.mark.parametrize('loop', [False, True])
def test_entry_and_exit_join_the_loop_continuously(interp, loop):
    plan = plan_motion('walk', {'interpolation': interp}, loop=loop)
    for a, b in zip(plan.segments[:-1], plan.segments[1:]):
        end, start = a.evaluate([a.duration]), b.evaluate([0.0])
        assert np.abs(end[0] - start[0]).max() < 1e-12, (a.label, b.label)
        assert np.abs(end[1]).max() < 1e-12 and np.abs(start[1]).max() < 1e-12   # at rest


@pytest.mark.parametrize('interp', INTERPS)
@pytest.mark.parametrize('name', [registry.MOTION_STAND, registry.MOTION_SWING,
                                  registry.MOTION_KICK])
def test_stand_swing_and_kick_keep_the_stand_foot_on_stand_ground(name, interp):
    plan = plan_motion(name, {'interpolation': interp}, current=AT_STAND)
    gc = contact(plan)
    assert gc.problems() == []
    assert np.abs(gc.ground - STAND_Z).max() < GROUND_TOL
    lifted = gc.height.max()
    if name == registry.MOTION_STAND:
        assert lifted < GROUND_TOL
    else:
        assert lifted > 0.05                         # one foot well up, the other down
        assert np.all(gc.height.min(axis=1) < GROUND_TOL)


@pytest.mark.parametrize('interp', INTERPS)
@pytest.mark.parametrize('name, fraction', [(registry.MOTION_KICK, 0.35),
                                            (registry.MOTION_KICK, 0.6),
                                            (registry.MOTION_SWING, 0.3)])
def test_walk_requested_mid_kick_or_swing_blends_to_stand_then_enters(name, fraction, interp):
    before = plan_motion(name, {'interpolation': interp})
    s = before.sample(fraction * before.duration)
    current = JointState(s.q[0], s.qd[0], s.qdd[0])
    assert np.max(np.abs(current.qd)) > 0.05                          # moving
    plan = plan_motion('walk', {'interpolation': interp}, current=current, loop=True)
    assert [seg.label for seg in plan.segments][:2] == ['blend', ENTRY_LABELS[0]]
    gc = contact(plan, plan.loop_start + plan.loop_period)
    assert gc.problems() == []
    on_blend = segment_mask(plan, gc, 0)
    assert np.abs(gc.ground[on_blend] - STAND_Z).max() < GROUND_TOL
    assert np.abs(gc.ground[gc.t >= plan.starts[2]] - WALK_Z).max() < GROUND_TOL


def test_the_old_joint_space_blend_into_the_walk_is_rejected():
    # Stand -> pose 1 (or -> pose 3, both feet on the walk's ground there) in joint space, the
    # hip fixed: both feet leave stand's ground, and they do not move together.
    poses = walk_poses(MODEL, S)
    for target in (poses[0].q, poses[2].q):
        old = Plan(MODEL.joint_names, [HermiteSegment.between(np.zeros(12), target, 1.0)])
        problems = contact(old).problems()
        assert problems and problems[0].startswith('no foot on the ground'), problems
    # One leg's squat alone: the other foot stays on stand's ground, so this one is fine ...
    one_leg = crouch_pose(MODEL, S).q.copy()
    one_leg[6:] = 0.0
    ok = Plan(MODEL.joint_names, [HermiteSegment.between(np.zeros(12), one_leg, 1.0)])
    assert contact(ok).problems() == []
    # ... but then squatting the other leg to the crouch lifts it with nothing below.
    late = Plan(MODEL.joint_names, [HermiteSegment.between(np.zeros(12), one_leg, 1.0),
                                    HermiteSegment.between(one_leg, crouch_pose(MODEL, S).q,
                                                           1.0)])
    assert contact(late).problems()[0].startswith('no foot on the ground at t = 1.')


@pytest.mark.parametrize('interp', INTERPS)
def test_a_motion_requested_mid_walk_does_not_keep_the_rule(interp):
    # Documented (motions, gait.yaml): the joint-space blend from mid-walk.
    walk = plan_motion('walk', {'interpolation': interp}, loop=True)
    k = walk.loop_from + 1
    s = walk.sample(walk.starts[k] + 0.4 * walk.segments[k].duration)
    current = JointState(s.q[0], s.qd[0], s.qdd[0])
    stand = plan_motion('stand', {'interpolation': interp}, current=current)
    gc = contact(stand)
    assert abs(gc.ground[0] - WALK_Z) < 1e-6               # it starts on the walk's ground
    assert gc.height.min() == pytest.approx(STAND_Z - WALK_Z, abs=1e-6)   # 60 mm below it
    assert gc.problems()
    again = plan_motion('walk', {'interpolation': interp}, current=current, loop=True)
    assert again.segments[1].label == BODY_LABELS[0]       # no entry: the blend goes to pose 1
    assert contact(again, again.loop_start).problems()


def test_the_checker_sees_each_broken_rule():
    t = np.arange(5) * DT
    z = np.full(5, STAND_Z)
    up = z + 0.01
    feet = {'left': np.column_stack([np.zeros(5), np.full(5, 0.125), [z[0], z[1], up[2], up[3],
                                                                      up[4]]]),
            'right': np.column_stack([np.zeros(5), np.full(5, -0.125), [up[0], up[1], z[2],
                                                                        z[3], z[4]]])}
    problems = ground_contact(t, feet, TOL).problems()
    assert problems == ['the support passes from the left foot to the other at t = 0.002 s '
                        'without double support']
    feet['right'][3, 2] = STAND_Z - 2.0 * TOL
    assert 'right sole 1.00 mm below the ground at t = 0.003 s' in ground_contact(
        t, feet, TOL).problems()
    feet['right'][3:, 2] = STAND_Z + 0.02
    assert ground_contact(t, feet, TOL).problems()[0] == (
        'no foot on the ground at t = 0.003 s (the nearest sole +10.00 mm from it; 2 such '
        'samples)')


def test_entry_and_exit_poses_come_from_gait_yaml():
    assert entry_exit_poses() == ([5, 6], [2])
    assert entry_exit_poses({'poses': [{}] * 6, 'entry_from': 1, 'exit_to': 1}) == ([], [])
    with pytest.raises(PlanError, match='entry_from = 7'):
        entry_exit_poses({'poses': [{}] * 6, 'entry_from': 7, 'exit_to': 2})
    assert S['walk.crouch_duration'] == pytest.approx(
        plan_motion('walk').segments[0].duration)


@pytest.mark.parametrize('interp', INTERPS)
def test_walk_balanced_from_stand_and_back_keeps_a_foot_on_the_ground(interp):
    plan = plan_motion(registry.MOTION_WALK_BALANCED, {'interpolation': interp},
                       current=AT_STAND)
    labels = [seg.label for seg in plan.segments]
    assert labels[0] == 'walk_balanced entry: stand -> crouch'
    assert labels[-1] == 'walk_balanced exit: crouch -> stand'
    gc = contact(plan)
    assert gc.problems() == []
    assert np.allclose(assert_squat(plan, gc, 0), [STAND_Z, WALK_Z], atol=GROUND_TOL)
    assert np.allclose(assert_squat(plan, gc, len(plan.segments) - 1), [WALK_Z, STAND_Z],
                       atol=GROUND_TOL)
    body = (gc.t >= plan.starts[1]) & (gc.t <= plan.starts[-1])
    # Its feet follow IK samples 10 ms apart through splines: on the ground to a few nm.
    assert np.abs(gc.ground[body] - WALK_Z).max() < 1e-8
    # Single support in every swing (a foot over 1 mm up), double support between them.
    single = np.any(gc.height > 1e-3, axis=1)
    swings = np.flatnonzero(np.diff(single.astype(int)) == 1)
    assert len(swings) >= 4 and len(double_support_phases(gc)) == len(swings) + 1


@pytest.mark.parametrize('walk', [registry.MOTION_WALK, registry.MOTION_WALK_BALANCED])
@pytest.mark.parametrize('then', [registry.MOTION_STAND, registry.MOTION_KICK,
                                  registry.MOTION_WALK, registry.MOTION_WALK_BALANCED])
def test_a_request_during_a_looping_walk_keeps_a_foot_on_the_ground(walk, then):
    # What the node plays (player.plan_request): the walk until its pass ends, then the plan of
    # plan_after_pass; every 1 ms of the two together, and no jump where they meet.
    looping = plan_motion(walk, current=AT_STAND, loop=True, speed=2.0)
    player = Player(12)
    player.start(looping, 0)
    request_ns = int((looping.loop_start + 0.3 * looping.loop_period) * 1e9)
    plan, t0, note = plan_request(player, then, {}, MODEL, False, 1.0, request_ns)
    assert t0 == player.pass_end(request_ns) and 'after the' in note
    assert abs(t0 * 1e-9 - looping.loop_start - looping.loop_period) < 1e-9
    player.start(plan, t0, request_ns)
    assert player.playing(t0 - 1)[0] is looping and player.playing(t0)[0] is plan
    t_ns = np.arange(0, t0 + int(plan.duration * 1e9), 1_000_000)
    q = np.array([player.state_at(t).q for t in t_ns])
    gc = ground_contact(t_ns * 1e-9, feet_positions(MODEL, q), TOL)
    assert gc.problems() == [], gc.problems()[:3]
    before, after = player.state_at(t0 - 1), player.state_at(t0)
    assert np.abs(before.q - after.q).max() < 1e-6 and np.abs(after.qd).max() < 1e-9
    if then != walk:   # another motion: the walk's exit first, back to stand
        assert plan.segments[0].label.startswith(f'{walk} exit')
    # A second request before the pass ends replaces the first; the walk plays on until then.
    again, t1, _ = plan_request(player, registry.MOTION_STAND, {}, MODEL, False, 1.0,
                                request_ns + 1)
    player.start(again, t1, request_ns + 1)
    assert t1 == t0 and player.playing(t0 - 1)[0] is looping and player.playing(t0)[0] is again
