"""
Whole-body balance of a plan: COM, ground reaction wrench, ZMP, support polygon, loaded torques.

Pure numpy, no ROS (issue 15, items 2 and 3). Beyond the report's fixed-base hanging legs (which
stay the model of ``/hubo/joint_torques``, :func:`hubo_dynamics.rnea.rnea`), the robot is put on
the ground: the trajectory node plans the 12 joints in base_link with the pelvis fixed, and "the
world view is the support foot stays where it is". Per sample of N, from q, qd, qdd (N, 12) in
the model's joint order [rad, rad/s, rad/s^2]:

* the pelvis (base_link, with the upper body of ``model.bodies`` rigid on it) does not rotate:
  base_link axes are world axes (REP 103: x forward, y left, z up) and every vector below is in
  them; points are in base_link [m];
* soles: the foot tips (DH frame 7, ``l_sole``/``r_sole``) of both legs; ground: the z of the
  lowest sole; contact: the soles within ``model.sole.contact_tolerance`` of the ground;
* anchor: of the feet in contact, the lower one (a landing foot touches down last: until its
  sole is as low as the support sole, within :data:`HEIGHT_TIE` m, it is still moving in the
  world); of soles as low, the one with the smaller upward acceleration in base_link (the other
  one is lifting off, or still braking its landing; :data:`ACCELERATION_TIE`), then the one
  that moves slower in base_link (:data:`SPEED_TIE`), then the left foot, is at rest in the
  world, so the base's world velocity and acceleration are minus that sole's velocity and
  classical acceleration in base_link (``base_velocity``, ``base_acceleration``; angular
  velocity zero);
* whole-body Newton-Euler: each leg's recursion (:func:`hubo_dynamics.rnea.rnea_general`) with
  the base acceleration ``a_b + g z`` (gravity as a base acceleration, as in the report) gives
  the wrench the pelvis exerts on the leg; the bodies need the force ``m (a_b + g z)`` and the
  moment ``c x m (a_b + g z)`` (no rotation: no inertia term). Their sum is the ground reaction
  wrench ``wrench`` (N, 6): force [N] and moment [N m] about the base_link origin. (The legs'
  recursion is run once with ``g z``; the extra uniform acceleration ``a_b`` of every link adds
  exactly ``M_leg a_b`` and ``M_leg c_leg x a_b`` to a leg's base wrench, which is how the
  wrench at ``a_b + g z`` is formed.)
* ZMP: the point of the ground plane z = ground about which the wrench's horizontal moment
  vanishes, ``x = (ground f_x - n_y) / f_z``, ``y = (ground f_y + n_x) / f_z`` (NaN when
  ``f_z <= 0``: no ground can hold that); COM of the whole robot (legs and bodies);
* support polygon: the sole rectangle (``model.sole``: ``length`` along x, ``width`` along y)
  centred under each sole in contact, the convex hull of both in double support; ``margin``:
  the ZMP's signed distance to the polygon's edge [m] (> 0 inside, < 0 outside);
* split of the wrench over the feet in contact. Single support: the whole wrench on the contact
  foot, its centre of pressure (COP) the ZMP. Double support: in proportion to the ZMP's
  position along the line from the left sole to the right one, ``t = clip((zmp - s_L) . d /
  |d|^2, 0, 1)`` (xy, ``d = s_R - s_L``): the right foot takes ``t`` of the force and of the
  vertical moment about the ZMP, the left ``1 - t``, and each COP is its sole shifted by the
  ZMP's offset from the point ``s_L + t d``, on the ground plane. So the feet's forces sum to
  the total, their COPs weighted by their vertical forces give the ZMP, and their moments sum
  to the total moment. ``foot_wrenches`` (N, 2, 6): the ground's force and moment on each foot,
  moment about its sole point (frame 7 origin); zero for a foot not in contact;
* loaded torques: each leg's recursion with the same base acceleration and its foot's ground
  wrench as the external load at frame 7 (Craig's ``7f_7``, ``7n_7`` = minus the ground's
  force and moment): ``tau = rnea - J^T f`` (N, 12) [N m], model joint order.

Where ``f_z <= 0`` (the ground would have to pull: a free fall) the ZMP, margin, COPs, foot
wrenches and loaded torques are NaN. A COP outside its sole (margin < 0) is a wrench the ground
cannot give: the plan would tip the robot over.

Cost (bench/balance, a shared 2-core machine): a plan of 300 samples about 6 ms, of 3000 about
35 ms; one sample through :func:`balance_samples` about 3 ms, through :func:`balance_sample` (the
same numbers on Python floats, the lean path for a 200 Hz stream) about 0.15 ms.
"""

