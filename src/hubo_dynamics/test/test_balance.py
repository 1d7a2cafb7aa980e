"""Whole-body balance against pinocchio's free-flyer model; ZMP, support polygon, world path."""

import doctest

from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics import balance as balance_module
from hubo_dynamics.balance import (balance_sample, balance_samples, LEFT, polygon_margin, RIGHT,
                                   support_polygon, support_vertices, world_path)
from hubo_dynamics.leg_dynamics import DynamicsInputError
from hubo_dynamics.pinocchio_reference import build_robot_model, free_flyer_reference
from hubo_dynamics.robot import rnea_robot
from hubo_trajectory.motions import plan_motion
import numpy as np
import pinocchio as pin
import pytest

EXACT_FORCE = 1e-9      # [N], [N m]: two exact computations of a wrench or a torque
EXACT_LENGTH = 1e-9     # [m]: ZMP and centres of pressure
EXACT_COM = 1e-12       # [m]
AT_REST = 1e-12         # [m/s]: the anchored sole's world velocity
PLAN_DT = 0.01          # [s]
MOTIONS = registry.MOTIONS
CASES = ('random', 'mirrored') + MOTIONS


@pytest.fixture(scope='module')
def model():
    return load_model()


@pytest.fixture(scope='module')
def pin_model():
    return build_robot_model()


def _random_samples(model, n, seed, mirrored=False):
    # In-limit positions, velocities up to 3 rad/s, accelerations up to 10 rad/s^2.
    rng = np.random.default_rng(seed)
    legs = [model.leg(side) for side in registry.LEGS]
    lower = np.concatenate([leg.lower for leg in legs])
    upper = np.concatenate([leg.upper for leg in legs])
    Q = rng.uniform(lower, upper, (n, 12))
    QD, QDD = rng.uniform(-3.0, 3.0, (n, 12)), rng.uniform(-10.0, 10.0, (n, 12))
    if mirrored:
        # The left leg the mirror image of the right one: both soles at the same height
        # (double support), moving differently.
        mirror = np.where(np.isin(np.arange(6), [0, 1, 5]), -1.0, 1.0)
        Q[:, :6] = np.clip(Q[:, 6:] * mirror, legs[0].lower, legs[0].upper)
        Q[:, 6:] = Q[:, :6] * mirror
    return Q, QD, QDD


@pytest.fixture(scope='module')
def samples(model):
    """Case name -> (t, Q, QD, QDD)."""
    out = {}
    for name, mirrored in (('random', False), ('mirrored', True)):
        Q, QD, QDD = _random_samples(model, 200, seed=17, mirrored=mirrored)
        out[name] = (np.arange(len(Q)) * PLAN_DT, Q, QD, QDD)
    for name in MOTIONS:
        s = plan_motion(name, model=model).tabulate(PLAN_DT)
        out[name] = (s.t, s.q, s.qd, s.qdd)
    return out


@pytest.fixture(scope='module')
def results(model, pin_model, samples):
    """Case name -> (Balance, FreeFlyerReference with the balance's foot wrenches)."""
    soles = [model.leg(side).sole_frame for side in registry.LEGS]
    ankles = [model.leg(side).joint_names[-1] for side in registry.LEGS]
    out = {}
    for name, (_, Q, QD, QDD) in samples.items():
        b = balance_samples(model, Q, QD, QDD)
        ref = free_flyer_reference(pin_model, model.joint_names, soles, Q, QD, QDD,
                                   b.base_velocity, b.base_acceleration, b.foot_wrenches, ankles)
        out[name] = (b, ref)
    return out


def _zmp_of(wrench, ground):
    """ZMP (N, 3) of wrenches (N, 6) about the origin on the planes z = ground (N,)."""
    f, n = wrench[:, :3], wrench[:, 3:]
    return np.stack([(ground * f[:, 0] - n[:, 1]) / f[:, 2],
                     (ground * f[:, 1] + n[:, 0]) / f[:, 2], ground], axis=1)


def test_docstring_examples():
    result = doctest.testmod(balance_module)
    assert result.attempted > 0 and result.failed == 0


