"""
The balanced walk: checked at every 1 ms sample with pinocchio, independently of the planner.

The test computes the multibody ZMP from pinocchio's centroidal momentum rate (the planner uses
the free-flyer rnea base wrench), the support polygon with scipy's ConvexHull (the planner its
own hull margin) and the feet's world positions and velocities with pinocchio's frame
kinematics, for the cubic and the quintic interpolation.
"""

import doctest
import time

from hubo_description import registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_kinematics.kinematics import foot_position
from hubo_trajectory import balanced_walk
from hubo_trajectory.balanced_walk import (balanced_walk_config, balanced_walk_segments,
                                           cart_table_preview, crouch_pose, MOTION_NAME,
                                           plan_balanced_walk, preview_gains, robot_mass,
                                           support_margin, whole_body_com)
from hubo_trajectory.exceptions import PlanError
from hubo_trajectory.gait import leg_columns
from hubo_trajectory.plan import Plan
from hubo_trajectory.settings import default_settings
import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import ConvexHull

MODEL = load_model()
CHECK_DT = 0.001             # [s] the 1 ms samples of the checks
REQUIRED_MARGIN = 0.020      # [m] issue 15 item 4
SLIP_TOL = 1e-6              # [m/s] a foot in contact is at rest in the world
GROUND_TOL = MODEL.sole.contact_tolerance


def _joint_limits():
    legs = [MODEL.leg(name) for name in registry.LEGS]
    return np.concatenate([g.lower for g in legs]), np.concatenate([g.upper for g in legs])


@pytest.fixture(scope='module', params=['cubic', 'quintic'])
def walk(request):
    return plan_balanced_walk(MODEL, {'interpolation': request.param}, request.param)


@pytest.fixture(scope='module')
def sampled(walk):
    """Every 1 ms: joints, pelvis path, feet (world), their velocities and the ZMP (pinocchio)."""
    times = np.arange(int(round(walk.duration / CHECK_DT)) + 1) * CHECK_DT
    joints, path = walk.joints.sample(times), walk.pelvis_path.sample(times)
    model = pin.buildModelFromXML(robot_urdf(), pin.JointModelFreeFlyer())
    model.gravity = pin.Motion(np.array([0.0, 0.0, -MODEL.gravity]), np.zeros(3))
    data = model.createData()
    q_index = [model.joints[model.getJointId(name)].idx_q for name in MODEL.joint_names]
    v_index = [model.joints[model.getJointId(name)].idx_v for name in MODEL.joint_names]
    soles = [model.getFrameId(MODEL.leg(name).sole_frame) for name in registry.LEGS]
    mass = sum(inertia.mass for inertia in model.inertias)
    n = times.size
    feet, feet_vel, zmp = np.empty((n, 2, 3)), np.empty((n, 2, 3)), np.empty((n, 2))
    q, v, a = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
    q[6] = 1.0                                  # identity orientation (x, y, z, w)
    for k in range(n):
        q[:3], q[q_index] = path.q[k], joints.q[k]
        v[:3], v[v_index] = path.qd[k], joints.qd[k]
        a[:3], a[v_index] = path.qdd[k], joints.qdd[k]
        rate = pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
        com = data.com[0]
        force = rate.linear - mass * model.gravity.linear       # the ground's push
        moment = rate.angular                                  # about the COM
        zmp[k] = (com[0] - (moment[1] + com[2] * force[0]) / force[2],
                  com[1] + (moment[0] - com[2] * force[1]) / force[2])
        pin.forwardKinematics(model, data, q, v)
        for j, frame in enumerate(soles):
            feet[k, j] = pin.updateFramePlacement(model, data, frame).translation
            feet_vel[k, j] = pin.getFrameVelocity(model, data, frame,
                                                  pin.LOCAL_WORLD_ALIGNED).linear
    phase = walk.phase_at(times)
    planned = np.array([[name in walk.phases[i].support for name in registry.LEGS]
                        for i in phase])
    return {'times': times, 'q': joints.q, 'qd': joints.qd, 'feet': feet, 'feet_vel': feet_vel,
            'zmp': zmp, 'phase': phase, 'planned': planned}


