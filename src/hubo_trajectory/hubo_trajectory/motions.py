"""
The motions as 12-joint plans: the report's stand, swing, kick, walk (section E), walk_balanced.

Each motion is a **body** (a sequence of segments that starts and ends in the same pose at rest,
so it can loop) preceded by a **blend-in** from the robot's current state (the walk also has an
entry and an exit, below). All times are arguments: nothing here reads a clock.

* ``stand``: all joints zero, held for ``stand.duration`` (report Fig. 7).
* ``swing``: joint space ("forward kinematics" style, Fig. 8): stand -> target joint angles of
  one leg or both (``swing.legs``, ``swing.target_left/right``) -> hold -> stand.
* ``kick``: Cartesian ("inverse kinematics" style, Fig. 9): stand -> chamber pose (joint cubic to
  the IK solution of ``kick.start``) -> the foot tip on the straight line ``kick.start`` ->
  ``kick.target`` -> hold -> back along the same line -> stand. The line is timed by the Hermite
  blend s(t) (cubic, or quintic with ``interpolation``), the IK of
  :func:`hubo_kinematics.ik.solve_ik` is solved at ``kick.samples`` points, each seeded by the
  previous solution, and a clamped cubic spline (zero end velocities, C2) joins the solutions;
  where that spline would overshoot a joint limit between samples (IK solutions resting on a
  limit) a shape-preserving PCHIP (C1, no overshoot) is used instead. At the samples the foot is
  on the line to the IK tolerance (1e-7 m); in between, within about 1e-7 m for the defaults.
* ``walk``: the six-pose gait of :mod:`hubo_trajectory.gait` (Fig. 6), pose 1 -> ... -> 6 -> 1,
  the feet on straight lines between the poses (sagittal IK every 10 ms, a C2 spline through
  it, at rest at each pose): a foot is on the ground at every instant (poses 3 and 6: both).
  Its ground is ``walk.crouch`` above stand's, so the walk has an **entry** before its body
  (:func:`walk_entry`: the squat stand -> crouch, both soles together, then a half step into
  pose 1) and, when it does not loop, an **exit** after it (:func:`walk_exit`: a half step back
  to the crouch, the rise to stand). Fixed-base view (the hip does not move, the feet move in
  base_link; in the world the support foot stays put): a foot is on the ground at every 1 ms
  sample from stand to stand, none below it, and the support passes through double support
  (:func:`hubo_trajectory.gait.ground_contact`; tests in test/test_ground.py). Segment labels:
  ``walk entry: stand -> crouch``, ``walk entry: crouch -> pose 5``, ``walk entry: pose 5 ->
  pose 6``, ``walk entry: pose 6 -> pose 1``, the body's ``walk pose 1 -> 2`` ... ``walk pose 6
  -> 1``, ``walk exit: pose 1 -> pose 2``, ``walk exit: pose 2 -> crouch``, ``walk exit: crouch
  -> stand``. ``loop`` repeats the body alone (the entry is played once, like the blend).

* ``walk_balanced`` (issue 15, beyond the report): :mod:`hubo_trajectory.balanced_walk`, the
  pelvis moved over the support foot by ZMP preview control (Kajita 2003) so that the
  whole-body ZMP stays inside the support polygon (planned margin over 100 mm); a pass goes from
  the crouch to the crouch at rest (so it loops), with the same squat entry from stand and, when
  it does not loop, the rise back to stand (labels ``walk_balanced entry: stand -> crouch``,
  ``walk_balanced exit: crouch -> stand``). Planned once per setting (:func:`prepare_motions`).

Blend-in: a Hermite segment from the current (q, qd[, qdd]) to the first pose at rest in
``blend_duration`` (the cubic matches position and velocity, the quintic the acceleration too);
if it would leave the joint limits (a fast current velocity toward a limit) it is retried with
half and a quarter of the duration; if those leave the limits too, the robot first brakes to rest
inside the limits (a cubic in both interpolation modes, so the quintic's acceleration jumps
there) and then blends rest to rest. Refused only when a joint is at a limit and still moving
toward it. No blend when the robot already rests there. The first pose is the body's, or for a
motion with an entry (the walk) the entry's (stand) when there is no current state or one leg
of it rests at its stand joints (q = 0: the robot stands on stand's ground, e.g. after any
motion or mid-swing/mid-kick of the other leg). That leg's blend is then constant, so its foot
stays on the ground through the blend, and the whole walk keeps the rule. Otherwise (a motion
requested mid-walk, or the walk requested again mid-walk or mid-swing of both legs) the blend
goes straight to the body's first pose in joint space, and **the rule is not kept there**:
both soles leave the ground they were on (a stand requested mid-walk straightens both legs: the
soles end ``walk.crouch`` below the walk's ground; the walk requested again blends to pose 1
with no sole on the ground for most of the blend). ``swing`` with ``swing.legs`` both lifts
both feet by design (the hip is fixed), so it does not keep the rule either. The trajectory
node never asks for a plan mid-walk: a request made while a walk loops is planned by
:func:`plan_after_pass` and starts where the pass ends (at rest in the body's first pose), after
the walk's exit, so the rule holds from one motion into the next.

``speed`` divides every duration (1.0 = nominal). Every plan is checked for NaN and against the
joint limits on a fine time grid before it is returned: an impossible request raises
:class:`~hubo_trajectory.exceptions.PlanError` with the reason, nothing is clipped.
"""

