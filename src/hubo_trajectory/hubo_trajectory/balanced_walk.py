"""
The balanced walk ``walk_balanced``: ZMP preview control on the cart-table model (issue 15).

The report's walk keeps the pelvis centred between the hips, so in single support the whole-body
ZMP lies about 125 mm beside the support sole's centre, outside the 230 mm wide sole. This walk
moves the pelvis over the support foot so that the multibody ZMP stays inside the support
polygon with a margin (``min_margin`` of ``config/balanced_walk.yaml``, 20 mm):

1. **Footsteps** in a world frame (floor z = 0, x forward, y left, no rotation of the pelvis):
   the feet keep their hip's lateral offset; a pass starts with both feet side by side under the
   hips, makes ``steps`` swings (left first; the first to one step length ahead, each next one
   to one step length beyond the other foot, the last one closing beside it) and ends side by
   side, ``(steps - 1) * step_length`` further on. Step length, step height and the crouch come
   from the walk settings (``walk.*``, gait.yaml); the pelvis stays at the crouch height.
2. **Timing**: a hold at rest, then double support (both feet still, the ZMP reference moving to
   the first support sole), single supports (the swing foot from its old to its new footstep: x
   by the Hermite blend s(t), z = step_height * b(s), b = 16 s^2 (1-s)^2 for the cubic and
   64 s^3 (1-s)^3 for the quintic: 0 with zero velocity (and acceleration) at both ends) and
   double supports between them, and a final double support and hold back at the midpoint.
3. **ZMP reference**: the support sole's centre during single support, blended by s(t) from sole
   to sole during double support, shifted by the horizontal COM offset of the crouch pose (so the
   pelvis rests exactly above the feet's midpoint at the start and the end).
4. **COM** (x, y) from preview control (Kajita et al., ICRA 2003): the cart-table model
   ``p = c - z_c / g * c''`` at the whole robot's COM height ``z_c`` in the crouch pose,
   discretised with the COM jerk as input (step ``sample_dt``), the Riccati gains of the
   error-integrating system from ``scipy.linalg.solve_discrete_are`` and ``preview_horizon`` s of
   preview of the future reference.
5. **Pelvis**: the whole-body COM (legs from the DH frames + ``model.bodies``) is offset from the
   pelvis and moves with the legs; the pelvis (x, y) is iterated with the real COM of each
   configuration until that COM is the planned one (``com_tolerance``).
6. **Joints**: feet in base_link = footstep (world) - pelvis (world); both legs from the
   level-foot IK (:mod:`hubo_kinematics.level_foot`) at every sample. The motion is smooth
   inside a phase but not where a foot lands or lifts off (the cubic swing's acceleration jumps
   there), so the joints are one C2 spline per phase (:class:`EndVelocitySpline`, a
   :class:`~hubo_trajectory.plan.SplineSegment` with given end velocities), joined with the
   exact velocities of the boundary, where both feet rest (:func:`_rest_velocities`); the
   pelvis world path is splined the same way. A single C2 spline through all the samples let
   the feet in contact slip by up to 6 mm/s (cubic) after a landing; per phase, under 1e-6 m/s.
7. **Correction** (Kajita's second stage): the multibody ZMP of that motion (pinocchio free-flyer
   ``rnea`` of the URDF, the base at identity orientation moving along the pelvis path) differs
   from the cart-table's (the legs, 68 kg, swing: up to 41 mm along x); the preview control is
   run on the error and its COM added, until the ZMP is within ``zmp_tolerance`` of the
   reference (2 corrections with the defaults, then about 1 mm). The error is faded in over the
   first double support (see below). The margin is then checked at the samples; the plan is
   refused (PlanError) when it is short of ``min_margin``.

Both ends are exactly at rest in the crouch: the preview controller only converges to the final
reference, so what is left at the end of ``end_hold`` (about 0.2 mm) is removed by a quintic
over the end hold (residual position, velocity and acceleration to zero), the same for each
correction. The COM starts to move when the first change of the reference enters the preview
(``start_hold`` >= ``preview_horizon``: from rest, smoothly). The corrections ignore the error of
the start hold (there the ZMP is within a few mm of the soles' midpoint): a controller that sees
an error at once answers with a jump of the COM jerk, which would be the next error. So the
motion loops (``loop=True``): each pass ends where the next one starts (the world frame moves on
with the robot).

Measured (defaults, 5 steps, 11 s per pass): multibody ZMP at least 112 mm (cubic) / 115 mm
(quintic) inside the support polygon at every 1 ms sample (the sole's half width is 115 mm),
feet in contact at rest to 1e-6 m/s, a foot on the ground to 3e-9 m; planning 0.2-0.4 s warm
(two cores shared, pinocchio and scipy imported), about 1.5 s cold.

Units: m, s, kg; world frame as above; joints in the model's 12-joint order. ``scale`` (1/speed)
only rescales time (the contract of the motions); the balance is planned for speed 1.
"""

from dataclasses import dataclass
import functools
import math
import time

from hubo_description import registry
from hubo_description.frames import point_from_dh_base
from hubo_description.hermite import hermite_coefficients, hermite_evaluate, Interpolation
from hubo_description.model import load_model
from hubo_kinematics.exceptions import KinematicsError
from hubo_kinematics.kinematics import link_frames
from hubo_kinematics.level_foot import level_foot_ik
import numpy as np
import yaml

from .exceptions import PlanError
from .gait import crouch_pose as gait_crouch_pose, leg_columns
from .plan import Plan, SplineSegment
from .settings import config_dir, default_settings

CONFIG_FILE = 'balanced_walk.yaml'
MOTION_NAME = getattr(registry, 'MOTION_WALK_BALANCED', 'walk_balanced')
SETTING_PREFIX = MOTION_NAME + '.'
# Keys of balanced_walk.yaml and their types (each may be overridden by walk_balanced.<key>).
CONFIG_TYPES = {'steps': int, 'single_support': float, 'double_support': float,
                'start_hold': float, 'end_hold': float, 'sample_dt': float,
                'preview_horizon': float, 'preview_q': float, 'preview_r': float,
                'min_margin': float, 'zmp_tolerance': float, 'max_corrections': int,
                'com_tolerance': float}