def _hull_margin(points_xy, zmp):
    """Distance of ``zmp`` (2,) inside the convex hull of the sole corners of ``points_xy``."""
    hx, hy = MODEL.sole.length / 2.0, MODEL.sole.width / 2.0
    corners = np.concatenate([p + np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
                              for p in points_xy])
    equations = ConvexHull(corners).equations                 # n . x + offset <= 0 inside
    return -np.max(equations[:, :2] @ zmp + equations[:, 2])


def _margins(sampled, contact):
    return np.array([_hull_margin(sampled['feet'][k, contact[k], :2], sampled['zmp'][k])
                     for k in range(sampled['times'].size)])


def test_multibody_zmp_inside_the_planned_support_polygon_with_margin(walk, sampled):
    margin = _margins(sampled, sampled['planned'])
    k = int(np.argmin(margin))
    assert margin[k] >= REQUIRED_MARGIN, (
        f'ZMP {margin[k] * 1e3:.1f} mm inside at t = {sampled["times"][k]:.3f} s')
    # The planner's own ZMP (rnea base wrench) and margin agree at its samples.
    on_grid = np.round(walk.times / CHECK_DT).astype(int)
    np.testing.assert_allclose(walk.zmp, sampled['zmp'][on_grid], atol=1e-9)
    np.testing.assert_allclose(walk.margin, margin[on_grid], atol=1e-9)


def test_multibody_zmp_inside_the_polygon_of_the_feet_on_the_ground(sampled):
    on_ground = np.abs(sampled['feet'][:, :, 2]) <= GROUND_TOL
    margin = _margins(sampled, on_ground)
    assert margin.min() >= REQUIRED_MARGIN


def test_a_foot_on_the_ground_at_every_sample_and_none_below(walk, sampled):
    heights = sampled['feet'][:, :, 2]
    assert np.max(np.min(np.abs(heights), axis=1)) <= GROUND_TOL
    assert heights.min() >= -GROUND_TOL
    # The planned supports are the feet on the ground, the swing foot clears it mid-swing.
    assert np.max(np.abs(heights[sampled['planned']])) <= GROUND_TOL
    step_height = default_settings()['walk.step_height']
    for i, phase in enumerate(walk.phases):
        if phase.swing:
            swing = heights[sampled['phase'] == i, registry.LEGS.index(phase.swing)]
            assert abs(swing.max() - step_height) < 1e-6


def test_support_passes_between_the_feet_in_double_support(walk, sampled):
    on_ground = np.abs(sampled['feet'][:, :, 2]) <= GROUND_TOL
    state = np.where(on_ground.all(axis=1), 'both',
                     np.where(on_ground[:, 0], registry.LEGS[0], registry.LEGS[1]))
    runs = [state[0]] + [s for s, prev in zip(state[1:], state[:-1]) if s != prev]
    assert runs[0] == runs[-1] == 'both'
    assert runs[1::2] == ['both'] * len(runs[1::2]) or runs[::2] == ['both'] * len(runs[::2])
    singles = [s for s in runs if s != 'both']
    assert len(singles) == walk.config['steps']
    assert all(a != b for a, b in zip(singles, singles[1:]))       # alternating supports
    # Each double support between two single supports lasts at least the planned one.
    change = np.flatnonzero(state[1:] != state[:-1]) + 1
    edges = np.concatenate(([0], change, [state.size]))
    durations = [(b - a) * CHECK_DT for a, b in zip(edges[:-1], edges[1:]) if state[a] == 'both']
    assert min(durations[1:-1]) >= walk.config['double_support'] - 1e-9


def test_feet_in_contact_are_at_rest_in_the_world(sampled):
    speed = np.linalg.norm(sampled['feet_vel'], axis=-1)
    assert np.max(speed[sampled['planned']]) < SLIP_TOL


def test_joint_limits_hold(walk, sampled):
    lower, upper = _joint_limits()
    assert np.all(sampled['q'] >= lower) and np.all(sampled['q'] <= upper)
    walk.joints.check(lower, upper, CHECK_DT)