from dataclasses import dataclass
import math

from hubo_description import registry
from hubo_description.frames import point_to_dh_base
from hubo_description.hermite import hermite_coefficients, hermite_evaluate, Interpolation
from hubo_description.model import load_model
from hubo_kinematics.exceptions import KinematicsError
from hubo_kinematics.ik import solve_ik
import numpy as np

from .balanced_walk import balanced_walk_segments, planned_walk
from .exceptions import PlanError, UnknownMotion
from .gait import (CROUCH, crouch_pose as gait_crouch_pose, entry_exit_poses, gait_poses,
                   leg_columns, transition_leg_samples)
from .plan import HermiteSegment, import_spline_support, Plan, SPLINE_PCHIP, SplineSegment
from .settings import check_settings, default_settings

CHECK_DT = 0.002            # [s] finest grid of the limit check
WALK_SAMPLE_DT = 0.01       # [s] between the IK samples of a walk transition
REST_TOL = 1e-12            # [rad], [rad/s]: below this the robot rests at the body start
BLEND_RETRY = (1.0, 0.5, 0.25)
KICK_IK_TOL = 1e-7          # [m] IK tolerance of the kick line samples
KICK_MAX_JOINT_STEP = 0.25  # [rad] largest joint change between two kick samples (branch jump)
MAX_PLAN_POINTS = 100_000   # published plan points (duration / plan_dt) of one pass


@dataclass(frozen=True)
class JointState:
    """State of the 12 joints: q [rad], qd [rad/s], qdd [rad/s^2], model joint order."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @classmethod
    def rest(cls, q):
        """Return the state at rest in ``q``."""
        q = np.asarray(q, dtype=float)
        return cls(q, np.zeros_like(q), np.zeros_like(q))


def joint_limits(model):
    """Lower and upper limits (12,) [rad] in the model's joint order."""
    legs = [model.leg(name) for name in registry.LEGS]
    return np.concatenate([g.lower for g in legs]), np.concatenate([g.upper for g in legs])


def _check_speed(speed):
    if isinstance(speed, bool) or not isinstance(speed, (int, float, np.number)):
        raise PlanError(f'speed must be a number, got {speed!r}')
    if not math.isfinite(speed) or speed <= 0.0:
        raise PlanError(f'speed must be finite and > 0 (1.0 = nominal), got {speed}')
    return float(speed)


def _stand_body(model, s, interp, scale):
    zero = np.zeros(len(model.joint_names))
    return [HermiteSegment.between(zero, zero, s['stand.duration'] * scale,
                                   label=registry.MOTION_STAND)]