PHASE_GRID_TOL = 1e-9        # [s] phase durations must be multiples of sample_dt to this
MAX_PELVIS_ITERATIONS = 30   # pelvis placement: the COM error shrinks > 10x per iteration
DOUBLE, SINGLE = 'double support', 'single support'
PELVIS_AXES = ('x', 'y', 'z')
DIFFERENCE_STEP = 1e-5        # [m] central differences of the analytic IK and the COM
HULL_TOL = 1e-12              # [m] corners this close to an edge's line are on it


@functools.lru_cache(maxsize=4)
def _load_config(path):
    with open(path, encoding='utf-8') as stream:
        return yaml.safe_load(stream)


def balanced_walk_config(settings=None, path=None):
    """
    Return the balanced-walk parameters (dict), balanced_walk.yaml overridden by ``settings``.

    ``settings`` may hold ``walk_balanced.<key>`` entries for any key of the file. Raises
    PlanError for an unknown or invalid value.
    """
    raw = _load_config(str(path or config_dir() / CONFIG_FILE))
    config = {}
    for key, kind in CONFIG_TYPES.items():
        value = (settings or {}).get(SETTING_PREFIX + key, raw[key])
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise PlanError(f'{SETTING_PREFIX}{key} must be a number, got {value!r}')
        if kind is int and float(value) != int(value):
            raise PlanError(f'{SETTING_PREFIX}{key} must be an integer, got {value!r}')
        config[key] = kind(value)
        if not math.isfinite(config[key]) or config[key] < 0.0:
            raise PlanError(f'{SETTING_PREFIX}{key} must be finite and >= 0, got {value!r}')
    if config['steps'] < 2:
        raise PlanError(f'{SETTING_PREFIX}steps must be >= 2 (out and closing), got '
                        f'{config["steps"]}')
    for key in ('single_support', 'double_support', 'sample_dt', 'preview_horizon',
                'preview_q', 'preview_r', 'com_tolerance', 'zmp_tolerance'):
        if not config[key] > 0.0:
            raise PlanError(f'{SETTING_PREFIX}{key} must be > 0, got {config[key]}')
    return config


# --- the cart-table model and preview control (Kajita et al. 2003) -------------------------------

@dataclass(frozen=True)
class PreviewGains:
    """
    Gains of the ZMP preview controller of the cart-table at height ``com_height`` [m].

    ``u_k = -integral * sum_{i<=k} (p_i - pref_i) - state . x_k - sum_j preview_j pref_{k+j}``,
    j = 1..N, with the state x = (c, c', c'') [m, m/s, m/s^2], the input u the jerk [m/s^3] and
    the output p = c - com_height / g * c'' [m] (the cart-table's ZMP). ``A``, ``B``, ``C`` are the
    discrete system of step ``dt`` [s].
    """

    dt: float
    com_height: float
    integral: float
    state: np.ndarray
    preview: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray


def cart_table_system(dt, com_height, gravity):
    """
    Discrete cart-table (A (3, 3), B (3,), C (3,)): x_{k+1} = A x_k + B u_k, p_k = C x_k.

    Exact for a jerk ``u`` constant over each step ``dt`` [s].

    >>> A, B, C = cart_table_system(0.1, 0.9806650, 9.80665)
    >>> A[0].round(6).tolist(), B.round(6).tolist(), C.round(6).tolist()
    ([1.0, 0.1, 0.005], [0.000167, 0.005, 0.1], [1.0, 0.0, -0.1])
    """
    A = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([dt ** 3 / 6.0, dt * dt / 2.0, dt])
    C = np.array([1.0, 0.0, -com_height / gravity])
    return A, B, C


def preview_gains(dt, com_height, gravity, horizon, q_error, r_jerk):
    """
    Return the :class:`PreviewGains` for ``horizon`` [s] of preview (Katayama/Kajita).

    The augmented system (integral of the ZMP error e, increments of the state) is
    ``A~ = [[1, C A], [0, A]]``, ``B~ = [C B, B]``, cost sum q_error e^2 + r_jerk du^2; P solves
    its discrete algebraic Riccati equation, ``K = (r + B~' P B~)^-1 B~' P A~`` gives the
    integral and state gains, and with ``X_1 = -Ac' P I~``, ``X_{j+1} = Ac' X_j`` (Ac = A~ - B~ K,
    I~ = (1, 0, 0, 0)) the preview gains are ``G_1 = -G_i`` and ``G_{j+1} = (r + B~' P B~)^-1
    B~' X_j`` (Kajita et al. 2003, after Katayama et al. 1985).
    """
    from scipy.linalg import solve_discrete_are   # imported here: scipy is slow to import
    A, B, C = cart_table_system(dt, com_height, gravity)
    At = np.zeros((4, 4))
    At[0, 0], At[0, 1:], At[1:, 1:] = 1.0, C @ A, A
    Bt = np.concatenate(([C @ B], B))[:, None]
    Qt = np.zeros((4, 4))
    Qt[0, 0] = q_error
    P = solve_discrete_are(At, Bt, Qt, np.array([[r_jerk]]))
    scale = 1.0 / (r_jerk + float((Bt.T @ P @ Bt)[0, 0]))
    K = scale * (Bt.T @ P @ At)[0]
    Ac = At - Bt @ K[None, :]
    X = -Ac.T @ P @ np.array([1.0, 0.0, 0.0, 0.0])
    n = max(1, int(round(horizon / dt)))
    preview = np.empty(n)
    preview[0] = -K[0]
    for j in range(1, n):
        preview[j] = scale * float(Bt[:, 0] @ X)
        X = Ac.T @ X
    return PreviewGains(dt=dt, com_height=com_height, integral=float(K[0]), state=K[1:].copy(),
                        preview=preview, A=A, B=B, C=C)