from dataclasses import dataclass, field
import math

from hubo_description import registry
from hubo_description.frames import rotate, transform_point
import numpy as np

from .leg_dynamics import DynamicsInputError, LegDynamics, N_LINKS
from .rnea import general_constants, general_kernel, rnea_general

HEIGHT_TIE = 1e-7       # [m] soles closer in height than this are equally low for the anchor
ACCELERATION_TIE = 1e-6  # [m/s^2] upward sole accelerations closer than this are a tie
SPEED_TIE = 1e-9        # [m/s] sole speeds closer than this are a tie for the anchor (-> left)
LEFT, RIGHT = registry.LEGS.index(registry.LEG_LEFT), registry.LEGS.index(registry.LEG_RIGHT)


@dataclass(frozen=True)
class Balance:
    """
    Balance of N samples (see the module docstring); base_link points and axes, SI units.

    ``soles`` (N, 2, 3) [m] and ``sole_velocity`` (N, 2, 3) [m/s] (relative to the base),
    index 0 the left foot (``registry.LEGS``); ``contact`` (N, 2) bool; ``ground`` (N,) [m];
    ``anchor`` (N,) int (0 left, 1 right); ``base_velocity``, ``base_acceleration`` (N, 3)
    [m/s, m/s^2] (world, gravity not included); ``com`` (N, 3) [m]; ``wrench`` (N, 6)
    [N, N m] (force, moment about the base_link origin); ``zmp`` (N, 3) [m]; ``margin`` (N,)
    [m]; ``foot_wrenches`` (N, 2, 6) [N, N m] (moment about each sole point); ``cop``
    (N, 2, 3) [m] (NaN for a foot not in contact); ``loaded_torques`` (N, 12) [N m], model
    joint order; ``support`` (N, 6, 2) [m]: the support polygon's vertices, counterclockwise,
    with repeated vertices in single support (:func:`support_polygon` gives them clean).
    """

    soles: np.ndarray
    sole_velocity: np.ndarray
    contact: np.ndarray
    ground: np.ndarray
    anchor: np.ndarray
    base_velocity: np.ndarray
    base_acceleration: np.ndarray
    com: np.ndarray
    wrench: np.ndarray
    zmp: np.ndarray
    margin: np.ndarray
    foot_wrenches: np.ndarray
    cop: np.ndarray
    loaded_torques: np.ndarray
    support: np.ndarray


@dataclass(frozen=True)
class BalanceConstants:
    """
    What :func:`balance_samples` and :func:`balance_sample` need of a model, built once.

    ``legs``: LegDynamics per ``registry.LEGS``; ``columns`` (2, 6): each leg's columns in the
    model's joint order; ``R`` (3, 3), ``t`` (3,) [m]: ``p_base_link = R p_dh_base + t``;
    ``gravity`` [m/s^2]; ``body_mass`` [kg] and ``body_first_moment`` (3,) [kg m] (sum of
    ``m c``) of ``model.bodies``; ``total_mass`` [kg]; ``half_sole`` (2,) [m] (x, y half sizes);
    ``contact_tolerance`` [m]; ``leg_masses`` (2,) [kg]. ``kernels``: per leg the unloaded and
    the loaded :func:`~hubo_dynamics.rnea.general_kernel` (for the scalar path).
    """

    legs: tuple
    columns: np.ndarray
    R: np.ndarray
    t: np.ndarray
    gravity: float
    body_mass: float
    body_first_moment: np.ndarray
    total_mass: float
    half_sole: np.ndarray
    contact_tolerance: float
    leg_masses: tuple = ()
    kernels: tuple = field(default=(), repr=False, compare=False)

    @classmethod
    def from_model(cls, model):
        """Build the constants of a :class:`~hubo_description.model.RobotModel`."""
        if model.sole is None:
            raise DynamicsInputError(f'{model.source}: no sole in the model file')
        legs = tuple(LegDynamics.from_leg(model.leg(side)) for side in registry.LEGS)
        columns = np.array([[model.joint_names.index(name) for name in model.leg(side).joint_names]
                            for side in registry.LEGS])
        body_mass = float(sum(b.mass for b in model.bodies))
        first = np.sum([b.mass * b.com for b in model.bodies], axis=0) if model.bodies \
            else np.zeros(3)
        kernels = tuple(tuple(general_kernel(general_constants(leg), loaded)
                              for loaded in (False, True)) for leg in legs)
        return cls(legs=legs, columns=columns, R=np.array(model.R_base_link_dh_base, dtype=float),
                   t=np.array(model.p_base_link_dh_base, dtype=float),
                   gravity=float(model.gravity), body_mass=body_mass, body_first_moment=first,
                   total_mass=body_mass + sum(float(np.sum(leg.mass)) for leg in legs),
                   half_sole=np.array([model.sole.length, model.sole.width]) / 2.0,
                   contact_tolerance=float(model.sole.contact_tolerance),
                   leg_masses=tuple(float(np.sum(leg.mass)) for leg in legs), kernels=kernels)