def _swing_body(model, s, interp, scale):
    zero = np.zeros(len(model.joint_names))
    target = zero.copy()
    legs = registry.LEGS if s['swing.legs'] == 'both' else (s['swing.legs'],)
    for name in legs:
        leg = model.leg(name)
        q_leg = np.asarray(s[f'swing.target_{name}'], dtype=float)
        bad = [f'{j} = {np.degrees(v):.1f} deg not in [{np.degrees(lo):.1f}, {np.degrees(hi):.1f}]'
               for j, v, lo, hi in zip(leg.joint_names, q_leg, leg.lower, leg.upper)
               if not lo <= v <= hi]
        if bad:
            raise PlanError(f'swing target of the {name} leg outside the joint limits: '
                            + '; '.join(bad))
        target[leg_columns(model, name)] = q_leg
    duration = s['swing.duration'] * scale
    segments = [HermiteSegment.between(zero, target, duration, interpolation=interp,
                                       label='swing out')]
    if s['swing.hold'] > 0.0:
        segments.append(HermiteSegment.between(target, target, s['swing.hold'] * scale,
                                               label='swing hold'))
    segments.append(HermiteSegment.between(target, zero, duration, interpolation=interp,
                                           label='swing back'))
    return segments


def kick_line(model, s):
    """Start and target (3,) [m] of the kick line in dh_base, and the kicking LegModel."""
    leg = model.leg(s['kick.leg'])
    p0 = point_to_dh_base(np.asarray(s['kick.start'], dtype=float), s['kick.frame'], model)
    p1 = point_to_dh_base(np.asarray(s['kick.target'], dtype=float), s['kick.frame'], model)
    return leg, p0, p1


def kick_ik_samples(model, s, interp):
    """
    Solve the IK along the kick line, seeding each sample with the previous solution.

    Returns times (m,) [s] (nominal speed), joint angles (m, 6) [rad] and the foot targets
    (m, 3) [m] in dh_base, timed by the Hermite blend s(t) over ``kick.duration``.
    """
    leg, p0, p1 = kick_line(model, s)
    for label, point in (('target', p1), ('start', p0)):
        try:
            solve_ik(leg, point, tol=KICK_IK_TOL, model=model)
        except KinematicsError as exc:
            raise PlanError(f'kick {label} {np.round(point, 4).tolist()} m (dh_base) is '
                            f'unreachable for the {leg.name} leg: {exc}') from None
    duration = s['kick.duration']
    times = np.linspace(0.0, duration, int(s['kick.samples']))
    progress = hermite_evaluate(hermite_coefficients(0.0, 1.0, duration, interpolation=interp),
                                duration, times)[0][:, 0]
    points = p0 + progress[:, None] * (p1 - p0)
    q = np.empty((times.size, 6))
    seed = None
    for k, point in enumerate(points):
        try:
            result = solve_ik(leg, point, seed=seed, tol=KICK_IK_TOL, model=model)
        except KinematicsError as exc:
            where = 'start' if k == 0 else f'{progress[k]:.0%} of the way to the target'
            raise PlanError(f'kick: foot position {np.round(point, 4).tolist()} m (dh_base) at '
                            f'the line {where} is unreachable: {exc}') from None
        if k and np.max(np.abs(result.q - q[k - 1])) > KICK_MAX_JOINT_STEP:
            raise PlanError(f'kick: the IK solution jumps by more than {KICK_MAX_JOINT_STEP} rad '
                            f'between samples at {progress[k]:.0%} of the line (a singular or '
                            'limit region); use more kick.samples or another target')
        q[k] = result.q
        seed = result.q
    return times, q, points


def _line_segment(times, path, label, lower, upper):
    """C2 spline through the IK samples, or PCHIP if the spline overshoots a joint limit."""
    segment = SplineSegment(times, path, label=label)
    fine = np.linspace(0.0, segment.duration, max(2, int(segment.duration / CHECK_DT) * 4))
    q = segment.evaluate(fine)[0]
    if np.all(q >= lower) and np.all(q <= upper):
        return segment
    return SplineSegment(times, path, label=label, method=SPLINE_PCHIP)