def cart_table_preview(reference, gains, start=None):
    """
    COM of the cart-table whose ZMP follows ``reference`` (n, k) [m], k axes (e.g. x, y).

    Starts at rest at ``start`` (k,) (default: the first reference sample); the reference is
    held at its last value beyond the end for the preview. Returns the COM position, velocity,
    acceleration and the cart-table ZMP, each (n, k), at the n samples (step ``gains.dt``).
    """
    reference = np.asarray(reference, dtype=float)
    n, k = reference.shape
    m = gains.preview.size
    # Relative to the start: with a truncated horizon the gains are not exactly translation
    # invariant (state gain + preview gains do not sum to zero), the cart-table is.
    origin = reference[0] if start is None else np.asarray(start, dtype=float)
    relative = reference - origin
    padded = np.concatenate([relative[1:], np.repeat(relative[-1:], m, axis=0)])
    windows = np.lib.stride_tricks.sliding_window_view(padded, m, axis=0)   # (n, k, m)
    feedforward = windows[:n] @ gains.preview                              # (n, k)
    # The closed loop on w_i = (x_i, sum_{j<i} e_j): with e_i = C x_i - pref_i and
    # u_i = -G_i (w_3 + e_i) - G_x x_i - feedforward_i, w_{i+1} = M w_i + N (pref_i, ff_i).
    B, C, gi = gains.B, gains.C, gains.integral
    M = np.zeros((4, 4))
    M[:3, :3] = gains.A - np.outer(B, gi * C + gains.state)
    M[:3, 3] = -gi * B
    M[3, :3], M[3, 3] = C, 1.0
    drive = np.empty((n, 4, k))
    drive[:, :3] = B[None, :, None] * (gi * relative - feedforward)[:, None, :]
    drive[:, 3] = -relative
    w = np.zeros((4, k))
    states = np.empty((n, 4, k))
    for i in range(n):
        states[i] = w
        w = M @ w + drive[i]
    zmp = np.einsum('j,njk->nk', C, states[:, :3]) + origin
    return states[:, 0] + origin, states[:, 1], states[:, 2], zmp


def _settle_end(times, com, com_vel, com_acc, target, window):
    """
    Remove the residual of ``com`` (n, k) at the end: a quintic over the last ``window`` s.

    The quintic is zero with zero velocity and acceleration where the window starts and equals
    the residual position, velocity and acceleration at the end; it is subtracted from the COM.
    Returns the corrected COM position and velocity (n, k) and the residual (k,) [m] removed.
    """
    residual = com[-1] - target
    start = times[-1] - window
    inside = times >= start - 1e-12
    coefficients = hermite_coefficients(np.zeros_like(residual), residual, window,
                                        vf=com_vel[-1], accf=com_acc[-1],
                                        interpolation=Interpolation.QUINTIC)
    h, hd, _ = hermite_evaluate(coefficients, window, times[inside] - start)
    position, velocity = com.copy(), com_vel.copy()
    position[inside] -= h
    velocity[inside] -= hd
    return position, velocity, residual


# --- the robot: COM, multibody ZMP, support polygon ---------------------------------------------

def whole_body_com(model, q):
    """
    COM (n, 3) [m] of the whole robot (legs + ``model.bodies``) in base_link at joints q (n, 12).

    The legs' link COMs from the DH frames (:func:`hubo_kinematics.kinematics.link_frames`).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    moment = np.zeros((q.shape[0], 3))
    total = 0.0
    for body in model.bodies:
        moment += body.mass * body.com
        total += body.mass
    for name in registry.LEGS:
        leg = model.leg(name)
        frames = link_frames(leg, q[:, leg_columns(model, name)], model)[:, 1:7]   # (n, 6, 4, 4)
        coms = (frames[..., :3, :3] @ leg.link_com[:, :, None])[..., 0] + frames[..., :3, 3]
        leg_mass = float(np.sum(leg.link_mass))
        leg_com = np.tensordot(leg.link_mass, coms, axes=(0, 1)) / leg_mass
        moment += leg_mass * point_from_dh_base(leg_com, registry.FRAME_BASE_LINK, model)
        total += leg_mass
    return moment / total


def robot_mass(model):
    """Total mass [kg] of the legs and ``model.bodies``."""
    return (sum(body.mass for body in model.bodies)
            + sum(float(np.sum(model.leg(name).link_mass)) for name in registry.LEGS))


class FreeFlyer:
    """
    Pinocchio free-flyer model of the URDF (the whole robot) and the map of the 12 joints.

    ``pin.buildModelFromXML(robot_urdf(model), pin.JointModelFreeFlyer())``, gravity from the
    model file; its configuration is [base position (3), quaternion (x, y, z, w), joints], its
    velocity [base linear, base angular (local frame), joints].
    """

    def __init__(self, model):
        import pinocchio as pin                     # imported here: only the planner needs it
        from hubo_description.urdf import robot_urdf
        self.pin = pin
        self.model = pin.buildModelFromXML(robot_urdf(model), pin.JointModelFreeFlyer())
        self.model.gravity = pin.Motion(np.array([0.0, 0.0, -model.gravity]), np.zeros(3))
        self.data = self.model.createData()
        ids = [self.model.getJointId(name) for name in model.joint_names]
        self.q_index = np.array([self.model.joints[i].idx_q for i in ids])
        self.v_index = np.array([self.model.joints[i].idx_v for i in ids])
        self.sole_frames = {name: self.model.getFrameId(model.leg(name).sole_frame)
                            for name in registry.LEGS}

    def configuration(self, pelvis, q):
        """Pinocchio q (n, nq): base at ``pelvis`` (n, 3) [m], identity orientation, joints."""
        out = np.zeros((len(q), self.model.nq))
        out[:, :3], out[:, 6] = pelvis, 1.0
        out[:, self.q_index] = q
        return out

    def velocity(self, pelvis_rate, q_rate):
        """Pinocchio v or a (n, nv): base linear rate (n, 3), no rotation, joint rates (n, 12)."""
        out = np.zeros((len(q_rate), self.model.nv))
        out[:, :3] = pelvis_rate
        out[:, self.v_index] = q_rate
        return out


@functools.lru_cache(maxsize=4)
def _free_flyer_cached(source):
    return FreeFlyer(load_model(source))


def free_flyer(model):
    """Return the (cached for the model file's models) :class:`FreeFlyer` of ``model``."""
    if model is load_model(model.source):
        return _free_flyer_cached(str(model.source))
    return FreeFlyer(model)


def multibody_zmp(model, pelvis, pelvis_vel, pelvis_acc, q, qd, qdd):
    """
    Multibody ZMP (n, 2) [m] on the world floor z = 0, and the vertical force (n,) [N].

    The pelvis (base_link) at ``pelvis`` (n, 3) [m] in the world, not rotating, with velocity and
    acceleration (n, 3); joints q, qd, qdd (n, 12). Pinocchio's free-flyer ``rnea`` gives the
    wrench (f, n) the ground must apply, at the base origin in world axes; the ZMP is the floor
    point where its horizontal moment vanishes: ``p = b + ((-b_z f_x - n_y), (n_x - b_z f_y))
    / f_z``.
    """
    ff = free_flyer(model)
    Q = ff.configuration(pelvis, q)
    V = ff.velocity(pelvis_vel, qd)
    A = ff.velocity(pelvis_acc, qdd)
    wrench = np.empty((len(Q), 6))
    for k in range(len(Q)):
        wrench[k] = ff.pin.rnea(ff.model, ff.data, Q[k], V[k], A[k])[:6]
    f, n, b = wrench[:, :3], wrench[:, 3:], np.asarray(pelvis, dtype=float)
    zmp = np.column_stack([b[:, 0] + (-b[:, 2] * f[:, 0] - n[:, 1]) / f[:, 2],
                           b[:, 1] + (n[:, 0] - b[:, 2] * f[:, 1]) / f[:, 2]])
    return zmp, f[:, 2]


def sole_corners(sole):
    """Corners (4, 2) [m] of the sole rectangle about the foot tip (long side along x)."""
    hx, hy = sole.length / 2.0, sole.width / 2.0
    return np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])