def test_starts_and_ends_at_rest_in_the_crouch_and_loops(walk):
    s = default_settings()
    q_crouch, feet_crouch = crouch_pose(MODEL, s)
    start, end = walk.joints.sample([0.0]), walk.joints.sample([walk.duration])
    np.testing.assert_allclose(start.q[0], q_crouch, atol=1e-12)
    np.testing.assert_allclose(end.q[0], q_crouch, atol=1e-12)
    assert np.max(np.abs(start.qd)) == 0.0 and np.max(np.abs(end.qd)) < 1e-12
    # The crouch: both soles under the hips, crouch above the straight-leg sole height.
    for j, name in enumerate(registry.LEGS):
        straight = foot_position(MODEL.leg(name), np.zeros(6))
        sole = foot_position(MODEL.leg(name), q_crouch[leg_columns(MODEL, name)])
        np.testing.assert_allclose(sole - straight, [0.0, 0.0, s['walk.crouch']], atol=1e-12)
    assert abs(walk.pelvis[0, 1]) < 1e-12 and abs(walk.pelvis[-1, 1]) < 1e-12
    segments = balanced_walk_segments(MODEL, s, 'cubic', 1.0)
    plan = Plan(MODEL.joint_names, segments, name=MOTION_NAME, loop=True)
    once, twice = plan.sample([0.3]), plan.sample([0.3 + plan.loop_period])
    np.testing.assert_allclose(once.q, twice.q, atol=1e-12)
    # Each pass walks (steps - 1) step lengths on.
    advance = walk.pelvis[-1, 0] - walk.pelvis[0, 0]
    assert abs(advance - (walk.config['steps'] - 1) * s['walk.step_length']) < 1e-9


def test_footsteps_and_zmp_reference(walk):
    s = default_settings()
    step = s['walk.step_length']
    start = walk.footsteps[:2]
    assert [name for name, _ in start] == list(registry.LEGS)
    np.testing.assert_allclose([p for _, p in start], [[0.0, 0.125], [0.0, -0.125]], atol=1e-12)
    landed = walk.footsteps[2:]
    assert [name for name, _ in landed] == [registry.LEGS[i % 2] for i in range(len(landed))]
    xs = [p[0] for _, p in landed]
    np.testing.assert_allclose(xs[:-1], step * np.arange(1, len(landed)), atol=1e-12)
    assert xs[-1] == xs[-2]                                  # the closing step
    offset = walk.zmp_reference[0]             # the feet's midpoint (0, 0) + the crouch's COM
    np.testing.assert_allclose(offset, whole_body_com(MODEL, crouch_pose(MODEL, s)[0])[0, :2],
                               atol=1e-12)
    for i, phase in enumerate(walk.phases):
        if phase.swing:
            k0, k1 = walk.bounds[i]
            j = registry.LEGS.index(phase.support[0])
            np.testing.assert_allclose(walk.zmp_reference[k0:k1 + 1],
                                       walk.feet[k0:k1 + 1, j, :2] + offset, atol=1e-12)


def test_the_pelvis_path_keeps_the_planned_support_at_rest(walk):
    # anchored_pelvis_motion (the bench's model of the walk's base motion) gives the same path.
    times = walk.times
    joints = walk.joints.sample(times)
    anchor = [walk.phases[i].support[0] for i in walk.phase_at(times)]
    pelvis, velocity, _, feet = balanced_walk.anchored_pelvis_motion(
        MODEL, joints.q, joints.qd, joints.qdd, anchor)
    path = walk.pelvis_path.sample(times)
    np.testing.assert_allclose(pelvis - pelvis[0], walk.pelvis - walk.pelvis[0], atol=1e-9)
    np.testing.assert_allclose(velocity, path.qd, atol=1e-6)
    np.testing.assert_allclose(feet[:, :, 2], walk.feet[:, :, 2], atol=1e-9)


def test_scale_rescales_time_only(walk):
    s = default_settings()
    s['interpolation'] = 'quintic'
    nominal = balanced_walk_segments(MODEL, s, 'quintic', 1.0)
    slow = balanced_walk_segments(MODEL, s, 'quintic', 2.0)
    a, b = Plan(MODEL.joint_names, nominal), Plan(MODEL.joint_names, slow)
    assert abs(b.duration - 2.0 * a.duration) < 1e-9
    t = np.linspace(0.0, a.duration, 397)
    fast, half = a.sample(t), b.sample(2.0 * t)
    np.testing.assert_allclose(half.q, fast.q, atol=1e-9)
    np.testing.assert_allclose(half.qd, fast.qd / 2.0, atol=1e-9)
    phases = plan_balanced_walk(MODEL, s, 'quintic').phases
    assert [seg.label for seg in nominal] == [phase.label for phase in phases]