_CONSTANTS = {}          # id(model) -> (model, BalanceConstants): models are immutable


def balance_constants(model):
    """Return the (cached) :class:`BalanceConstants` of ``model``."""
    entry = _CONSTANTS.get(id(model))
    if entry is None or entry[0] is not model:
        if len(_CONSTANTS) >= 8:
            _CONSTANTS.clear()
        entry = _CONSTANTS[id(model)] = (model, BalanceConstants.from_model(model))
    return entry[1]


def _joint_arrays(Q, QD, QDD):
    arrays = []
    for x, name in ((Q, 'Q'), (QD, 'QD'), (QDD, 'QDD')):
        x = np.asarray(x, dtype=float)
        x = x[None, :] if x.ndim == 1 else x
        if x.ndim != 2 or x.shape[1] != 2 * N_LINKS or not np.all(np.isfinite(x)):
            raise DynamicsInputError(f'{name} must be finite, shape (N, 12), got {x.shape}')
        arrays.append(x)
    if not arrays[0].shape == arrays[1].shape == arrays[2].shape:
        raise DynamicsInputError('Q, QD, QDD shapes differ')
    return arrays


def rectangle_corners(centre_xy, half_sole):
    """
    Corners (..., 4, 2) [m] of the sole rectangles centred at ``centre_xy`` (..., 2), CCW.

    Order: back-right, front-right, front-left, back-left (x forward, y left), i.e. (-x, -y),
    (+x, -y), (+x, +y), (-x, +y) from the centre.
    """
    signs = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    return np.asarray(centre_xy, dtype=float)[..., None, :] + signs * half_sole


def support_vertices(soles_xy, contact, half_sole):
    """
    Support polygons (N, 6, 2) [m], counterclockwise, of N samples; vectorised.

    ``soles_xy`` (N, 2, 2) [m], ``contact`` (N, 2) bool (at least one per sample),
    ``half_sole`` (2,) [m]. Single support: the contact sole's rectangle (vertices repeated to
    six). Double support: the convex hull of the two rectangles, which is the rectangle swept
    along the segment between the soles: with ``a`` the sole further back and ``d`` = the other
    minus ``a`` (d_x >= 0), going round from ``a``'s back-right corner,
    ``a.BR, a.FR, b.FR, b.FL, b.BL, a.BL`` if d_y >= 0 and ``a.BR, b.BR, b.FR, b.FL, a.FL,
    a.BL`` if d_y < 0 (BR = back-right...; collinear vertices where d is along an axis).
    """
    corners = rectangle_corners(soles_xy, half_sole)              # (N, 2, 4, 2)
    swap = soles_xy[:, RIGHT, 0] < soles_xy[:, LEFT, 0]
    a = np.where(swap[:, None, None], corners[:, RIGHT], corners[:, LEFT])
    b = np.where(swap[:, None, None], corners[:, LEFT], corners[:, RIGHT])
    d_y = np.where(swap, -1.0, 1.0) * (soles_xy[:, RIGHT, 1] - soles_xy[:, LEFT, 1])
    up = np.stack([a[:, 0], a[:, 1], b[:, 1], b[:, 2], b[:, 3], a[:, 3]], axis=1)
    down = np.stack([a[:, 0], b[:, 0], b[:, 1], b[:, 2], a[:, 2], a[:, 3]], axis=1)
    double = np.where((d_y >= 0.0)[:, None, None], up, down)
    single_index = np.where(contact[:, LEFT], LEFT, RIGHT)
    single = corners[np.arange(len(corners)), single_index][:, [0, 1, 1, 2, 3, 3]]
    both = contact[:, LEFT] & contact[:, RIGHT]
    return np.where(both[:, None, None], double, single)