def support_margin(zmp, feet, contact, sole):
    """
    Signed distance (n,) [m] of ``zmp`` (n, 2) from the support polygon's boundary (+ inside).

    The polygon is the convex hull of the sole rectangles (:func:`sole_corners`) of the feet in
    ``contact`` (n, 2) bool, at ``feet`` (n, 2, 2) [m] (x, y of the left and right foot tips).
    Inside: the distance to the nearest edge; outside: minus the distance to the polygon; -inf
    with no foot in contact. Vectorised: every pair of the up to 8 corners that has all corners
    on one side is a hull edge.

    >>> from hubo_description.model import load_model
    >>> sole = load_model().sole
    >>> feet = np.array([[[0.0, 0.125], [0.0, -0.125]]])
    >>> support_margin(np.array([[0.0, 0.1]]), feet, np.array([[True, False]]), sole).round(6)
    array([0.09])
    """
    zmp = np.asarray(zmp, dtype=float)
    contact = np.asarray(contact, dtype=bool)
    n = zmp.shape[0]
    corners = np.asarray(feet, dtype=float)[:, :, None, :] + sole_corners(sole)   # (n, 2, 4, 2)
    # A foot not in contact takes the corners of the other one (no change to the hull).
    first = np.where(contact[:, 0], 0, 1)
    use = np.where(contact, np.arange(2)[None, :], first[:, None])
    points = corners[np.arange(n)[:, None], use].reshape(n, 8, 2)
    i, j = np.triu_indices(8, 1)
    start, edge = points[:, i], points[:, j] - points[:, i]                       # (n, 28, 2)
    length = np.linalg.norm(edge, axis=-1)
    safe = np.maximum(length, HULL_TOL)[..., None]
    normal = np.stack([-edge[..., 1], edge[..., 0]], axis=-1) / safe
    side = (np.einsum('npd,nqd->npq', normal, points)
            - np.einsum('npd,npd->np', normal, start)[..., None])       # (n, 28, 8)
    left, right = np.all(side >= -HULL_TOL, axis=-1), np.all(side <= HULL_TOL, axis=-1)
    hull_edge = (length > HULL_TOL) & (left | right)
    inward = np.where(right[..., None], -normal, normal)
    rel = zmp[:, None, :] - start
    distance_in = np.where(hull_edge, np.einsum('npd,npd->np', inward, rel), np.inf).min(axis=-1)
    along = np.clip(np.einsum('npd,npd->np', rel, edge / safe ** 2), 0.0, 1.0)
    gap = np.linalg.norm(rel - along[..., None] * edge, axis=-1)
    distance_out = np.where(hull_edge, gap, np.inf).min(axis=-1)
    margin = np.where(distance_in >= 0.0, distance_in, -distance_out)
    return np.where(contact.any(axis=1), margin, -np.inf)