def test_whole_body_com_and_mass_match_pinocchio():
    model = pin.buildModelFromXML(robot_urdf(), pin.JointModelFreeFlyer())
    data = model.createData()
    assert abs(robot_mass(MODEL) - 250.0) < 1e-12
    assert abs(sum(inertia.mass for inertia in model.inertias) - robot_mass(MODEL)) < 1e-12
    rng = np.random.default_rng(4)
    lower, upper = _joint_limits()
    q = rng.uniform(lower, upper, (50, 12))
    com = whole_body_com(MODEL, q)
    q_index = [model.joints[model.getJointId(name)].idx_q for name in MODEL.joint_names]
    for k in range(len(q)):
        config = pin.neutral(model)
        config[q_index] = q[k]
        np.testing.assert_allclose(com[k], pin.centerOfMass(model, data, config), atol=1e-12)


def test_preview_control_tracks_a_step_and_settles():
    dt, height, g = 0.01, 0.8, 9.80665
    gains = preview_gains(dt, height, g, 1.6, 1.0, 1e-7)
    n = 600
    reference = np.zeros((n, 2))
    reference[300:, 0] = 0.1                                   # a ZMP step at 3 s
    com, velocity, acceleration, zmp = cart_table_preview(reference, gains)
    assert np.all(com[:140] == 0.0)                            # at rest until the preview sees it
    assert abs(com[-1, 0] - 0.1) < 1e-5 and abs(velocity[-1, 0]) < 1e-5
    np.testing.assert_allclose(zmp, com - height / g * acceleration, atol=1e-15)
    # The COM moves before the step (the preview) and the ZMP follows it closely.
    assert 0.02 < com[300, 0] < 0.08
    assert np.max(np.abs(zmp[:, 0] - reference[:, 0])[:290]) < 0.02
    assert np.all(com[:, 1] == 0.0)
    # A constant reference away from zero: at rest there (translation invariance).
    still = cart_table_preview(np.full((100, 2), 0.3), gains)
    np.testing.assert_allclose(still[0], 0.3, atol=1e-15)


def test_support_margin_known_values():
    sole = MODEL.sole
    feet = np.tile([[0.0, 0.125], [0.0, -0.125]], (6, 1, 1))
    contact = np.array([[True, False], [True, True], [False, True], [True, True],
                        [True, False], [False, False]])
    zmp = np.array([[0.0, 0.1], [0.0, 0.0], [0.0, 0.0], [0.0, 0.3], [0.2, 0.3], [0.0, 0.0]])
    outside_corner = -np.hypot(0.2 - sole.length / 2.0, 0.3 - 0.125 - sole.width / 2.0)
    # Inside the left sole 15 mm off its centre; the hull of both (x half-length nearest);
    # 10 mm beside the right sole; 60 mm beyond the hull's left edge; beyond a corner; no foot.
    expected = [sole.width / 2.0 - 0.025, sole.length / 2.0, -(0.125 - sole.width / 2.0),
                -(0.3 - 0.125 - sole.width / 2.0), outside_corner, -np.inf]
    np.testing.assert_allclose(support_margin(zmp, feet, contact, sole), expected, atol=1e-12)
    result = doctest.testmod(balanced_walk)
    assert result.attempted > 0 and result.failed == 0


def test_refusals():
    with pytest.raises(PlanError, match='steps must be >= 2'):
        plan_balanced_walk(MODEL, {'walk_balanced.steps': 1})
    with pytest.raises(PlanError, match='multiple of sample_dt'):
        plan_balanced_walk(MODEL, {'walk_balanced.double_support': 0.333})
    with pytest.raises(PlanError, match='must be a number'):
        balanced_walk_config({'walk_balanced.preview_r': 'small'})
    with pytest.raises(PlanError, match='out of reach'):
        plan_balanced_walk(MODEL, {'walk.step_length': 0.8})
    with pytest.raises(PlanError, match='less than the required'):
        plan_balanced_walk(MODEL, {'walk_balanced.min_margin': 0.2})


def test_planning_is_well_under_a_second_warm():
    plan_balanced_walk(MODEL)
    best = np.inf
    for _ in range(3):
        started = time.perf_counter()
        plan_balanced_walk(MODEL)
        best = min(best, time.perf_counter() - started)
    assert best < 1.0
