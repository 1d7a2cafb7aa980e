"""pinocchio rnea on the URDF model (hubo_description.urdf) against hubo_dynamics' torques."""

from hubo_description import registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_dynamics.robot import rnea_robot
import numpy as np
import pinocchio as pin

MODEL = load_model()


def test_rnea_on_the_urdf_equals_the_suites_torques():
    # Gravity convention: the suite enters gravity as a base acceleration of +g along z of
    # dh_base (report section E); base_link's z is the same axis (up), so in pinocchio's terms
    # the model's gravity is (0, 0, -g) in base_link, the URDF's root.
    urdf_model = pin.buildModelFromXML(robot_urdf(MODEL))
    urdf_model.gravity = pin.Motion(np.array([0.0, 0.0, -MODEL.gravity]), np.zeros(3))
    data = urdf_model.createData()
    idx = [urdf_model.idx_qs[urdf_model.getJointId(name)] for name in MODEL.joint_names]
    vidx = [urdf_model.idx_vs[urdf_model.getJointId(name)] for name in MODEL.joint_names]
    rng = np.random.default_rng(31)
    lower = np.concatenate([MODEL.leg(s).lower for s in registry.LEGS])
    upper = np.concatenate([MODEL.leg(s).upper for s in registry.LEGS])
    Q = rng.uniform(lower, upper, (500, 12))
    QD, QDD = rng.uniform(-3.0, 3.0, (2, 500, 12))
    expected = rnea_robot(MODEL, Q, QD, QDD)
    q, v, a = (pin.neutral(urdf_model), np.zeros(urdf_model.nv), np.zeros(urdf_model.nv))
    worst = 0.0
    for k in range(len(Q)):
        q[idx], v[vidx], a[vidx] = Q[k], QD[k], QDD[k]
        tau = pin.rnea(urdf_model, data, q, v, a)[vidx]
        worst = max(worst, np.max(np.abs(tau - expected[k])))
    assert worst <= 1e-9, worst