def anchored_pelvis_motion(model, q, qd, qdd, anchor):
    """
    Pelvis motion in the world that keeps the ``anchor`` foot at rest on the floor (z = 0).

    For a base_link joint motion q, qd, qdd (n, 12) sampled in time order with the anchored (the
    support) leg per sample ``anchor`` (n,) of 'left'/'right': the pelvis does not rotate and
    moves so that the anchored sole stays where it was when it became the anchor (the first
    anchor at x = y = 0 under its position in base_link). Returns the pelvis position, velocity
    and acceleration (n, 3) [m, m/s, m/s^2] and the world foot-tip positions (n, 2, 3) (left,
    right). The foot's base_link velocity J qd and acceleration J qd' + J' qd come from
    pinocchio's frame kinematics with the base at rest.
    """
    ff = free_flyer(model)
    pin = ff.pin
    n = len(q)
    Q = ff.configuration(np.zeros((n, 3)), q)
    V, A = ff.velocity(np.zeros((n, 3)), qd), ff.velocity(np.zeros((n, 3)), qdd)
    feet = np.empty((n, 2, 3))
    feet_vel = np.empty((n, 2, 3))
    feet_acc = np.empty((n, 2, 3))
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for k in range(n):
        pin.forwardKinematics(ff.model, ff.data, Q[k], V[k], A[k])
        for j, name in enumerate(registry.LEGS):
            fid = ff.sole_frames[name]
            feet[k, j] = pin.updateFramePlacement(ff.model, ff.data, fid).translation
            feet_vel[k, j] = pin.getFrameVelocity(ff.model, ff.data, fid, frame).linear
            feet_acc[k, j] = pin.getFrameClassicalAcceleration(ff.model, ff.data, fid,
                                                               frame).linear
    index = np.array([registry.LEGS.index(a) for a in anchor])
    rows = np.arange(n)
    pelvis = np.empty((n, 3))
    anchor_world = np.array([feet[0, index[0], 0], feet[0, index[0], 1], 0.0])
    for k in range(n):
        if k and index[k] != index[k - 1]:
            # The new anchor stays where it is at the switch, seen from the old anchor's pelvis.
            anchor_world = anchor_world - feet[k, index[k - 1]] + feet[k, index[k]]
        pelvis[k] = anchor_world - feet[k, index[k]]
    velocity = -feet_vel[rows, index]
    acceleration = -feet_acc[rows, index]
    return pelvis, velocity, acceleration, pelvis[:, None, :] + feet


# --- piecewise splines, C2 inside each phase -----------------------------------------------------

@dataclass(frozen=True)
class EndVelocitySpline(SplineSegment):
    """
    A :class:`~hubo_trajectory.plan.SplineSegment` whose end velocities are given, not zero.

    A cubic spline through ``positions`` (m, J) at ``times`` (from 0), C2 inside, with velocity
    ``start_velocity`` and ``end_velocity`` (J,) at its ends: consecutive segments join with
    continuous position and velocity (the acceleration may change there, where a foot lands
    or lifts off and the Cartesian path's acceleration changes too).
    """

    start_velocity: np.ndarray = None
    end_velocity: np.ndarray = None

    def __post_init__(self):
        from scipy.interpolate import CubicSpline  # imported here, as SplineSegment does
        times = np.asarray(self.times, dtype=float)
        if times[0] != 0.0 or np.any(np.diff(times) <= 0.0):
            raise PlanError('spline sample times must start at 0 and increase strictly')
        spline = CubicSpline(times, np.asarray(self.positions, dtype=float), axis=0,
                             bc_type=((1, np.asarray(self.start_velocity, dtype=float)),
                                      (1, np.asarray(self.end_velocity, dtype=float))))
        object.__setattr__(self, '_spline', spline)
        object.__setattr__(self, '_breaks', [float(v) for v in spline.x])


def phase_splines(times, values, bounds, velocities, label):
    """
    Segments (list of EndVelocitySpline) through ``values`` (n, J) at ``times`` (n,) [s].

    ``bounds``: the first and last sample index (k0, k1) of each phase, consecutive (k1 of one
    = k0 of the next); ``velocities``: the velocity (J,) at each boundary, len(bounds) + 1 of
    them. The motion is smooth inside a phase but not across a contact change (a foot lands or
    lifts off): one spline per phase, joined with continuous velocity. ``label(i)`` names
    phase i.
    """
    values = np.asarray(values, dtype=float)
    return [EndVelocitySpline(times[k0:k1 + 1] - times[k0], values[k0:k1 + 1], label=label(i),
                              start_velocity=velocities[i], end_velocity=velocities[i + 1])
            for i, (k0, k1) in enumerate(bounds)]


# --- the planner ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class Phase:
    """
    One phase of the walk: [``start``, ``start + duration``] [s] at nominal speed.

    ``kind`` DOUBLE or SINGLE; ``support`` the legs on the ground; ``swing`` the swinging leg
    (None in double support); ``zmp_from``/``zmp_to`` (2,) [m] the ZMP reference at its ends.
    """

    kind: str
    start: float
    duration: float
    support: tuple
    swing: str = None
    zmp_from: np.ndarray = None
    zmp_to: np.ndarray = None

    @property
    def label(self):
        """Return the segment's name, ``walk_balanced: left swing`` or ``...: double support``."""
        return f'{MOTION_NAME}: ' + (f'{self.swing} swing' if self.swing else self.kind)


@dataclass(frozen=True)
class BalancedWalk:
    """
    The planned balanced walk (nominal speed) with what the tests and the bench look at.

    Per planning sample (n,) at ``times`` [s]: ``zmp_reference``, ``com`` (the planned COM after
    the corrections), ``cart_table_com`` (the first stage alone), ``zmp`` (multibody) (n, 2) [m]
    in the world; ``margin`` (n,) [m] of ``zmp`` in the planned support polygon; ``pelvis``
    (n, 3) [m] and ``feet`` (n, 2, 3) [m] (left, right foot tips) in the world; ``contact``
    (n, 2) bool (planned); ``q`` (n, 12) [rad] the IK samples. ``footsteps``: list of (leg,
    (x, y)) in order, the start positions first. ``joints``: the joint motion as a
    :class:`~hubo_trajectory.plan.Plan` (one C2 spline per phase, C1 across them,
    :func:`phase_splines`); ``pelvis_path``: the pelvis world path the same way (3 columns x,
    y, z); ``bounds``: the first and last sample index of each phase. ``com_height`` [m] of the
    cart-table, ``corrections`` run, ``end_residual`` [m] the largest COM residual removed at
    the end, ``planning_time`` [s], ``config`` the parameters used
    (:func:`balanced_walk_config`).
    """

    times: np.ndarray
    phases: tuple
    footsteps: tuple
    zmp_reference: np.ndarray
    cart_table_com: np.ndarray
    com: np.ndarray
    zmp: np.ndarray
    margin: np.ndarray
    pelvis: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    q: np.ndarray
    joints: Plan
    pelvis_path: Plan
    bounds: tuple
    com_height: float
    corrections: int
    end_residual: float
    planning_time: float
    config: dict

    @property
    def duration(self):
        """Duration [s] of one pass at nominal speed."""
        return float(self.times[-1])

    def phase_at(self, t):
        """Return the index (n,) of the phase at each time ``t`` [s] (the later at a boundary)."""
        starts = np.array([p.start for p in self.phases])
        return np.clip(np.searchsorted(starts, np.asarray(t, dtype=float) + 1e-12, 'right') - 1,
                       0, len(self.phases) - 1)