def test_whole_robot_mass_and_cases_cover_both_supports(pin_model, results):
    assert pin.computeTotalMass(pin_model) == pytest.approx(250.0, abs=1e-12)
    both = {name: np.all(b.contact, axis=1) for name, (b, _) in results.items()}
    assert both['stand'].all() and both['mirrored'].all()
    assert both['walk'].any() and not both['walk'].all()
    assert not both['swing'].all() and not both['kick'].all()
    assert np.any(results['walk'][0].anchor == LEFT) and np.any(results['walk'][0].anchor == RIGHT)


@pytest.mark.parametrize('case', CASES)
def test_wrench_com_and_loaded_torques_match_pinocchio(results, case):
    b, ref = results[case]
    assert np.max(np.abs(b.wrench - ref.wrench)) < EXACT_FORCE
    assert np.max(np.abs(b.com - ref.com)) < EXACT_COM
    # rnea with the feet's ground wrenches as external forces: our loaded torques, and nothing
    # left for the free flyer (the wrenches balance the robot). Where the ground would have to
    # pull (f_z <= 0, some random samples) there is no split: NaN.
    held = np.isfinite(b.zmp[:, 0])
    assert held.mean() > 0.5 and np.all(held == (b.wrench[:, 2] > 0.0))
    assert np.all(np.isnan(b.loaded_torques[~held])) and np.all(np.isnan(b.foot_wrenches[~held]))
    assert np.max(np.abs(b.loaded_torques[held] - ref.loaded[held, 6:])) < EXACT_FORCE
    assert np.max(np.abs(ref.loaded[held, :6])) < EXACT_FORCE
    assert np.max(np.abs(b.wrench)) > 1000.0  # not a trivially zero comparison


@pytest.mark.parametrize('case', CASES)
def test_anchored_sole_is_at_rest_in_the_world(results, case):
    b, ref = results[case]
    rows = np.arange(len(b.anchor))
    assert np.max(np.abs(ref.sole_velocity[rows, b.anchor])) < AT_REST
    assert np.max(np.abs(ref.sole_acceleration[rows, b.anchor])) < 1e-9
    assert np.all(b.contact[rows, b.anchor])
    other = ref.sole_velocity[rows, 1 - b.anchor]
    assert case == 'stand' or np.max(np.abs(other)) > 0.1  # the other foot does move


@pytest.mark.parametrize('case', CASES)
def test_zmp_is_the_centre_of_pressure_of_the_contact_wrench(results, case):
    b, ref = results[case]
    ok = np.isfinite(b.zmp[:, 0])
    assert ok.mean() > 0.5
    feet, soles, ground = b.foot_wrenches[ok], b.soles[ok], b.ground[ok]
    f, n = feet[..., :3], feet[..., 3:]
    # Each foot's COP from its own wrench (about its sole point) on the ground plane.
    height = ground[:, None] - soles[..., 2]
    with np.errstate(divide='ignore', invalid='ignore'):
        cop = np.stack([soles[..., 0] + (height * f[..., 0] - n[..., 1]) / f[..., 2],
                        soles[..., 1] + (height * f[..., 1] + n[..., 0]) / f[..., 2]], axis=-1)
    contact = b.contact[ok]
    carrying = f[..., 2] > 0.0          # (a foot in contact may carry nothing: t = 0 or 1)
    assert np.max(np.abs(cop[carrying] - b.cop[ok][carrying][:, :2])) < EXACT_LENGTH
    assert np.all(contact[carrying]) and np.all(np.isfinite(b.cop[ok][contact]))
    assert np.all(np.isnan(b.cop[ok][~contact])) and np.all(feet[~contact] == 0.0)
    weighted = np.einsum('nk,nki->ni', f[..., 2], np.where(carrying[..., None], cop, 0.0))
    assert np.max(np.abs(weighted / f[..., 2].sum(axis=1)[:, None] - b.zmp[ok, :2])) \
        < EXACT_LENGTH
    # The feet's wrenches sum to the total one (moments moved to the base_link origin).
    total = np.sum(np.concatenate([f, n + np.cross(soles, f)], axis=-1), axis=1)
    assert np.max(np.abs(total - b.wrench[ok])) < EXACT_FORCE
    assert np.all(f[..., 2][contact] >= 0.0)


