"""Newton-Euler core: worked examples, pinocchio cross-check, physics and energy checks."""

import doctest

from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics import energy, rnea as rnea_module, rnea_codegen, robot
from hubo_dynamics.energy import mechanical_energy
from hubo_dynamics.leg_dynamics import DynamicsInputError, LegDynamics
from hubo_dynamics.pinocchio_reference import build_leg_model, rnea_loop
from hubo_dynamics.rnea import rnea, rnea_batch, rnea_fast, rnea_general
from hubo_dynamics.robot import rnea_robot, robot_dynamics
import numpy as np
import pinocchio as pin
import pytest

EXACT = 1e-9  # N m: agreement of two exact computations
LEGS = registry.LEGS


@pytest.fixture(scope='module')
def model():
    return load_model()


def _samples(n, seed, scale=(1.5, 3.0, 10.0)):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-s, s, (n, 6)) for s in scale)


def test_docstring_examples():
    assert doctest.testmod(rnea_module).failed == 0


@pytest.mark.parametrize('module', [energy, robot])
def test_docstring_examples_of_energy_and_robot(module):
    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.parametrize('leg_name', LEGS)
def test_tilted_straight_leg_closed_form(model, leg_name):
    # q3 tilts the straight leg (links along -x_i, pointing down) about the hip pitch axis: each
    # pitch joint holds g sin(q3) sum(m_k * depth of COM k below the joint), nothing else moves.
    leg = model.leg(leg_name)
    q3 = 0.5
    tau = rnea(leg, [0, 0, q3, 0, 0, 0], np.zeros(6), np.zeros(6))
    joint_depth = np.concatenate([[0.0, 0.0, 0.0], np.cumsum(-leg.a[3:5])])  # joints 1..5
    joint_depth = np.append(joint_depth, joint_depth[-1])  # ankle roll shares the ankle origin
    com_depth = joint_depth - leg.link_com[:, 0]
    lever = [com_depth[j:] - joint_depth[j] for j in (2, 3, 4)]
    moment = [model.gravity * np.sin(q3) * np.sum(leg.link_mass[j:] * arm)
              for j, arm in zip((2, 3, 4), lever)]
    np.testing.assert_allclose(tau, [0, 0, *moment, 0], atol=EXACT)
    assert np.all(leg.link_com[:, 1:] == 0.0) and np.all(leg.d == 0.0)  # geometry assumed


@pytest.mark.parametrize('leg_name', LEGS)
@pytest.mark.parametrize('gravity', [None, 0.0, 3.7])
def test_matches_pinocchio(model, leg_name, gravity):
    Q, QD, QDD = _samples(300, seed=7)
    ours = rnea_batch(model.leg(leg_name), Q, QD, QDD, gravity=gravity)
    ref = rnea_loop(build_leg_model(leg_name, gravity=gravity), Q, QD, QDD)
    assert np.max(np.abs(ours - ref)) < EXACT


@pytest.mark.parametrize('leg_name', LEGS)
def test_mass_override_matches_pinocchio(model, leg_name):
    masses = np.array([1.0, 2.5, 9.0, 6.0, 0.0, 3.0])
    Q, QD, QDD = _samples(100, seed=3)
    ours = rnea_batch(LegDynamics.from_leg(model.leg(leg_name), masses), Q, QD, QDD)
    ref = rnea_loop(build_leg_model(leg_name, link_mass=masses), Q, QD, QDD)
    assert np.max(np.abs(ours - ref)) < EXACT


@pytest.mark.parametrize('leg_name', LEGS)
def test_single_fast_and_batch_agree(model, leg_name):
    dyn = LegDynamics.from_leg(model.leg(leg_name))
    Q, QD, QDD = _samples(50, seed=11)
    batch = rnea_batch(dyn, Q, QD, QDD)
    single = np.array([rnea(dyn, *x) for x in zip(Q, QD, QDD)])
    fast = np.array([rnea_fast(dyn, *x) for x in zip(Q, QD, QDD)])
    assert np.max(np.abs(batch - single)) < EXACT
    assert np.max(np.abs(fast - single)) < EXACT