def support_polygon(model, soles, contact):
    """
    Support polygon (K, 2) [m] of one sample: counterclockwise vertices, no repeated ones.

    ``soles`` (2, 3) [m] (left, right) in base_link, ``contact`` (2,) bool. Collinear vertices
    (feet side by side) are dropped: the stand pose gives the 0.35 x 0.48 m rectangle.

    >>> from hubo_description.model import load_model
    >>> soles = [[0.0, 0.125, -1.277], [0.0, -0.125, -1.277]]
    >>> support_polygon(load_model(), soles, [True, True]).round(6).tolist()
    [[-0.175, -0.24], [0.175, -0.24], [0.175, 0.24], [-0.175, 0.24]]
    """
    soles = np.asarray(soles, dtype=float)
    contact = np.asarray(contact, dtype=bool)
    if not contact.any():
        raise DynamicsInputError('no foot in contact: no support polygon')
    half = balance_constants(model).half_sole
    v = support_vertices(soles[None, :, :2], contact[None], half)[0]
    keep = []
    for k in range(len(v)):
        prev, nxt = (keep[-1] if keep else v[k - 1]), v[(k + 1) % len(v)]
        if np.array_equal(v[k], prev):
            continue
        e1, e2 = v[k] - prev, nxt - v[k]
        if abs(e1[0] * e2[1] - e1[1] * e2[0]) > 1e-12 * max(np.dot(e1, e1), np.dot(e2, e2)):
            keep.append(v[k])
    return np.array(keep)


def polygon_margin(vertices, point_xy):
    """
    Signed distance [m] of ``point_xy`` (..., 2) to the edge of a convex polygon; vectorised.

    ``vertices`` (..., K, 2) counterclockwise (repeated and collinear vertices are fine).
    Positive inside (the distance to the nearest edge), negative outside (minus the distance to
    the polygon), zero on the edge.

    >>> square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> [float(polygon_margin(square, p)) for p in ([0.5, 0.25], [2.0, 0.5], [4.0, 5.0])]
    [0.25, -1.0, -5.0]
    """
    a = np.asarray(vertices, dtype=float)
    p = np.asarray(point_xy, dtype=float)[..., None, :]
    e = np.roll(a, -1, axis=-2) - a
    ap = p - a
    inside = np.all(e[..., 0] * ap[..., 1] - e[..., 1] * ap[..., 0] >= 0.0, axis=-1)
    length2 = np.sum(e * e, axis=-1)
    t = np.clip(np.sum(ap * e, axis=-1) / np.where(length2 > 0.0, length2, 1.0), 0.0, 1.0)
    gap = ap - t[..., None] * e
    distance = np.sqrt(np.min(np.sum(gap * gap, axis=-1), axis=-1))
    return np.where(inside, distance, -distance)


def _support_vertices_one(soles, contact, half_sole):
    """:func:`support_vertices` of one sample on Python floats: six (x, y) tuples."""
    hx, hy = float(half_sole[0]), float(half_sole[1])
    left, right = ([(x - hx, y - hy), (x + hx, y - hy), (x + hx, y + hy), (x - hx, y + hy)]
                   for x, y in (soles[LEFT][:2], soles[RIGHT][:2]))
    if not (contact[LEFT] and contact[RIGHT]):
        c = left if contact[LEFT] else right
        return [c[0], c[1], c[1], c[2], c[3], c[3]]
    swap = soles[RIGHT][0] < soles[LEFT][0]
    a, b = (right, left) if swap else (left, right)
    if (-1.0 if swap else 1.0) * (soles[RIGHT][1] - soles[LEFT][1]) >= 0.0:
        return [a[0], a[1], b[1], b[2], b[3], a[3]]
    return [a[0], b[0], b[1], b[2], a[2], a[3]]


