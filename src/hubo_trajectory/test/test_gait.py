"""The six-pose gait: foot targets, sagittal IK vs forward kinematics, ground clearance, plot."""

from hubo_description import registry
from hubo_description.frames import point_from_dh_base
from hubo_description.model import load_model
from hubo_kinematics.kinematics import foot_position
from hubo_kinematics.sagittal import sagittal_leg_ik
from hubo_trajectory.exceptions import PlanError
from hubo_trajectory.gait import gait_poses
from hubo_trajectory.gait_plot import main as gait_plot_main
from hubo_trajectory.motions import plan_motion
from hubo_trajectory.settings import default_settings, load_gait
import numpy as np
import pytest

MODEL = load_model()
FK_TOL = 1e-9
L, H, CROUCH = 0.3, 0.06, 0.06
STRAIGHT_Z = -1.277  # hip centre to sole with straight legs: 0.46 + 0.467 + 0.35 m (Table 1)


def feet_base_link(q12):
    return {name: point_from_dh_base(foot_position(name, q12[cols]), 'base_link')
            for name, cols in (('left', slice(0, 6)), ('right', slice(6, 12)))}


def test_six_poses_alternate_support_and_clear_the_ground():
    poses = gait_poses(MODEL, L, H, CROUCH)
    assert len(poses) == 6
    assert [p.support for p in poses] == ['right'] * 3 + ['left'] * 3
    ground = STRAIGHT_Z + CROUCH
    raw = load_gait()['poses']
    for pose, spec in zip(poses, raw):
        feet = feet_base_link(pose.q)
        for name in registry.LEGS:
            assert np.allclose(feet[name], pose.feet[name], atol=FK_TOL)
            assert feet[name][1] == pytest.approx(0.125 if name == 'left' else -0.125, abs=FK_TOL)
        assert feet[pose.support][2] == pytest.approx(ground, abs=FK_TOL)
        assert feet[pose.support][0] == pytest.approx(spec['support_x'] * L, abs=FK_TOL)
        assert feet[pose.swing][0] == pytest.approx(spec['swing_x'] * L, abs=FK_TOL)
        assert feet[pose.swing][2] - ground == pytest.approx(spec['swing_z'] * H, abs=FK_TOL)
        if spec['swing_z'] > 0.0:
            assert feet[pose.swing][2] > feet[pose.support][2] + 0.25 * H
        assert MODEL.leg('left').within_limits(pose.q[:6])
        assert MODEL.leg('right').within_limits(pose.q[6:])
        # human-like: knees bent forward, yaw and roll zero, sole level
        assert np.all(pose.q[[3, 9]] > 0.0)
        assert np.all(pose.q[[0, 1, 5, 6, 7, 11]] == 0.0)
        assert np.allclose(pose.q[[2, 8]] + pose.q[[3, 9]] + pose.q[[4, 10]], 0.0, atol=1e-12)
    # step length: feet L apart when the support changes (poses 3 -> 4 and 6 -> 1)
    for k in (2, 5):
        feet = feet_base_link(poses[k].q)
        assert abs(feet['left'][0] - feet['right'][0]) == pytest.approx(L, abs=FK_TOL)


def test_sagittal_ik_matches_forward_kinematics():
    rng = np.random.default_rng(1)
    for name in registry.LEGS:
        leg = MODEL.leg(name)
        for _ in range(50):
            target = np.array([0.125 if name == 'left' else -0.125,
                               rng.uniform(-0.4, 0.4), rng.uniform(-1.25, -0.9)])
            q = sagittal_leg_ik(leg, target)
            assert np.linalg.norm(foot_position(leg, q) - target) < FK_TOL