@pytest.mark.parametrize('case', CASES)
def test_zmp_equals_the_one_from_the_centroidal_momentum_rate(results, case):
    b, ref = results[case]
    ok = np.isfinite(b.zmp[:, 0])
    zmp = _zmp_of(ref.centroidal_wrench[ok], b.ground[ok])
    assert np.max(np.abs(zmp - b.zmp[ok])) < EXACT_LENGTH
    assert np.all(b.zmp[ok, 2] == b.ground[ok])


def test_zmp_is_nan_without_a_push_from_the_ground(model, pin_model):
    # Both straight legs whip their knees at 6 rad/s: the soles' centripetal acceleration
    # (36 * 0.817 m/s^2 up, relative to the hips) exceeds g, so the world pulls the base down
    # faster than it falls: f_z < 0, which no ground can give.
    qd = np.zeros(12)
    qd[[3, 9]] = 6.0
    b = balance_samples(model, np.zeros(12), qd, np.zeros(12))
    assert b.wrench[0, 2] < 0.0
    assert np.isnan(b.zmp[0]).all() and np.isnan(b.margin[0])
    ref = free_flyer_reference(pin_model, model.joint_names, [], np.zeros((1, 12)), qd[None],
                               np.zeros((1, 12)), b.base_velocity, b.base_acceleration)
    assert np.max(np.abs(b.wrench - ref.wrench)) < EXACT_FORCE


def _static_poses(model):
    """Name -> q (12,) at rest: stand, the kick's chamber pose, a walk double-support pose."""
    kick = plan_motion('kick', model=model)
    chamber = kick.sample(kick.starts[1]).q[0]
    walk = plan_motion('walk', model=model)
    at_poses = walk.sample(walk.boundaries).q
    b = balance_samples(model, at_poses, np.zeros_like(at_poses), np.zeros_like(at_poses))
    apart = np.abs(b.soles[:, LEFT, 0] - b.soles[:, RIGHT, 0]) > 0.1
    double = np.flatnonzero(np.all(b.contact, axis=1) & apart)
    assert double.size > 0
    return {'stand': np.tile(model.named_poses['stand'], 2), 'kick chamber': chamber,
            'walk double support': at_poses[double[0]]}


def test_static_pose_zmp_is_the_ground_projection_of_the_com(model):
    for name, q in _static_poses(model).items():
        b = balance_samples(model, q, np.zeros(12), np.zeros(12))
        assert np.max(np.abs(b.zmp[0, :2] - b.com[0, :2])) < EXACT_LENGTH, name
        assert b.zmp[0, 2] == b.ground[0]
        assert np.max(np.abs(b.base_acceleration)) < 1e-12
        assert b.wrench[0, 2] == pytest.approx(250.0 * model.gravity, rel=1e-12)


def test_stand_margin_and_polygon(model):
    b = balance_samples(model, np.zeros(12), np.zeros(12), np.zeros(12))
    half_length, half_width = model.sole.length / 2, model.sole.width / 2
    hip = abs(model.leg('left').a[0])
    assert b.contact.all() and b.margin[0] == pytest.approx(half_length, abs=1e-12)
    assert half_length < hip + half_width                   # x is the nearer edge
    polygon = support_polygon(model, b.soles[0], b.contact[0])
    expected = [[-half_length, -hip - half_width], [half_length, -hip - half_width],
                [half_length, hip + half_width], [-half_length, hip + half_width]]
    np.testing.assert_allclose(polygon, expected, atol=1e-15)
    # The left foot alone: its rectangle, and the ZMP (0, 0) outside it by hip - half width.
    alone = support_polygon(model, b.soles[0], [True, False])
    assert polygon_margin(alone, [0.0, 0.0]) == pytest.approx(-(hip - half_width), abs=1e-15)