def _polygon_margin_one(vertices, point):
    """:func:`polygon_margin` of one finite point on Python floats."""
    inside, nearest = True, math.inf
    for k, (ax, ay) in enumerate(vertices):
        bx, by = vertices[(k + 1) % len(vertices)]
        ex, ey, px, py = bx - ax, by - ay, point[0] - ax, point[1] - ay
        if ex * py - ey * px < 0.0:
            inside = False
        length2 = ex * ex + ey * ey
        t = min(max((px * ex + py * ey) / length2 if length2 > 0.0 else 0.0, 0.0), 1.0)
        gx, gy = px - t * ex, py - t * ey
        nearest = min(nearest, gx * gx + gy * gy)
    return math.sqrt(nearest) if inside else -math.sqrt(nearest)


def _split(wrench, zmp, soles, contact, ground):
    """Split ``wrench`` over the feet: COPs (N, 2, 3) and ground wrenches (N, 2, 6) (see above)."""
    n = len(zmp)
    f, moment = wrench[:, :3], wrench[:, 3:]
    both = contact[:, LEFT] & contact[:, RIGHT]
    d = soles[:, RIGHT, :2] - soles[:, LEFT, :2]
    along = np.einsum('ni,ni->n', zmp[:, :2] - soles[:, LEFT, :2], d)
    length2 = np.einsum('ni,ni->n', d, d)
    t_double = np.clip(along / np.where(length2 > 0.0, length2, 1.0), 0.0, 1.0)
    t = np.where(both, t_double, np.where(contact[:, RIGHT], 1.0, 0.0))
    shares = np.stack([1.0 - t, t], axis=1)
    offset = zmp[:, :2] - (soles[:, LEFT, :2] + t[:, None] * d)
    cop = np.empty((n, 2, 3))
    cop[:, :, :2] = soles[:, :, :2] + offset[:, None, :]
    cop[:, :, 2] = ground[:, None]
    cop[~contact] = np.nan
    # vertical moment about the ZMP (the horizontal ones vanish there)
    vertical = moment[:, 2] - (zmp[:, 0] * f[:, 1] - zmp[:, 1] * f[:, 0])
    feet = np.zeros((n, 2, 6))
    for i in (LEFT, RIGHT):
        on = contact[:, i]
        share = shares[on, i, None]
        force = share * f[on]
        arm = cop[on, i] - soles[on, i]
        feet[on, i, :3] = force
        feet[on, i, 3:] = np.cross(arm, force)
        feet[on, i, 5] += share[:, 0] * vertical[on]
    return cop, feet