def _kick_body(model, s, interp, scale):
    times, q_leg, _ = kick_ik_samples(model, s, interp)
    lower, upper = joint_limits(model)
    n = len(model.joint_names)
    cols = leg_columns(model, s['kick.leg'])
    path = np.zeros((times.size, n))
    path[:, cols] = q_leg
    zero = np.zeros(n)
    chamber = s['kick.chamber_duration'] * scale
    back_scale = s['kick.return_duration'] / s['kick.duration']
    segments = [
        HermiteSegment.between(zero, path[0], chamber, interpolation=interp, label='kick chamber'),
        _line_segment(times * scale, path, 'kick out', lower, upper),
    ]
    if s['kick.hold'] > 0.0:
        segments.append(HermiteSegment.between(path[-1], path[-1], s['kick.hold'] * scale,
                                               label='kick hold'))
    back_times = (times[-1] - times[::-1]) * back_scale * scale
    segments += [
        _line_segment(back_times, path[::-1], 'kick back', lower, upper),
        HermiteSegment.between(path[0], zero, chamber, interpolation=interp, label='kick down'),
    ]
    return segments


def walk_poses(model, s):
    """Return the six gait poses (list of GaitPose) for the walk settings of ``s``."""
    return gait_poses(model, s['walk.step_length'], s['walk.step_height'], s['walk.crouch'])


def crouch_pose(model, s):
    """Return the crouch GaitPose (both soles under the hips on the walk's ground) of ``s``."""
    return gait_crouch_pose(model, s['walk.crouch'])


def squat_segment(model, s, interp, scale, rise=False, label=None):
    """
    Build the squat stand -> crouch (with ``rise``: crouch -> stand), at rest at both ends.

    One Hermite segment (cubic or quintic, ``interp``) over ``walk.crouch_duration`` *
    ``scale`` [s], in joint space: both legs follow the same joint path (the crouch's joints are
    the same for both legs), so both soles have one height and keep their placement at every
    instant (in the world both feet stay put and the pelvis goes down or up by ``walk.crouch``),
    and the sole stays level (ankle pitch = -(hip + knee pitch) along the path, as at both ends).
    On the way the feet drift forward by under 0.05 mm (a joint path, not the IK of a vertical
    line: near the straight leg that IK's knee angle grows as the square root of the lift, so it
    would leave 0 at infinite speed). Reusable by any motion that goes between stand's ground
    and the walk's.
    """
    q_stand, q_crouch = np.zeros(len(model.joint_names)), crouch_pose(model, s).q
    q0, q1 = (q_crouch, q_stand) if rise else (q_stand, q_crouch)
    label = label or (f'walk exit: {CROUCH} -> {registry.MOTION_STAND}' if rise else
                      f'walk entry: {registry.MOTION_STAND} -> {CROUCH}')
    return HermiteSegment.between(q0, q1, s['walk.crouch_duration'] * scale,
                                  interpolation=interp, label=label)


def gait_transition(model, s, pose, nxt, interp, scale, label):
    """
    Build the transition ``pose`` -> ``nxt`` (GaitPose): feet on straight lines, at rest at both.

    Lasts ``walk.pose_duration`` * ``nxt.duration_scale`` * ``scale`` [s]; the feet in base_link
    move on the straight lines between their targets, timed by the Hermite blend s(t); the joints
    are the sagittal IK every ``WALK_SAMPLE_DT`` (nominal) and a C2 spline through them (zero
    velocity at both ends), so a foot on the ground at both ends stays on it.
    """
    nominal = s['walk.pose_duration'] * nxt.duration_scale
    duration = nominal * scale
    # As many samples at every speed: the same path, only timed differently.
    n = max(9, int(math.ceil(nominal / WALK_SAMPLE_DT)) + 1)
    times = np.linspace(0.0, duration, n)
    progress = hermite_evaluate(hermite_coefficients(0.0, 1.0, duration, interpolation=interp),
                                duration, times)[0][:, 0]
    return SplineSegment(times, transition_leg_samples(model, pose, nxt, progress), label=label)


def _walk_body(model, s, interp, scale):
    # Between two poses the feet move on straight lines in base_link (gait_transition): the
    # support foot stays on the ground, not only at the poses.
    poses = walk_poses(model, s)
    return [gait_transition(model, s, pose, poses[(k + 1) % len(poses)], interp, scale,
                            f'walk pose {k + 1} -> {(k + 1) % len(poses) + 1}')
            for k, pose in enumerate(poses)]