def test_polygon_margin_hand_made_cases():
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    cases = {(1.0, 0.5): 0.5,              # centre: nearest edges the long ones
             (1.9, 0.5): 0.1,              # inside, near the right edge
             (3.0, 0.5): -1.0,             # outside, facing the right edge
             (1.0, 0.0): 0.0,              # on an edge
             (2.0, 1.0): 0.0,              # on a corner
             (5.0, 5.0): -5.0,             # outside, nearest the corner (2, 1): 3-4-5
             (-0.3, -0.4): -0.5}           # outside, nearest the corner (0, 0)
    points = np.array(list(cases))
    np.testing.assert_allclose(polygon_margin(square, points), list(cases.values()), atol=1e-15)
    # Repeated and collinear vertices (the padded form of support_vertices) change nothing.
    padded = square[[0, 1, 1, 2, 3, 3]]
    padded = np.insert(padded, 1, [1.0, 0.0], axis=0)
    np.testing.assert_allclose(polygon_margin(padded, points), list(cases.values()), atol=1e-15)
    # Vectorised over polygons too: one polygon per point.
    shifted = square[None] + np.array([[0.0, 0.0], [10.0, 0.0]])[:, None]
    np.testing.assert_allclose(polygon_margin(shifted, [[1.0, 0.5], [11.9, 0.5]]), [0.5, 0.1],
                               atol=1e-12)


def test_double_support_polygon_is_the_convex_hull_of_the_two_soles(model):
    # Against the hull's definition: a convex CCW polygon whose vertices are corners of the two
    # rectangles and that contains all eight corners is their convex hull.
    rng = np.random.default_rng(4)
    half = np.array([model.sole.length, model.sole.width]) / 2
    soles = rng.uniform(-0.4, 0.4, (500, 2, 2))
    soles[:50, 1, 0] = soles[:50, 0, 0]                    # side by side (d along y)
    soles[50:100, 1, 1] = soles[50:100, 0, 1]              # one behind the other (d along x)
    contact = np.ones((500, 2), dtype=bool)
    vertices = support_vertices(soles, contact, half)
    corners = balance_module.rectangle_corners(soles, half).reshape(500, 8, 2)
    margins = polygon_margin(vertices[:, None], corners)
    assert np.all(margins >= -1e-15)                       # all eight inside or on
    distance = np.min(np.linalg.norm(vertices[:, :, None] - corners[:, None], axis=-1), axis=-1)
    assert np.all(distance == 0.0)
    e = np.roll(vertices, -1, axis=1) - vertices
    turn = e[:, :, 0] * np.roll(e, -1, axis=1)[:, :, 1] - e[:, :, 1] * np.roll(e, -1, axis=1)[
        :, :, 0]
    assert np.all(turn >= -1e-15)                          # convex, counterclockwise
    area = 0.5 * np.sum(vertices[:, :, 0] * np.roll(vertices[:, :, 1], -1, axis=1)
                        - np.roll(vertices[:, :, 0], -1, axis=1) * vertices[:, :, 1], axis=1)
    d = soles[:, 1] - soles[:, 0]
    swept = 4 * half[0] * half[1] + 2 * (np.abs(d[:, 0]) * half[1] + np.abs(d[:, 1]) * half[0])
    np.testing.assert_allclose(area, swept, rtol=1e-12)   # rectangle swept along d


def test_lean_single_sample_path_gives_the_same_numbers(model, samples):
    for case in ('random', 'mirrored', 'walk', 'kick'):
        _, Q, QD, QDD = samples[case]
        batch = balance_samples(model, Q, QD, QDD)
        for k in range(0, len(Q), 7):
            one = balance_sample(model, Q[k], QD[k], QDD[k])
            for name in batch.__dataclass_fields__:
                ours, theirs = (np.asarray(getattr(b, name)[i], dtype=float)
                                for b, i in ((one, 0), (batch, k)))
                np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9, err_msg=name)


def test_single_sample_shapes_and_bad_inputs(model):
    b = balance_samples(model, np.zeros(12), np.zeros(12), np.zeros(12))
    assert b.loaded_torques.shape == (1, 12) and b.foot_wrenches.shape == (1, 2, 6)
    with pytest.raises(DynamicsInputError):
        balance_samples(model, np.zeros((2, 12)), np.zeros((3, 12)), np.zeros((2, 12)))
    with pytest.raises(DynamicsInputError):
        balance_samples(model, np.zeros(6), np.zeros(6), np.zeros(6))
    with pytest.raises(DynamicsInputError):
        balance_sample(model, [np.nan] * 12, [0.0] * 12, [0.0] * 12)
    with pytest.raises(DynamicsInputError):
        support_polygon(model, np.zeros((2, 3)), [False, False])