def balance_samples(model, Q, QD, QDD):
    """
    :class:`Balance` of N samples (N, 12) of (q, qd, qdd) [rad, rad/s, rad/s^2], model order.

    The physics and frames are those of the module docstring. (12,) inputs are N = 1.

    Worked example, the stand pose (q = 0, at rest): both soles 1.277 m below the hips, the
    250 kg robot's weight 2451.6625 N on the ground, the ZMP under the COM at (0, 0), 0.175 m
    (half the sole length) inside the hull of the two soles.

    >>> from hubo_description.model import load_model
    >>> b = balance_samples(load_model(), [0.0] * 12, [0.0] * 12, [0.0] * 12)
    >>> b.contact.tolist(), round(float(b.wrench[0, 2]), 4), round(float(b.margin[0]), 6)
    ([[True, True]], 2451.6625, 0.175)
    >>> (np.round(b.zmp[0], 6) + 0.0).tolist(), np.round(b.foot_wrenches[0, :, 2], 3).tolist()
    ([0.0, 0.0, -1.277], [1225.831, 1225.831])
    """
    c = balance_constants(model)
    Q, QD, QDD = _joint_arrays(Q, QD, QDD)
    n = len(Q)
    R, g = c.R, c.gravity
    up = np.array([0.0, 0.0, 1.0])
    gravity_dh = R.T @ (g * up)                       # the base-link "g z" in dh_base
    free = [rnea_general(leg, Q[:, cols], QD[:, cols], QDD[:, cols], gravity_dh)
            for leg, cols in zip(c.legs, c.columns)]
    soles = np.stack([w.sole_position @ R.T + c.t for w in free], axis=1)
    sole_velocity = np.stack([w.sole_velocity @ R.T for w in free], axis=1)
    sole_acceleration = np.stack([w.sole_acceleration @ R.T for w in free], axis=1)
    heights = soles[:, :, 2]
    ground = np.min(heights, axis=1)
    contact = heights - ground[:, None] <= c.contact_tolerance
    speed = np.linalg.norm(sole_velocity, axis=2)
    right_lower = heights[:, RIGHT] < heights[:, LEFT] - HEIGHT_TIE
    as_low = np.abs(heights[:, RIGHT] - heights[:, LEFT]) <= HEIGHT_TIE
    up_acc = sole_acceleration[:, :, 2]
    right_stays = up_acc[:, RIGHT] < up_acc[:, LEFT] - ACCELERATION_TIE
    as_still = np.abs(up_acc[:, RIGHT] - up_acc[:, LEFT]) <= ACCELERATION_TIE
    right_slower = speed[:, RIGHT] < speed[:, LEFT] - SPEED_TIE
    anchor = np.where(right_lower | (as_low & (right_stays | (as_still & right_slower))),
                      RIGHT, LEFT)
    rows = np.arange(n)
    base_velocity = -sole_velocity[rows, anchor]
    base_acceleration = -sole_acceleration[rows, anchor]
    lift = base_acceleration + g * up                 # a_b + g z: every body's "acceleration"

    force = c.body_mass * lift
    moment = np.cross(c.body_first_moment, lift)
    first_moment = np.tile(c.body_first_moment, (n, 1))
    for leg, w in zip(c.legs, free):
        leg_force = w.base_force @ R.T
        leg_com = w.com @ R.T + c.t
        force = force + leg_force + w.mass * base_acceleration
        moment = (moment + w.base_moment @ R.T + np.cross(c.t, leg_force)
                  + w.mass * np.cross(leg_com, base_acceleration))
        first_moment = first_moment + w.mass * leg_com
    wrench = np.concatenate([force, moment], axis=1)
    com = first_moment / c.total_mass

    with np.errstate(divide='ignore', invalid='ignore'):
        fz = np.where(force[:, 2] > 0.0, force[:, 2], np.nan)
        zmp = np.stack([(ground * force[:, 0] - moment[:, 1]) / fz,
                        (ground * force[:, 1] + moment[:, 0]) / fz, ground], axis=1)
    zmp[np.isnan(fz)] = np.nan
    support = support_vertices(soles[:, :, :2], contact, c.half_sole)
    margin = polygon_margin(support, zmp[:, :2])
    cop, feet = _split(wrench, zmp, soles, contact, ground)
    held = np.isfinite(zmp[:, 0])                     # else no split: NaN loads and torques
    feet[~held] = cop[~held] = np.nan

    loaded = np.empty((n, 2 * N_LINKS))
    lift_dh = lift @ R
    load = np.where(held[:, None, None], feet, 0.0)
    for i, (leg, cols) in enumerate(zip(c.legs, c.columns)):
        out = rnea_general(leg, Q[:, cols], QD[:, cols], QDD[:, cols], lift_dh,
                           foot_force=load[:, i, :3] @ R, foot_moment=load[:, i, 3:] @ R)
        loaded[:, cols] = np.where(held[:, None], out.torques, np.nan)
    return Balance(soles=soles, sole_velocity=sole_velocity, contact=contact, ground=ground,
                   anchor=anchor, base_velocity=base_velocity,
                   base_acceleration=base_acceleration, com=com, wrench=wrench, zmp=zmp,
                   margin=margin, foot_wrenches=feet, cop=cop, loaded_torques=loaded,
                   support=support)