def _blend(interp, duration, tau):
    """Hermite blend s(tau) in [0, 1] over ``duration`` [s] (cubic or quintic, rest to rest)."""
    coefficients = hermite_coefficients(0.0, 1.0, duration, interpolation=interp)
    return hermite_evaluate(coefficients, duration, tau)[0][:, 0]


def _bump(interp, s):
    """Swing height profile in [0, 1] of the normalised time s: 0 (and flat) at both ends."""
    if interp is Interpolation.QUINTIC:
        return 64.0 * (s * (1.0 - s)) ** 3
    return 16.0 * (s * (1.0 - s)) ** 2


def _grid_count(duration, dt, name):
    count = int(round(duration / dt))
    if count < 1 or abs(count * dt - duration) > PHASE_GRID_TOL:
        raise PlanError(f'{SETTING_PREFIX}{name} = {duration} s must be a positive multiple of '
                        f'sample_dt = {dt} s')
    return count


def crouch_pose(model, s):
    """
    Return the rest pose of the walk: joints (12,) [rad], foot tips (2, 3) [m] in base_link.

    :func:`hubo_trajectory.gait.crouch_pose` (both feet under their hips, ``walk.crouch`` above
    the straight-leg sole height) as arrays, the feet in the order of ``registry.LEGS``.
    """
    pose = gait_crouch_pose(model, s['walk.crouch'])
    return pose.q.copy(), np.stack([pose.feet[name] for name in registry.LEGS])


def _phases(config, feet0, step_length, zmp_offset):
    """Build the phases (Phase) and footsteps of a pass from feet0 (2, 2) [m] side by side."""
    feet = {name: np.array(feet0[j], dtype=float) for j, name in enumerate(registry.LEGS)}
    footsteps = [(name, feet[name].copy()) for name in registry.LEGS]
    mid = (feet0[0] + feet0[1]) / 2.0 + zmp_offset
    phases = []
    t = 0.0

    def add(kind, duration, support, swing, zmp_from, zmp_to):
        nonlocal t
        phases.append(Phase(kind, t, duration, tuple(support), swing, np.array(zmp_from),
                            np.array(zmp_to)))
        t += duration

    if config['start_hold'] > 0.0:
        add(DOUBLE, config['start_hold'], registry.LEGS, None, mid, mid)
    zmp = mid
    for i in range(config['steps']):
        swing = registry.LEGS[i % 2]                  # left first, as the report's walk
        support = registry.other_leg(swing)
        sole = feet[support] + zmp_offset
        add(DOUBLE, config['double_support'], registry.LEGS, None, zmp, sole)
        if i < config['steps'] - 1:
            target_x = feet0[0][0] + (i + 1) * step_length
        else:
            target_x = feet[support][0]               # closing step: beside the support foot
        add(SINGLE, config['single_support'], (support,), swing, sole, sole)
        feet[swing] = np.array([target_x, feet[swing][1]])
        footsteps.append((swing, feet[swing].copy()))
        zmp = sole
    end_mid = (feet['left'] + feet['right']) / 2.0 + zmp_offset
    add(DOUBLE, config['double_support'], registry.LEGS, None, zmp, end_mid)
    if config['end_hold'] > 0.0:
        add(DOUBLE, config['end_hold'], registry.LEGS, None, end_mid, end_mid)
    return tuple(phases), tuple(footsteps)


def _reference_and_feet(phases, footsteps, times, interp, step_height, dt):
    """
    ZMP reference (n, 2), feet (n, 2, 3) [m] world, planned contact (n, 2), per sample.

    A sample on a boundary belongs to the later phase (as :meth:`BalancedWalk.phase_at` and the
    plan's segments: the motion leaving it is the later phase's).
    """
    n = times.size
    zmp = np.empty((n, 2))
    feet = np.zeros((n, 2, 3))
    contact = np.zeros((n, 2), dtype=bool)
    position = {name: np.array(footsteps[j][1]) for j, name in enumerate(registry.LEGS)}
    landing = iter(footsteps[2:])
    for phase in phases:
        k0 = int(round(phase.start / dt))
        k1 = k0 + int(round(phase.duration / dt))
        tau = times[k0:k1 + 1] - times[k0]
        s = _blend(interp, phase.duration, tau)
        zmp[k0:k1 + 1] = phase.zmp_from + s[:, None] * (phase.zmp_to - phase.zmp_from)
        for j, name in enumerate(registry.LEGS):
            feet[k0:k1 + 1, j, :2] = position[name]
            feet[k0:k1 + 1, j, 2] = 0.0
            contact[k0:k1 + 1, j] = name in phase.support
        if phase.kind == SINGLE:
            leg, target = next(landing)
            j = registry.LEGS.index(leg)
            start = position[leg]
            feet[k0:k1 + 1, j, :2] = start + s[:, None] * (target - start)
            feet[k0:k1 + 1, j, 2] = step_height * _bump(interp, tau / phase.duration)
            position[leg] = np.array(target)
    return zmp, feet, contact


def _leg_joints(model, feet_base):
    """Level-foot IK of both legs: joints (n, 12) [rad] for foot tips (n, 2, 3) in base_link."""
    q = np.empty((feet_base.shape[0], len(model.joint_names)))
    for j, name in enumerate(registry.LEGS):
        try:
            q[:, leg_columns(model, name)] = level_foot_ik(model.leg(name), feet_base[:, j],
                                                           model=model)
        except KinematicsError as exc:
            raise PlanError(f'{MOTION_NAME}: {exc}') from None
    return q