def test_loaded_torques_differ_from_the_hanging_ones_where_the_foot_carries(model, results,
                                                                            samples):
    # The stand: straight legs under the load, the report model's torque is zero and so are
    # the loaded ones (the ground force acts along each leg). The kick: the support leg's
    # torques carry the robot, the kicking leg's (in the air) stay the hanging ones.
    b, _ = results['stand']
    assert np.max(np.abs(b.loaded_torques)) < 1e-9
    b, _ = results['kick']
    _, Q, QD, QDD = samples['kick']
    hanging = rnea_robot(model, Q, QD, QDD)
    air = ~b.contact[:, RIGHT]
    assert air.any() and np.all(b.anchor[air] == LEFT)
    # In the air the right leg sees only the base's acceleration, which the stand foot makes 0.
    assert np.max(np.abs(b.base_acceleration[air])) < 1e-12
    assert np.max(np.abs(b.loaded_torques[air][:, 6:] - hanging[air][:, 6:])) < EXACT_FORCE
    assert np.max(np.abs(b.loaded_torques[air][:, :6] - hanging[air][:, :6])) > 100.0


def test_world_path_keeps_the_anchor_fixed_and_the_floor_at_zero(model, results, samples):
    for case in MOTIONS:
        t = samples[case][0]
        b, _ = results[case]
        base, footprints = world_path(t, b)
        rows = np.arange(len(t))
        anchored = base + b.soles[rows, b.anchor]
        assert np.max(np.abs(anchored[:, 2])) < 1e-12, case
        for k in np.flatnonzero(np.diff(b.anchor) == 0):
            assert np.max(np.abs(anchored[k + 1] - anchored[k])) < 1e-12, (case, k)
        assert np.allclose(base[0, :2], 0.0)
        step = np.max(np.linalg.norm(np.diff(base[:, :2], axis=0), axis=1))
        assert step < 2.0 * PLAN_DT, case                       # continuous (< 2 m/s)
        # Trapezoidal integration of the base velocity gives the path to O(dt^2).
        integrated = np.concatenate([[0.0], np.cumsum(
            0.5 * (b.base_velocity[1:, 0] + b.base_velocity[:-1, 0]) * np.diff(t))])
        assert np.max(np.abs(integrated - base[:, 0])) < 5e-3, case
        assert [fp[1] for fp in footprints] == sorted(fp[1] for fp in footprints)
        for leg, t0, t1, xy in footprints:
            assert leg in registry.LEGS and t0 <= t1 and xy.shape == (2,)
    # The walk moves forward: each new footprint lands ahead of the one before.
    base, footprints = world_path(samples['walk'][0], results['walk'][0])
    xs = [xy[0] for _, _, _, xy in footprints]
    assert xs[-1] - xs[0] > 0.5 and np.all(np.diff(xs) > -1e-6)
    assert {fp[0] for fp in footprints} == set(registry.LEGS)


@pytest.mark.parametrize('interpolation', ['cubic', 'quintic'])
def test_walk_balanced_keeps_the_zmp_20_mm_inside_at_every_millisecond(model, interpolation):
    # Issue 15 item 4, checked by this package's own Newton-Euler (the planner corrects its
    # cart-table with pinocchio): the whole plan from stand, the squat and the rise included.
    settings = {'interpolation': interpolation}
    balanced = plan_motion(registry.MOTION_WALK_BALANCED, settings, model=model).tabulate(0.001)
    b = balance_samples(model, balanced.q, balanced.qd, balanced.qdd)
    assert np.all(np.isfinite(b.margin)) and b.margin.min() >= 0.020, b.margin.min()
    assert np.all(b.contact.any(axis=1)) and (~b.contact.all(axis=1)).any()
    # The report's walk, from the same stand: its ZMP leaves the support polygon.
    walk = plan_motion(registry.MOTION_WALK, settings, model=model).tabulate(0.001)
    assert np.nanmin(balance_samples(model, walk.q, walk.qd, walk.qdd).margin) < 0.0