@pytest.mark.parametrize('leg_name', LEGS)
def test_static_torque_is_the_gravity_torque(model, leg_name):
    Q, QD, QDD = _samples(100, seed=5)
    zero = np.zeros_like(Q)
    static = rnea_batch(model.leg(leg_name), Q, zero, zero)
    pm = build_leg_model(leg_name)
    data = pm.createData()
    gravity_ref = np.array([pin.computeGeneralizedGravity(pm, data, q).copy() for q in Q])
    assert np.max(np.abs(static - gravity_ref)) < EXACT
    # Gravity enters linearly: full - (same motion without gravity) = the static torque.
    full = rnea_batch(model.leg(leg_name), Q, QD, QDD)
    no_gravity = rnea_batch(model.leg(leg_name), Q, QD, QDD, gravity=0.0)
    assert np.max(np.abs(full - no_gravity - static)) < EXACT


@pytest.mark.parametrize('leg_name', LEGS)
def test_hip_yaw_carries_no_gravity_torque(model, leg_name):
    # z1 = z0 is vertical for every q: gravity has no moment about it.
    Q, _, _ = _samples(500, seed=9, scale=(np.pi, 1.0, 1.0))
    zero = np.zeros_like(Q)
    static = rnea_batch(model.leg(leg_name), Q, zero, zero)
    assert np.max(np.abs(static[:, 0])) < EXACT
    assert np.max(np.abs(static[:, 1:])) > 1.0  # the other joints do carry weight


@pytest.mark.parametrize('leg_name', LEGS)
def test_stand_pose_gives_zero_torque(model, leg_name):
    # At q = 0 the leg hangs straight down: every COM lies on the vertical line through the hip,
    # which meets every joint axis, so the weight has no moment about any axis.
    tau = rnea(model.leg(leg_name), model.named_poses['stand'], np.zeros(6), np.zeros(6))
    assert np.max(np.abs(tau)) < 1e-12


@pytest.mark.parametrize('leg_name', LEGS)
def test_energy_matches_pinocchio(model, leg_name):
    Q, QD, _ = _samples(20, seed=2)
    kin, pot = mechanical_energy(model.leg(leg_name), Q, QD)
    pm = build_leg_model(leg_name)
    data = pm.createData()
    np.testing.assert_allclose(kin, [pin.computeKineticEnergy(pm, data, q, v)
                                     for q, v in zip(Q, QD)], atol=1e-10)
    # pinocchio's potential is - sum m g . c = sum m g z_c too
    np.testing.assert_allclose(pot, [pin.computePotentialEnergy(pm, data, q) for q in Q],
                               atol=1e-10)


@pytest.mark.parametrize('leg_name', LEGS)
def test_power_equals_rate_of_mechanical_energy(model, leg_name):
    # Cubic blend q(t) = q0 + (qf - q0)(3 s^2 - 2 s^3), s = t / T, sampled finely.
    T, dt = 1.0, 1e-4
    t = np.arange(0.0, T + dt / 2, dt)
    s = t / T
    q0 = np.array([0.1, -0.2, 0.3, 0.2, -0.4, 0.1])
    qf = np.array([-0.3, 0.25, -0.6, 1.2, 0.5, -0.2])
    dq = qf - q0
    Q = q0 + np.outer(3 * s ** 2 - 2 * s ** 3, dq)
    QD = np.outer((6 * s - 6 * s ** 2) / T, dq)
    QDD = np.outer((6 - 12 * s) / T ** 2, dq)
    tau = rnea_batch(model.leg(leg_name), Q, QD, QDD)
    kin, pot = mechanical_energy(model.leg(leg_name), Q, QD)
    power = np.einsum('ni,ni->n', tau, QD)
    rate = np.gradient(kin + pot, dt, edge_order=2)
    assert np.max(np.abs(power - rate)[2:-2]) < 1e-5 * np.max(np.abs(power))


def test_robot_helper_orders_the_suite_joints(model):
    Q, QD, QDD = (np.hstack(pair) for pair in zip(_samples(10, 1), _samples(10, 2)))
    tau = rnea_robot(model, Q, QD, QDD)
    assert tau.shape == (10, 12)
    np.testing.assert_allclose(tau[:, :6], rnea_batch(model.leg('left'), Q[:, :6], QD[:, :6],
                                                      QDD[:, :6]), atol=EXACT)
    np.testing.assert_allclose(tau[:, 6:], rnea_batch(model.leg('right'), Q[:, 6:], QD[:, 6:],
                                                      QDD[:, 6:]), atol=EXACT)
    legs = robot_dynamics(model, {'left': np.ones(6)})
    light = rnea_robot(model, Q, QD, QDD, legs=legs)
    np.testing.assert_allclose(light[:, 6:], tau[:, 6:], atol=EXACT)
    assert np.max(np.abs(light[:, :6] - tau[:, :6])) > 1.0