def _com_shift_jacobian(model, feet, pelvis):
    """
    d(whole-body COM x, y) / d(pelvis x, y) (m, 2, 2) at poses with feet (m, 2, 3) fixed.

    ``pelvis`` (m, 3) [m] in the world. Central differences. Near 0.86 I: the legs, fixed at
    the feet, follow a pelvis shift only in part.
    """
    shifts = np.zeros((4, 3))
    shifts[[0, 2], [0, 1]], shifts[[1, 3], [0, 1]] = DIFFERENCE_STEP, -DIFFERENCE_STEP
    shifted = pelvis[:, None, :] + shifts                                       # (m, 4, 3)
    q = _leg_joints(model, (feet[:, None] - shifted[:, :, None, :]).reshape(-1, 2, 3))
    com = shifted[..., :2] + whole_body_com(model, q)[:, :2].reshape(-1, 4, 2)
    return np.stack([com[:, 0] - com[:, 1], com[:, 2] - com[:, 3]], axis=-1) / (
        2.0 * DIFFERENCE_STEP)


def _place_pelvis(model, com_xy, feet, pelvis_xy, pelvis_z, jacobian, tol):
    """
    Pelvis (n, 3) [m] world and joints (n, 12) whose whole-body COM (x, y) is ``com_xy`` (n, 2).

    Newton-like iteration from the guess ``pelvis_xy`` (n, 2) with the COM's response
    ``jacobian`` (2, 2) to a pelvis shift at the rest pose (:func:`_com_shift_jacobian`): the
    error shrinks by more than 10 times per iteration, until it is below ``tol`` [m].
    """
    pelvis = np.empty((com_xy.shape[0], 3))
    pelvis[:, :2], pelvis[:, 2] = pelvis_xy, pelvis_z
    inverse = np.linalg.inv(jacobian)
    for _ in range(MAX_PELVIS_ITERATIONS):
        q = _leg_joints(model, feet - pelvis[:, None, :])
        error = com_xy - (pelvis[:, :2] + whole_body_com(model, q)[:, :2])
        if np.max(np.abs(error)) <= tol:
            return pelvis, q
        pelvis[:, :2] += error @ inverse.T
    raise PlanError(f'{MOTION_NAME}: the pelvis placement did not converge (COM error '
                    f'{np.max(np.abs(error)):.3g} m)')


def _rest_velocities(model, feet, pelvis, com_vel):
    """
    Joint (m, 12) and pelvis (m, 3) velocities at phase boundaries, where the feet are at rest.

    ``feet`` (m, 2, 3), ``pelvis`` (m, 3) [m] world, ``com_vel`` (m, 2) [m/s]. With the feet
    fixed in the world the COM moves only through the pelvis: pelvis velocity = J^-1 COM
    velocity (J of :func:`_com_shift_jacobian`, z still), and the foot tips move in base_link
    at minus that: the joint velocities are the level-foot IK's derivative along it (central
    differences of the analytic IK).
    """
    pelvis_vel = np.zeros_like(pelvis)
    pelvis_vel[:, :2] = np.linalg.solve(_com_shift_jacobian(model, feet, pelvis),
                                        com_vel[..., None])[..., 0]
    step = DIFFERENCE_STEP * pelvis_vel
    ahead = _leg_joints(model, feet - (pelvis + step)[:, None, :])
    behind = _leg_joints(model, feet - (pelvis - step)[:, None, :])
    return (ahead - behind) / (2.0 * DIFFERENCE_STEP), pelvis_vel


def _joint_limits(model):
    legs = [model.leg(name) for name in registry.LEGS]
    return np.concatenate([g.lower for g in legs]), np.concatenate([g.upper for g in legs])