def _cross3(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _rotate_back(R, v):
    """``R^T v`` for R 3 rows of 3 floats (base_link -> dh_base) and 3 floats ``v``."""
    return tuple(R[0][k] * v[0] + R[1][k] * v[1] + R[2][k] * v[2] for k in range(3))


def _floats(x, name):
    values = [float(v) for v in x]
    if len(values) != 2 * N_LINKS or not all(math.isfinite(v) for v in values):
        raise DynamicsInputError(f'{name} must be 12 finite values, got {len(values)}')
    return values


def balance_sample(model, q, qd, qdd):
    """
    :class:`Balance` (N = 1) of one sample (12,) of (q, qd, qdd): the lean path of a stream.

    The same numbers as :func:`balance_samples` (to rounding), computed on Python floats with
    the legs' straight-line kernels (:func:`~hubo_dynamics.rnea.general_kernel`): about 10x
    faster for one sample (bench/balance), for a 200 Hz stream. Only the support polygon and
    its margin use the vectorised functions.

    >>> from hubo_description.model import load_model
    >>> b = balance_sample(load_model(), [0.0] * 12, [0.0] * 12, [0.0] * 12)
    >>> round(float(b.wrench[0, 2]), 4), round(float(b.margin[0]), 6)
    (2451.6625, 0.175)
    """
    c = balance_constants(model)
    q, qd, qdd = _floats(q, 'q'), _floats(qd, 'qd'), _floats(qdd, 'qdd')
    R = tuple(tuple(float(v) for v in row) for row in c.R)
    t = tuple(float(v) for v in c.t)
    g = c.gravity
    gravity_dh = tuple(g * float(v) for v in c.R[2])          # R^T (0, 0, g)
    args, free = [], []
    for leg, cols, (unloaded, _) in zip(c.legs, c.columns, c.kernels):
        theta = [q[j] + float(offset) for j, offset in zip(cols, leg.theta_offset)]
        args.append([math.cos(x) for x in theta] + [math.sin(x) for x in theta]
                    + [qd[j] for j in cols] + [qdd[j] for j in cols])
        free.append(unloaded(*args[-1], *gravity_dh))
    soles = [transform_point(R, t, out[12:15]) for out in free]
    velocity = [rotate(R, out[15:18]) for out in free]
    acceleration = [rotate(R, out[18:21]) for out in free]
    ground = min(sole[2] for sole in soles)
    contact = [sole[2] - ground <= c.contact_tolerance for sole in soles]
    speed = [math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) for v in velocity]
    dz = soles[RIGHT][2] - soles[LEFT][2]
    daz = acceleration[RIGHT][2] - acceleration[LEFT][2]
    anchor = RIGHT if dz < -HEIGHT_TIE or (abs(dz) <= HEIGHT_TIE and (
        daz < -ACCELERATION_TIE or (abs(daz) <= ACCELERATION_TIE
                                    and speed[RIGHT] < speed[LEFT] - SPEED_TIE))) else LEFT
    base_velocity = tuple(-v for v in velocity[anchor])
    base_acceleration = tuple(-a for a in acceleration[anchor])
    lift = (base_acceleration[0], base_acceleration[1], base_acceleration[2] + g)

    first = tuple(float(v) for v in c.body_first_moment)
    force = [c.body_mass * a for a in lift]
    moment = list(_cross3(first, lift))
    for mass, out in zip(c.leg_masses, free):
        leg_force = rotate(R, out[6:9])
        leg_com = transform_point(R, t, out[21:24])
        extra = _cross3(leg_com, base_acceleration)
        lever = _cross3(t, leg_force)
        leg_moment = rotate(R, out[9:12])
        for k in range(3):
            force[k] += leg_force[k] + mass * base_acceleration[k]
            moment[k] += leg_moment[k] + lever[k] + mass * extra[k]
        first = tuple(f + mass * x for f, x in zip(first, leg_com))
    com = tuple(x / c.total_mass for x in first)
    held = force[2] > 0.0
    zmp = ((ground * force[0] - moment[1]) / force[2],
           (ground * force[1] + moment[0]) / force[2], ground) if held else (math.nan,) * 3
    support = _support_vertices_one(soles, contact, c.half_sole)
    margin = np.array([_polygon_margin_one(support, zmp) if held else math.nan])
    support = np.array([support])

    # The split of the module docstring, on floats.
    both = contact[LEFT] and contact[RIGHT]
    d = (soles[RIGHT][0] - soles[LEFT][0], soles[RIGHT][1] - soles[LEFT][1])
    if both:
        length2 = d[0] * d[0] + d[1] * d[1]
        along = (zmp[0] - soles[LEFT][0]) * d[0] + (zmp[1] - soles[LEFT][1]) * d[1]
        share_right = min(max(along / length2 if length2 > 0.0 else 0.0, 0.0), 1.0)
    else:
        share_right = 1.0 if contact[RIGHT] else 0.0
    shares = (1.0 - share_right, share_right)
    offset = (zmp[0] - soles[LEFT][0] - share_right * d[0],
              zmp[1] - soles[LEFT][1] - share_right * d[1])
    vertical = moment[2] - (zmp[0] * force[1] - zmp[1] * force[0])
    cops, feet, loaded = [], [], [0.0] * (2 * N_LINKS)
    lift_dh = _rotate_back(R, lift)
    for i, (leg, cols, (_, loaded_kernel)) in enumerate(zip(c.legs, c.columns, c.kernels)):
        sole = soles[i]
        if contact[i]:
            cop = (sole[0] + offset[0], sole[1] + offset[1], ground)
            foot_force = tuple(shares[i] * f for f in force)
            arm = (cop[0] - sole[0], cop[1] - sole[1], cop[2] - sole[2])
            foot_moment = list(_cross3(arm, foot_force))
            foot_moment[2] += shares[i] * vertical
        else:
            cop, foot_force, foot_moment = (math.nan,) * 3, (0.0,) * 3, [0.0] * 3
        if not held:
            cop, foot_force, foot_moment = (math.nan,) * 3, (math.nan,) * 3, [math.nan] * 3
        cops.append(cop)
        feet.append(tuple(foot_force) + tuple(foot_moment))
        tau = loaded_kernel(*args[i], *lift_dh, *_rotate_back(R, foot_force),
                            *_rotate_back(R, foot_moment)) if held else (math.nan,) * N_LINKS
        for j, value in zip(cols, tau[:N_LINKS]):
            loaded[j] = value
    return Balance(soles=np.array([soles]), sole_velocity=np.array([velocity]),
                   contact=np.array([contact]), ground=np.array([ground]),
                   anchor=np.array([anchor]), base_velocity=np.array([base_velocity]),
                   base_acceleration=np.array([base_acceleration]), com=np.array([com]),
                   wrench=np.array([force + moment]), zmp=np.array([zmp]), margin=margin,
                   foot_wrenches=np.array([feet]), cop=np.array([cops]),
                   loaded_torques=np.array([loaded]), support=support)