def walk_entry(model, s, interp, scale):
    """
    Segments from stand (q = 0, at rest) into the walk's loop (pose 1, at rest).

    The squat stand -> crouch (:func:`squat_segment`), the swing foot's lift crouch -> pose
    ``entry_from`` (gait.yaml; the support foot stays on the ground), then the loop's own
    transitions on to pose 6 -> 1. Labels ``walk entry: stand -> crouch``, ``walk entry: crouch
    -> pose 5``, ``walk entry: pose 5 -> pose 6``, ``walk entry: pose 6 -> pose 1``.
    """
    poses, crouch = walk_poses(model, s), crouch_pose(model, s)
    entry, _ = entry_exit_poses()
    path = [(CROUCH, crouch)] + [(f'pose {k}', poses[k - 1]) for k in entry + [1]]
    return [squat_segment(model, s, interp, scale)] + [
        gait_transition(model, s, a, b, interp, scale, f'walk entry: {na} -> {nb}')
        for (na, a), (nb, b) in zip(path[:-1], path[1:])]


def walk_exit(model, s, interp, scale):
    """
    Segments from the walk's loop (pose 1, at rest) back to stand (q = 0, at rest).

    The mirror of :func:`walk_entry`: the loop's own transitions pose 1 -> ... -> ``exit_to``
    (gait.yaml), the swing foot's landing -> crouch, the rise crouch -> stand. Labels ``walk
    exit: pose 1 -> pose 2``, ``walk exit: pose 2 -> crouch``, ``walk exit: crouch -> stand``.
    """
    poses, crouch = walk_poses(model, s), crouch_pose(model, s)
    _, exit_ = entry_exit_poses()
    path = [(f'pose {k}', poses[k - 1]) for k in [1] + exit_] + [(CROUCH, crouch)]
    return [gait_transition(model, s, a, b, interp, scale, f'walk exit: {na} -> {nb}')
            for (na, a), (nb, b) in zip(path[:-1], path[1:])] + [
        squat_segment(model, s, interp, scale, rise=True)]


def _squat_in(model, s, interp, scale):
    return [squat_segment(model, s, interp, scale,
                          label=f'{registry.MOTION_WALK_BALANCED} entry: stand -> {CROUCH}')]


def _rise_out(model, s, interp, scale):
    return [squat_segment(model, s, interp, scale, rise=True,
                          label=f'{registry.MOTION_WALK_BALANCED} exit: {CROUCH} -> stand')]


BODIES = {registry.MOTION_STAND: _stand_body, registry.MOTION_SWING: _swing_body,
          registry.MOTION_KICK: _kick_body, registry.MOTION_WALK: _walk_body,
          registry.MOTION_WALK_BALANCED: balanced_walk_segments}
assert tuple(BODIES) == registry.MOTIONS
# Played once before the body (ENTRIES, from rest at the entry's first pose) and after it when the
# motion does not loop (EXITS): the squat and rise between stand's ground and the walk's (the
# balanced walk starts and ends at rest in the crouch).
ENTRIES = {registry.MOTION_WALK: walk_entry, registry.MOTION_WALK_BALANCED: _squat_in}
EXITS = {registry.MOTION_WALK: walk_exit, registry.MOTION_WALK_BALANCED: _rise_out}


def brake_segment(current, duration, lower, upper):
    """
    Cubic from ``current`` (JointState) to rest, each joint monotonic and inside [lower, upper].

    A cubic from (q0, v0) to rest at q1 = q0 + v0 T / 3 never passes q1 (its velocity keeps the
    sign of v0 and reaches zero at T), so T is the largest duration <= ``duration`` [s] for
    which every q1 stays inside the limits: T = min(duration, 3 d_j / |v0_j|) over the joints
    moving toward a limit at distance d_j. Returns None when T would be 0.

    >>> seg = brake_segment(JointState(np.array([0.1]), np.array([-1.0]), np.zeros(1)), 1.0,
    ...                     np.array([0.0]), np.array([1.0]))
    >>> round(seg.duration, 6), np.round(seg.evaluate([seg.duration])[0][0], 9).tolist()
    (0.3, [0.0])
    """
    q0, v0 = current.q, current.qd
    room = np.where(v0 < 0.0, q0 - lower, upper - q0)
    moving = np.abs(v0) > REST_TOL
    limit = np.min(3.0 * room[moving] / np.abs(v0[moving]), initial=duration)
    T = min(duration, float(limit))
    if not T > 0.0:
        return None
    return HermiteSegment.between(q0, q0 + v0 * T / 3.0, T, v0=v0, label='brake')