def plan_balanced_walk(model=None, settings=None, interp=Interpolation.CUBIC):
    """
    Plan one pass of the balanced walk at nominal speed: a :class:`BalancedWalk`.

    ``settings``: dict of :func:`hubo_trajectory.settings.default_settings` entries (the walk's
    ``walk.step_length``, ``walk.step_height``, ``walk.crouch``) plus ``walk_balanced.<key>``
    overrides of ``config/balanced_walk.yaml``; missing walk entries take the defaults.
    ``interp``: the Hermite blend of the swing foot and of the ZMP transfers (cubic or quintic).
    Raises PlanError when a foot is out of reach, a joint leaves its limits at a sample, or the
    multibody ZMP margin stays below ``min_margin``.
    """
    started = time.perf_counter()
    model = model or load_model()
    s = default_settings()
    s.update(settings or {})
    config = balanced_walk_config(s)
    interp = Interpolation.parse(interp)
    dt = config['sample_dt']
    for name in ('start_hold', 'end_hold'):
        if config[name] > 0.0:
            _grid_count(config[name], dt, name)
    for name in ('single_support', 'double_support'):
        _grid_count(config[name], dt, name)

    # The rest pose and the numbers the cart-table needs, from the model.
    q_rest, feet_rest = crouch_pose(model, s)
    pelvis_z = -feet_rest[0, 2]                      # the floor is z = 0 under the crouch
    com_rest = whole_body_com(model, q_rest)[0]
    com_height = pelvis_z + com_rest[2]
    gains = preview_gains(dt, com_height, model.gravity, config['preview_horizon'],
                          config['preview_q'], config['preview_r'])

    phases, footsteps = _phases(config, feet_rest[:, :2], s['walk.step_length'], com_rest[:2])
    total = phases[-1].start + phases[-1].duration
    times = np.arange(int(round(total / dt)) + 1) * dt
    zmp_ref, feet, contact = _reference_and_feet(phases, footsteps, times, interp,
                                                 s['walk.step_height'], dt)
    window = config['end_hold'] if config['end_hold'] > 0.0 else config['double_support']
    bounds = [(int(round(p.start / dt)), int(round((p.start + p.duration) / dt)))
              for p in phases]
    boundaries = [k0 for k0, _ in bounds] + [bounds[-1][1]]

    def labels(i):
        return phases[i].label

    com, com_vel, com_acc, _ = cart_table_preview(zmp_ref, gains)
    com, com_vel, residual = _settle_end(times, com, com_vel, com_acc, zmp_ref[-1], window)
    cart_com = com.copy()
    end_residual = float(np.max(np.abs(residual)))
    lower, upper = _joint_limits(model)
    # The corrections start at rest too: the preview controller answers an error it sees at
    # once with a jump of the COM jerk (which becomes the next error), so the error is ignored
    # during the start hold (the ZMP near the middle of both soles) and faded in over the first
    # double support: with start_hold >= preview_horizon a correction starts from rest.
    fade_in = _blend(Interpolation.QUINTIC, 1.0,
                     np.clip((times - config['start_hold']) / config['double_support'], 0.0, 1.0))
    pelvis_rest = np.array([0.0, 0.0, pelvis_z])
    jacobian = _com_shift_jacobian(model, (feet_rest + pelvis_rest)[None], pelvis_rest[None])[0]
    pelvis_xy = com - com_rest[:2]              # first guess: the rest pose's COM offset
    corrections = 0
    while True:
        pelvis, q = _place_pelvis(model, com, feet, pelvis_xy, pelvis_z, jacobian,
                                  config['com_tolerance'])
        outside = (q < lower) | (q > upper)
        if np.any(outside):
            k, j = np.argwhere(outside)[0]
            raise PlanError(f'{MOTION_NAME}: {model.joint_names[j]} = {np.degrees(q[k, j]):.1f} '
                            f'deg at t = {times[k]:.2f} s is outside its limits')
        q_vel, pelvis_vel = _rest_velocities(model, feet[boundaries], pelvis[boundaries],
                                             com_vel[boundaries])
        joints = Plan(model.joint_names, phase_splines(times, q, bounds, q_vel, labels),
                      MOTION_NAME)
        pelvis_path = Plan(PELVIS_AXES, phase_splines(times, pelvis, bounds, pelvis_vel, labels),
                           f'{MOTION_NAME} pelvis (world)')
        motion, pelvis_motion = joints.sample(times), pelvis_path.sample(times)
        zmp, _ = multibody_zmp(model, pelvis, pelvis_motion.qd, pelvis_motion.qdd, q, motion.qd,
                               motion.qdd)
        error = (zmp_ref - zmp) * fade_in[:, None]
        if np.max(np.abs(error)) <= config['zmp_tolerance'] or (
                corrections >= config['max_corrections']):
            break
        # Kajita's second stage: the cart-table COM that makes up for the ZMP error.
        delta, delta_vel, delta_acc, _ = cart_table_preview(error, gains, start=np.zeros(2))
        delta, delta_vel, residual = _settle_end(times, delta, delta_vel, delta_acc, np.zeros(2),
                                                 window)
        end_residual = max(end_residual, float(np.max(np.abs(residual))))
        com, com_vel = com + delta, com_vel + delta_vel
        pelvis_xy = pelvis[:, :2] + delta @ np.linalg.inv(jacobian).T
        corrections += 1
    feet_xy = feet[:, :, :2]
    margin = support_margin(zmp, feet_xy, contact, model.sole)
    if np.min(margin) < config['min_margin']:
        k = int(np.argmin(margin))
        raise PlanError(f'{MOTION_NAME}: the multibody ZMP is {margin[k] * 1e3:.1f} mm inside '
                        f'the support polygon at t = {times[k]:.2f} s, less than the required '
                        f'{config["min_margin"] * 1e3:.0f} mm (after {corrections} corrections)')
    return BalancedWalk(
        times=times, phases=phases, footsteps=footsteps, zmp_reference=zmp_ref,
        cart_table_com=cart_com, com=com, zmp=zmp, margin=margin, pelvis=pelvis, feet=feet,
        contact=contact, q=q, joints=joints, pelvis_path=pelvis_path, bounds=tuple(bounds),
        com_height=com_height, corrections=corrections, end_residual=end_residual,
        planning_time=time.perf_counter() - started, config=config)


WALK_KEYS = ('walk.step_length', 'walk.step_height', 'walk.crouch')


def planned_walk(model=None, settings=None, interp=Interpolation.CUBIC):
    """Return :func:`plan_balanced_walk` of these arguments, computed once (a cache of 8)."""
    model = model or load_model()
    s = default_settings()
    s.update(settings or {})
    config = balanced_walk_config(s)
    return _planned_walk(str(model.source), tuple(float(s[k]) for k in WALK_KEYS),
                         tuple(sorted(config.items())), Interpolation.parse(interp))


@functools.lru_cache(maxsize=8)
def _planned_walk(source, walk_numbers, config_items, interp):
    settings = dict(zip(WALK_KEYS, walk_numbers))
    settings.update({SETTING_PREFIX + key: value for key, value in config_items})
    return plan_balanced_walk(load_model(source), settings, interp)


def balanced_walk_segments(model, settings, interp, scale):
    """
    Return the body of the motion ``walk_balanced``: plan segments, one spline per phase.

    Same contract as the other motion bodies (``_walk_body`` of :mod:`hubo_trajectory.motions`):
    ``settings`` the settings dict (plus ``walk_balanced.<key>`` overrides), ``interp`` the
    Interpolation, ``scale`` = 1 / speed rescales time only (the balance is planned for speed 1).
    Starts and ends at rest in :func:`crouch_pose`, so it loops. The pass is planned once per
    model file, walk numbers, balanced-walk parameters and interpolation (:func:`planned_walk`):
    a request plays it in milliseconds instead of the planner's 0.2 s (which would stall the
    trajectory node's stream).
    """
    walk = planned_walk(model, settings, interp)
    if scale == 1.0:
        return list(walk.joints.segments)
    # The same path timed differently: the boundary velocities scale with 1 / scale.
    velocities = [seg.start_velocity / scale for seg in walk.joints.segments] + [
        walk.joints.segments[-1].end_velocity / scale]
    return phase_splines(walk.times * float(scale), walk.q, walk.bounds, velocities,
                         lambda i: walk.phases[i].label)