def test_walk_follows_the_poses():
    settings = {'walk.step_length': L, 'walk.step_height': H, 'walk.crouch': CROUCH,
                'walk.pose_duration': 0.4}
    plan = plan_motion('walk', settings, loop=True).body()   # the loop, without the entry
    poses = gait_poses(MODEL, L, H, CROUCH)
    assert len(plan.segments) == 6 and plan.duration == pytest.approx(2.4)
    for k, pose in enumerate(poses):
        assert np.allclose(plan.sample(plan.starts[k]).q[0], pose.q, atol=1e-12)
        assert np.all(plan.sample(plan.starts[k]).qd == 0.0)           # at rest at each pose
    # Double support at the two poses where the support changes (3 and 6), single elsewhere.
    assert [k for k, p in enumerate(poses) if np.allclose(
        p.feet['left'][2], p.feet['right'][2], atol=FK_TOL)] == [2, 5]


@pytest.mark.parametrize('interpolation', ['cubic', 'quintic'])
def test_every_millisecond_of_the_walk_keeps_a_foot_on_the_ground(interpolation):
    """Issue 15: every segment and the loop's seam (6 -> 1), each 1 ms sample, 0.5 mm."""
    # The loop alone (its entry from stand, and the exit: test_ground.py).
    plan = plan_motion('walk', {'interpolation': interpolation}, loop=True).body()
    s = default_settings()
    ground = STRAIGHT_Z + s['walk.crouch']
    t = np.arange(0.0, 2.0 * plan.duration, 1e-3)                    # two passes: the seam
    feet = feet_base_link_many(plan.sample(t).q)
    height = np.column_stack([feet[name][:, 2] - ground for name in registry.LEGS])
    assert height.min() > -5e-4                                       # never below the ground
    assert np.max(np.min(np.abs(height), axis=1)) < 5e-4             # always a foot on it
    # Support passes in a double-support phase: both feet down around poses 3 and 6 ...
    both = np.all(np.abs(height) < 5e-4, axis=1)
    edges = np.flatnonzero(np.diff(both.astype(int)))
    phases = [(t[a + 1], t[b]) for a, b in zip(edges[::2], edges[1::2])]
    changes = plan.starts[[2, 5]]
    assert len(phases) == 4 and all(b - a > 0.02 for a, b in phases), phases
    assert all(any(a <= c + k * plan.duration <= b for a, b in phases)
               for c in changes for k in (0, 1))
    # ... and in between the swing foot is up (1 mm and more, but near its landing/lift-off).
    poses = gait_poses(MODEL, s['walk.step_length'], s['walk.step_height'], s['walk.crouch'])
    for k in range(len(poses)):
        start, end = plan.starts[k], plan.starts[k] + plan.segments[k].duration
        middle = (t % plan.duration >= start + 0.15) & (t % plan.duration <= end - 0.15)
        swing = registry.LEGS.index(poses[(k + 1) % len(poses)].swing)   # the one in the air
        assert height[middle, swing].min() > 1e-3, k


def feet_base_link_many(q):
    return {name: point_from_dh_base(foot_position(name, q[:, cols]), 'base_link')
            for name, cols in (('left', slice(0, 6)), ('right', slice(6, 12)))}


def test_unreachable_or_flat_gait_is_refused():
    with pytest.raises(PlanError, match='out of reach'):
        gait_poses(MODEL, 1.0, H, CROUCH)
    with pytest.raises(PlanError, match='out of reach'):
        gait_poses(MODEL, L, H, 0.0)   # straight legs cannot reach a foot forward
    with pytest.raises(PlanError, match='walk.step_height'):
        plan_motion('walk', {'walk.step_height': 0.0})


def test_defaults_come_from_gait_yaml():
    raw, s = load_gait(), default_settings()
    assert s['walk.step_length'] == raw['step_length']
    assert s['walk.pose_duration'] == raw['pose_duration']


def test_gait_plot_writes_a_png(tmp_path, capsys):
    out = tmp_path / 'gait.png'
    assert gait_plot_main(['-o', str(out)]) == 0
    assert out.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'l_knee_pitch' in capsys.readouterr().out
    assert gait_plot_main(['-o', str(out), '--step-length', '2.0']) == 1