def world_path(times, balance):
    """
    Place the base_link origin in a world frame (N, 3) [m] and list the footprints; for figures.

    World frame: axes = base_link's (the base does not rotate); the floor is z = 0 at the
    anchor sole's height (the base is ``-sole z`` above it); x, y = base_link's at the first
    sample (the base starts above the world origin). The anchor foot stays where it is while it
    is the anchor; at a change of anchor the new anchor's sole stays where it was at the sample
    before (the old anchor still holding the base), so the path is continuous in x, y (in z it
    may step by the contact tolerance at most). The ZMP in the world: ``balance.zmp +
    base_world``.

    ``times`` (N,) [s]. Footprints: the contact intervals of each foot, in time order, as
    ``(leg, t_start, t_end, sole_xy_world)``: ``leg`` ``'left'``/``'right'``, times [s] of the
    first and last sample in contact, the sole's world x, y (2,) [m] at the interval's sample of
    lowest world speed of the sole (where the foot rests, e.g. while it is the anchor).
    """
    times = np.asarray(times, dtype=float)
    soles, anchor = balance.soles, balance.anchor
    n = len(anchor)
    if times.shape != (n,):
        raise DynamicsInputError(f'times must be ({n},), got {times.shape}')
    base = np.empty((n, 3))
    starts = np.concatenate([[0], np.flatnonzero(np.diff(anchor)) + 1, [n]])
    for k0, k1 in zip(starts[:-1], starts[1:]):
        a = anchor[k0]
        fixed = np.array([soles[0, a, 0], soles[0, a, 1], 0.0]) if k0 == 0 else \
            np.append(base[k0 - 1, :2] + soles[k0 - 1, a, :2], 0.0)
        base[k0:k1] = fixed - soles[k0:k1, a]
    world_speed = np.linalg.norm(balance.sole_velocity + balance.base_velocity[:, None], axis=2)
    footprints = []
    for i, leg in enumerate(registry.LEGS):
        on = np.concatenate([[False], balance.contact[:, i], [False]])
        edges = np.flatnonzero(np.diff(on.astype(int)))
        for k0, k1 in zip(edges[::2], edges[1::2]):
            k = k0 + int(np.argmin(world_speed[k0:k1, i]))
            footprints.append((leg, float(times[k0]), float(times[k1 - 1]),
                               base[k, :2] + soles[k, i, :2]))
    footprints.sort(key=lambda fp: (fp[1], fp[0]))
    return base, footprints