def blend_segments(current, start, duration, interp, lower, upper):
    """
    Segments from ``current`` (JointState) to rest at ``start`` (12,) [rad]: a smooth blend.

    Returns [] when the robot already rests at ``start``. Tries one Hermite blend of
    ``duration`` [s], then half and a quarter of it; if each would leave [lower, upper] (moving
    fast toward a limit, e.g. a knee returning to 0), brakes to rest inside the limits first
    (:func:`brake_segment`) and then blends rest to rest, which stays inside the box. Raises
    PlanError only when no braking is possible (at a limit and still moving toward it).
    """
    if (np.max(np.abs(current.q - start)) <= REST_TOL
            and np.max(np.abs(current.qd)) <= REST_TOL
            and (interp is Interpolation.CUBIC or np.max(np.abs(current.qdd)) <= REST_TOL)):
        return []
    for factor in BLEND_RETRY:
        segment = HermiteSegment.between(current.q, start, duration * factor, v0=current.qd,
                                         acc0=current.qdd, interpolation=interp, label='blend')
        if _inside(segment, lower, upper):
            return [segment]
    brake = brake_segment(current, duration, lower, upper)
    if brake is None or not _inside(brake, lower, upper):
        raise PlanError('cannot blend from the current state to the motion start inside the '
                        'joint limits (moving toward a limit it is already at)')
    stop = brake.evaluate([brake.duration])[0][0]
    rest = JointState(stop, np.zeros_like(stop), np.zeros_like(stop))
    return [brake] + blend_segments(rest, start, duration, interp, lower, upper)


def _inside(segment, lower, upper):
    n = max(2, int(math.ceil(segment.duration / CHECK_DT)) + 1)
    q = segment.evaluate(np.linspace(0.0, segment.duration, n))[0]
    return bool(np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12))


def plan_motion(name, settings=None, model=None, current=None, loop=False, speed=1.0):
    """
    Plan motion ``name`` (in :data:`hubo_description.registry.MOTIONS`) as a ``Plan``.

    For instance a stand from rest at zero is one 2 s hold segment (default stand.duration):

    >>> plan = plan_motion('stand')
    >>> plan.duration, len(plan.segments)
    (2.0, 1)

    Inputs:
        name: 'stand', 'swing', 'kick' or 'walk'.
        settings: dict overriding :func:`~hubo_trajectory.settings.default_settings`.
        model: RobotModel (default :func:`load_model`).
        current: JointState to blend from (None: start directly at the motion's first pose;
            the walk's is stand, its entry first).
        loop: repeat the body forever (the blend-in and the walk's entry are played once, a
            walk that does not loop ends with its exit, back in stand).
        speed: playback speed factor (> 0, 1.0 = nominal): divides every duration.

    Errors:
        UnknownMotion: ``name`` is not a motion.
        PlanError: bad setting or speed, unreachable target, plan outside the joint limits.

    """
    if name not in BODIES:
        known = ', '.join(registry.MOTIONS)
        raise UnknownMotion(f'unknown motion {name!r}: expected one of {known}')
    model = model or load_model()
    s = default_settings()
    s.update(settings or {})
    check_settings(s)
    scale = 1.0 / _check_speed(speed)
    interp = Interpolation.parse(s['interpolation'])
    lower, upper = joint_limits(model)
    if current is not None:
        current = JointState(*(np.asarray(v, dtype=float)
                               for v in (current.q, current.qd, current.qdd)))
        n = len(model.joint_names)
        if not all(np.all(np.isfinite(v)) and v.shape == (n,)
                   for v in (current.q, current.qd, current.qdd)):
            raise PlanError(f'current state must be {n} finite values per field')
    body = BODIES[name](model, s, interp, scale)
    entry = ENTRIES[name](model, s, interp, scale) if name in ENTRIES else []
    if entry and current is not None and not _rests_a_leg_at(
            current, entry[0].evaluate([0.0])[0][0], model, interp):
        entry = []   # mid-motion: the joint-space blend goes to the body's start directly
    exit_ = EXITS[name](model, s, interp, scale) if name in EXITS and not loop else []
    start = (entry or body)[0].evaluate([0.0])[0][0]
    # Bound the plan's length before any sampling: the blend's limit check samples it on a fine
    # grid, so a tiny speed would otherwise stall the caller for seconds before being refused.
    longest = sum(seg.duration for seg in entry + body + exit_) + (
        2.0 * s['blend_duration'] * scale if current is not None else 0.0)  # brake + blend
    if longest / s['plan_dt'] > MAX_PLAN_POINTS:
        raise PlanError(f'{name}: {longest:.1f} s at plan_dt {s["plan_dt"]} s exceeds '
                        f'{MAX_PLAN_POINTS} plan points; raise plan_dt or shorten the motion')
    blend = []
    if current is not None:
        blend = blend_segments(current, start, s['blend_duration'] * scale, interp, lower,
                               upper)
    segments = blend + entry + body + exit_
    plan = Plan(model.joint_names, segments, name=name, loop=loop,
                loop_from=len(blend) + len(entry), speed=speed)
    plan.check(lower, upper, min(s['plan_dt'], CHECK_DT))
    return plan