def test_bad_inputs_raise(model):
    leg = model.leg('left')
    with pytest.raises(DynamicsInputError):
        rnea_batch(leg, np.zeros((3, 5)), np.zeros((3, 5)), np.zeros((3, 5)))
    with pytest.raises(DynamicsInputError):
        rnea_batch(leg, np.zeros((3, 6)), np.zeros((2, 6)), np.zeros((3, 6)))
    with pytest.raises(DynamicsInputError):
        LegDynamics.from_leg(leg, [1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
    with pytest.raises(DynamicsInputError):
        rnea_robot(model, np.zeros(6), np.zeros(6), np.zeros(6))


@pytest.mark.parametrize('leg_name', LEGS)
def test_generated_kernel_equals_the_generic_recursion(model, leg_name):
    dyn = LegDynamics.from_leg(model.leg(leg_name))
    Q, QD, QDD = _samples(64, seed=21)
    theta = Q.T + dyn.theta_offset[:6, None]
    generic = rnea_codegen._recursion(dyn.sparse, np.cos(theta), np.sin(theta), QD.T, QDD.T, 9.8)
    traced = dyn.kernel(*np.cos(theta), *np.sin(theta), *QD.T, *QDD.T, 9.8)
    np.testing.assert_allclose(np.array(traced), np.array(generic), rtol=0, atol=1e-12)
    assert 'for ' not in dyn.kernel.source and dyn.kernel.source.startswith('def kernel(')


@pytest.mark.parametrize('side', registry.LEGS)
def test_inlined_kernel_is_bit_for_bit_the_traced_one(side):
    # Writing single-use temporaries into their use keeps every operation and operand: the
    # same floats, not merely close ones, on floats and on arrays.
    leg = LegDynamics.from_leg(load_model().leg(side))
    plain = rnea_codegen.compile_kernel(leg.sparse, inline=False)
    assert leg.kernel.source.count('\n') < plain.source.count('\n') / 2
    rng = np.random.default_rng(8)
    theta, qd, qdd = rng.uniform(-3.0, 3.0, (3, 6, 500))
    args = (*np.cos(theta), *np.sin(theta), *qd, *qdd, 9.81)
    np.testing.assert_array_equal(np.array(leg.kernel(*args)), np.array(plain(*args)))
    for k in range(50):
        one = [float(a[k]) for a in args[:-1]] + [9.81]
        assert leg.kernel(*one) == plain(*one)


# The generalised recursion: a translating base and a loaded foot (issue 15) -------------------

def _leg_with_sole(model, leg_name):
    """Pinocchio leg model (raw-YAML reference) plus its foot tip as the frame 'sole'."""
    from hubo_description.urdf import dh_origin
    leg = model.leg(leg_name)
    pm = build_leg_model(leg_name)
    R, p = dh_origin(leg.alpha[6], leg.a[6], leg.theta_offset[6], leg.d[6])
    sole = pm.addFrame(pin.Frame('sole', pm.njoints - 1, pin.SE3(R, p), pin.FrameType.OP_FRAME))
    return pm, sole


@pytest.mark.parametrize('leg_name', LEGS)
def test_general_recursion_without_motion_of_the_base_is_the_report_one(model, leg_name):
    from hubo_kinematics.kinematics import foot_position
    Q, QD, QDD = _samples(200, seed=31)
    out = rnea_general(model.leg(leg_name), Q, QD, QDD, [0.0, 0.0, model.gravity])
    assert np.max(np.abs(out.torques - rnea_batch(model.leg(leg_name), Q, QD, QDD))) < EXACT
    assert np.max(np.abs(out.sole_position - foot_position(leg_name, Q))) < 1e-12
    assert out.mass == pytest.approx(np.sum(model.leg(leg_name).link_mass), abs=1e-12)


@pytest.mark.parametrize('leg_name', LEGS)
def test_general_recursion_matches_pinocchio(model, leg_name):
    # Per sample: gravity = minus the base acceleration (a base accelerating at B in a world
    # without gravity is the fixed base under gravity -B), the foot's load as fext on joint 6.
    Q, QD, QDD = _samples(100, seed=37)
    rng = np.random.default_rng(38)
    base = rng.uniform(-15.0, 15.0, (100, 3))
    force, moment = rng.uniform(-800.0, 800.0, (100, 3)), rng.uniform(-100.0, 100.0, (100, 3))
    out = rnea_general(model.leg(leg_name), Q, QD, QDD, base, force, moment)
    pm, sole = _leg_with_sole(model, leg_name)
    data = pm.createData()
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    last = pm.njoints - 1
    for k in range(len(Q)):
        pm.gravity = pin.Motion(-base[k], np.zeros(3))
        pin.forwardKinematics(pm, data, Q[k], QD[k], QDD[k])
        pin.updateFramePlacements(pm, data)
        at = data.oMf[sole].translation
        fext = [pin.Force.Zero() for _ in range(pm.njoints)]
        at_origin = pin.Force(force[k], moment[k] + np.cross(at, force[k]))
        fext[last] = data.oMi[last].actInv(at_origin)
        tau = pin.rnea(pm, data, Q[k], QD[k], QDD[k], fext)
        assert np.max(np.abs(out.torques[k] - tau)) < EXACT
        base_wrench = data.oMi[1].act(data.f[1])             # what frame 0 exerts on link 1
        assert np.max(np.abs(out.base_force[k] - base_wrench.linear)) < EXACT
        assert np.max(np.abs(out.base_moment[k] - base_wrench.angular)) < EXACT
        assert np.max(np.abs(out.sole_position[k] - at)) < 1e-12
        assert np.max(np.abs(out.sole_velocity[k]
                             - pin.getFrameVelocity(pm, data, sole, world).linear)) < 1e-12
        assert np.max(np.abs(out.sole_acceleration[k] - pin.getFrameClassicalAcceleration(
            pm, data, sole, world).linear)) < 1e-10
        com = pin.centerOfMass(pm, data, Q[k])
        assert np.max(np.abs(out.com[k] - com)) < 1e-12


@pytest.mark.parametrize('leg_name', LEGS)
def test_load_enters_as_minus_j_transpose(model, leg_name):
    # tau = rnea - J^T (f, m): J's rows the foot tip's linear (hubo_kinematics) and angular
    # (the joint axes) Jacobians in dh_base.
    from hubo_kinematics.kinematics import joint_axes, position_jacobian
    Q, QD, QDD = _samples(50, seed=41)
    rng = np.random.default_rng(42)
    base = rng.uniform(-5.0, 15.0, (50, 3))
    force, moment = rng.uniform(-500.0, 500.0, (2, 50, 3))
    leg = model.leg(leg_name)
    free = rnea_general(leg, Q, QD, QDD, base).torques
    loaded = rnea_general(leg, Q, QD, QDD, base, foot_force=force, foot_moment=moment).torques
    J = position_jacobian(leg_name, Q)
    Z = joint_axes(leg_name, Q)
    expected = (free - np.einsum('nij,ni->nj', J, force) - np.einsum('nji,ni->nj', Z, moment))
    assert np.max(np.abs(loaded - expected)) < EXACT
    assert np.max(np.abs(loaded - free)) > 10.0


@pytest.mark.parametrize('leg_name', LEGS)
def test_general_kernel_equals_the_generic_recursion(model, leg_name):
    dyn = LegDynamics.from_leg(model.leg(leg_name))
    constants = rnea_module.general_constants(dyn)
    Q, QD, QDD = _samples(64, seed=43)
    rng = np.random.default_rng(44)
    base, force, moment = rng.uniform(-10.0, 10.0, (3, 3, 64))
    theta = Q.T + dyn.theta_offset[:6, None]
    generic = rnea_module.general_recursion(constants, np.cos(theta), np.sin(theta), QD.T,
                                            QDD.T, base, (force, moment))
    kernel = rnea_module.general_kernel(constants, True)
    traced = kernel(*np.cos(theta), *np.sin(theta), *QD.T, *QDD.T, *base, *force, *moment)
    np.testing.assert_allclose(np.array(traced), np.array(generic), rtol=0, atol=1e-12)
    assert 'for ' not in kernel.source
    columns = (*np.cos(theta), *np.sin(theta), *QD.T, *QDD.T, *base, *force, *moment)
    one = kernel(*[float(x[0]) for x in columns])
    np.testing.assert_allclose(one, np.array(traced)[:, 0], rtol=0, atol=1e-12)


def test_general_recursion_bad_inputs_raise(model):
    leg = model.leg('left')
    with pytest.raises(DynamicsInputError):
        rnea_general(leg, np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((2, 3)))
    with pytest.raises(DynamicsInputError):
        rnea_general(leg, np.zeros(6), np.zeros(6), np.zeros(6), [0.0, 0.0, np.inf])
    with pytest.raises(DynamicsInputError):
        rnea_general(leg, np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(3),
                     foot_force=np.zeros(2))