def waits_for_pass_end(playing):
    """
    Whether a request made while ``playing`` (Plan) plays waits until its pass ends.

    A looping motion with an exit (the walks): stopping it mid-pass would blend in joint space
    and lift both feet, so the next motion starts where the pass ends, at rest in the body's
    first pose, after the exit (:func:`plan_after_pass`).
    """
    return playing is not None and playing.loop and playing.name in EXITS


def plan_after_pass(playing, name, settings=None, model=None, loop=False, speed=1.0):
    """
    Plan motion ``name`` to start where a pass of the looping ``playing`` walk ends.

    The state there is the body's first pose at rest (walk: pose 1, walk_balanced: the crouch).
    The same motion again (e.g. another speed) goes on from there without an exit; another one
    follows ``playing``'s exit back to stand (at ``playing.speed``), then its own plan from
    stand (its entry included). A foot stays on the ground throughout. Errors as
    :func:`plan_motion`.
    """
    model = model or load_model()
    s = default_settings()
    s.update(settings or {})
    check_settings(s)
    start = JointState.rest(playing.segments[playing.loop_from].evaluate([0.0])[0][0])
    if name == playing.name:
        return plan_motion(name, settings, model, start, loop, speed)
    interp = Interpolation.parse(s['interpolation'])
    exit_ = EXITS[playing.name](model, s, interp, 1.0 / playing.speed)
    then = plan_motion(name, settings, model, JointState.rest(
        exit_[-1].evaluate([exit_[-1].duration])[0][0]), loop, speed)
    return Plan(model.joint_names, exit_ + list(then.segments), name=name, loop=loop,
                loop_from=len(exit_) + then.loop_from, speed=speed)


def prepare_motions(model=None, settings=None):
    """
    Do the slow first-time work of the motions, so that requests later plan quickly.

    Imports what the kick's spline needs (1.5-3 s cold) and plans the balanced walk's pass for
    ``settings`` (0.2 s warm, about 2 s cold; cached by :func:`planned_walk`). A node runs it in
    a background thread. A balanced walk that cannot be planned is left to its request's answer.
    """
    import_spline_support()
    s = default_settings()
    s.update(settings or {})
    try:
        planned_walk(model or load_model(), s, s['interpolation'])
    except PlanError:
        pass


def _rests_a_leg_at(current, q, model, interp):
    """
    Whether a leg of ``current`` (JointState) rests at its joints of ``q`` (12,) [rad].

    The blend to ``q`` then holds that leg still (a Hermite segment between equal positions at
    rest is constant, and so is a brake from rest), so its foot stays where it is.
    """
    for name in registry.LEGS:
        cols = leg_columns(model, name)
        values = [current.q[cols] - q[cols], current.qd[cols]]
        if interp is not Interpolation.CUBIC:     # the quintic blend matches the acceleration
            values.append(current.qdd[cols])
        if max(np.max(np.abs(v)) for v in values) <= REST_TOL:
            return True
    return False
