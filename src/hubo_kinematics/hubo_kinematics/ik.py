"""
Inverse kinematics of one HUBO FX-1 leg for a foot-tip position (report section C).

Two methods, both returning the joint path from the seed to the solution:

``'robust'`` (default): closed-loop damped least squares, the error fed back every iteration
    (Levenberg-Marquardt style damping ``lambda^2 = DAMPING + LM_GAIN |e|^2``, steps capped at
    MAX_STEP rad). Joint limits: every iterate is clamped into the box, and a joint sitting on a
    bound that the step pushes outward is frozen for that step (active set), so the other joints
    take over. An attempt that stalls (error shrinking less than 0.5 % over 8 iterations) or runs
    ATTEMPT_ITERATIONS is restarted from a random in-limit configuration drawn from a seeded RNG
    (reproducible). Tolerance ``tol``, an iteration budget and a timeout bound the work.
    Redundancy: only the 3 position coordinates are constrained and a leg has 6 joints, so the
    solutions form a 3-dimensional set; the secondary objective is to **stay near the seed**: a
    joint-space pull ``K_NULL (seed - q)`` projected through the damped Jacobian into its null
    space (``dq = z + J^T (J J^T + lambda^2 I)^-1 (e - J z)``), so it does not fight the
    position task. It acts while the error is above 1 mm; the last iterations are pure damped
    Gauss-Newton (quadratic convergence). With the default seed (named pose ``ik_seed``, a
    moderate crouch) the solution is the one "near a crouch"; with the current configuration as
    the seed it is "move little". The path is the seed, a straight joint-space segment to the
    restart point if the successful attempt was a restart, then the iterates: inside the limits
    by construction. Raises :class:`UnreachableTarget` (or :class:`IKTimeout`) carrying the best
    in-limit configuration and its distance when no solution within ``tol`` is found. The inner
    loop is scalar pure Python (:mod:`hubo_kinematics.scalar`): about 13 us per iteration,
    typically 5-10 iterations.

``'paper'``: the report's scheme exactly: straight line P(t) = (1 - t/T) P0 + t/T Pd from the
    seed's foot position P0 to the target, ``theta += dt pinv(J(theta)) Pdot`` with
    ``Pdot = (Pd - P0)/T``, a fixed number of steps, open loop (no error feedback, no limits).
    It never raises for its own inaccuracy: the result reports the honest final
    ``position_error`` and ``within_limits`` flag (it drifts about 1 mm off in 1,000 steps and can
    leave the joint limits).

Targets are foot-tip (frame 7) positions [m] in ``dh_base``; angles [rad] in DH order.

For example (round trip of a reachable target):

>>> from hubo_kinematics.kinematics import foot_position
>>> q = np.array([0.1, -0.2, -0.4, 0.9, -0.3, 0.1])
>>> res = solve_ik('right', foot_position('right', q))
>>> bool(res.position_error < 1e-6 and res.within_limits)
True
"""

from dataclasses import dataclass, field
import math
import time

from hubo_description.model import load_model
import numpy as np

from .exceptions import IKTimeout, InvalidRequest, UnreachableTarget
from .kinematics import as_joint_array, foot_position, get_leg
from .scalar import scalar_leg as _fast

METHOD_ROBUST = 'robust'
METHOD_PAPER = 'paper'
METHODS = (METHOD_ROBUST, METHOD_PAPER)

DEFAULT_TOL = 1e-6            # [m]
DEFAULT_TIMEOUT = 0.5         # [s]
DEFAULT_MAX_ITERATIONS = 2000  # total over all restarts
DEFAULT_PAPER_STEPS = 1000
DEFAULT_PATH_DURATION = 1.0   # [s] T of the paper method; time span given to the robust path
DEFAULT_RNG_SEED = 0
DEFAULT_SEED_POSE = 'ik_seed'

DAMPING = 1e-6          # [m^2] constant part of lambda^2
LM_GAIN = 0.1           # [1] lambda^2 = DAMPING + LM_GAIN |e|^2 (Levenberg-Marquardt style)
NULL_OFF2 = 1e-3 ** 2   # [m^2] below this squared error the null-space pull is switched off
K_NULL = 0.1            # [1] null-space pull toward the seed per iteration
MAX_STEP = 0.5          # [rad] largest joint step per iteration (infinity norm)
ATTEMPT_ITERATIONS = 60  # iterations before an attempt that has not converged is restarted
STALL_RATIO = 0.995     # an attempt stalls when the error shrinks less than this over STALL_WINDOW
STALL_WINDOW = 8
PINV_SINGULAR = 1e-12   # relative det(J J^T) below which the paper method uses an SVD pinv
PATH_SEGMENT_STEP = 0.05  # [rad] joint-space sampling of the straight seed->restart segment


@dataclass
class IKResult:
    """
    Outcome of :func:`solve_ik`.

    Fields:
        q: solution (6,) [rad], DH order.
        path: joint path (M, 6) [rad] from the seed (row 0) to ``q`` (last row).
        time: (M,) [s] time stamps of the path rows (paper: t = k T/N; robust: evenly spread
            over ``path_duration``, a pseudo-time: the solver iterates are not a timed motion).
        position_error: distance [m] between the target and the foot position of ``q``.
        iterations: solver iterations (paper: its number of steps).
        method: ``'robust'`` or ``'paper'``.
        within_limits: whether ``q`` and every path row are inside the joint limits.
        success: ``position_error <= tol`` and ``within_limits``.
        restarts: number of random restarts used (robust only).
        solve_time: wall time [s] spent in the solver.
        target: target foot position (3,) [m] in dh_base.

    """

    q: np.ndarray
    path: np.ndarray
    time: np.ndarray
    position_error: float
    iterations: int
    method: str
    within_limits: bool
    success: bool
    restarts: int = 0
    solve_time: float = 0.0
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))


def default_seed(model=None):
    """Return the default IK seed (6,) [rad] of either leg: the model's named pose ``ik_seed``."""
    return np.array((model or load_model()).named_poses[DEFAULT_SEED_POSE], dtype=float)


def _check_target(target):
    try:
        target = np.asarray(target, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidRequest(f'target is not numeric: {exc}') from None
    if target.shape != (3,):
        raise InvalidRequest(f'target must be 3 values (x, y, z) [m], got shape {target.shape}')
    if not np.all(np.isfinite(target)):
        raise InvalidRequest('target contains NaN or inf')
    return target


def _check_seed(leg, seed, model):
    if seed is None or (not np.isscalar(seed) and len(seed) == 0):
        return default_seed(model)
    seed = as_joint_array(seed, 'seed')
    if seed.shape != (6,):
        raise InvalidRequest(f'seed must be 6 joint values, got shape {seed.shape}')
    fast = _fast(leg)
    if not all(lo <= v <= hi for v, lo, hi in zip(seed.tolist(), fast.lower, fast.upper)):
        bad = [f'{name} {np.rad2deg(v):.2f} deg not in [{np.rad2deg(lo):.1f}, '
               f'{np.rad2deg(hi):.1f}]'
               for name, v, lo, hi in zip(leg.joint_names, seed, leg.lower, leg.upper)
               if not lo <= v <= hi]
        raise InvalidRequest('seed outside the joint limits: ' + '; '.join(bad))
    return seed


def _check_positive(name, value, integer=False):
    ok = (isinstance(value, (int, np.integer)) if integer else
          isinstance(value, (int, float, np.integer, np.floating)))
    if not ok or not math.isfinite(value) or value <= 0:
        raise InvalidRequest(f'{name} must be a positive {"integer" if integer else "number"}, '
                             f'got {value!r}')


def _check_reach(leg, target, tol):
    """Raise UnreachableTarget when ``target`` [m] is farther from the hip than the leg reaches."""
    fast = _fast(leg)
    # hypot, not a sum of squares: a finite but huge target must not overflow.
    hip_distance = math.hypot(*(float(t) - h for t, h in zip(target, fast.hip)))
    if hip_distance > fast.reach + tol:
        raise UnreachableTarget(
            f'target out of reach: {hip_distance:.4f} m from the hip centre, the leg reaches at '
            f'most {fast.reach:.4f} m ({hip_distance - fast.reach:.4f} m too far)',
            position_error=hip_distance - fast.reach)


def solve_ik(leg, target_dh, seed=None, method=METHOD_ROBUST, tol=DEFAULT_TOL,
             timeout=DEFAULT_TIMEOUT, max_iterations=DEFAULT_MAX_ITERATIONS,
             paper_steps=DEFAULT_PAPER_STEPS, rng=None, path_duration=DEFAULT_PATH_DURATION,
             model=None, clock=time.perf_counter):
    """
    Solve the foot-tip position IK of ``leg`` for ``target_dh`` (3,) [m] in dh_base.

    Inputs:
        leg: ``'left'``, ``'right'`` or a LegModel.
        target_dh: target foot-tip position (3,) [m] in dh_base.
        seed: start configuration (6,) [rad] inside the limits; None/empty = :func:`default_seed`.
        method: ``'robust'`` (default; ``''`` means the same) or ``'paper'``.
        tol: position tolerance [m] of the robust method (the paper method only reports).
        timeout: wall-time budget [s] of the robust method.
        max_iterations: iteration budget of the robust method, over all restarts.
        paper_steps: number of steps N of the paper method (dt = T/N).
        rng: numpy Generator or int seed for the restarts (default: seed 0, reproducible).
        path_duration: T [s] of the paper straight line; time span of the returned path.
        clock: the time source [s] of ``timeout`` and ``IKResult.solve_time`` (the caller's:
            a node passes its wall clock, a test a fake one).
        model: RobotModel (default :func:`load_model`).

    Result:
        IKResult.

    Errors:
        InvalidRequest: bad leg, shapes, NaN/inf, seed outside the limits, bad method/options.
        UnreachableTarget: the target is beyond the leg's reach (both methods), or (robust) no
            in-limit solution within ``tol`` was found; the message gives the best distance [m].
        IKTimeout: (robust) the time budget ran out before the tolerance was met.

    """
    model = model or load_model()
    leg = get_leg(leg, model)
    target = _check_target(target_dh)
    seed = _check_seed(leg, seed, model)
    method = method or METHOD_ROBUST
    if method not in METHODS:
        raise InvalidRequest(f'unknown method {method!r}: expected "" (robust) or "paper"')
    _check_positive('path_duration', path_duration)
    _check_reach(leg, target, tol)
    if method == METHOD_PAPER:
        _check_positive('paper_steps', paper_steps, integer=True)
        return solve_ik_paper(leg, target, seed, paper_steps, path_duration, tol, clock)
    _check_positive('tol', tol)
    _check_positive('timeout', timeout)
    _check_positive('max_iterations', max_iterations, integer=True)
    if rng is None or isinstance(rng, (int, np.integer)):
        # The generator of the restarts is made at the first restart (most solves need none,
        # and making one costs about as much as a whole solve): the same numbers either way.
        rng = DEFAULT_RNG_SEED if rng is None else int(rng)
    elif not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(rng)
    return _solve_robust(leg, target, seed, tol, timeout, max_iterations, rng, path_duration,
                         clock)


def solve_ik_paper(leg, target, seed, steps=DEFAULT_PAPER_STEPS,
                   duration=DEFAULT_PATH_DURATION, tol=DEFAULT_TOL, clock=time.perf_counter):
    """
    Run the report's open-loop inverse-Jacobian scheme (section C).

    ``theta_{k+1} = theta_k + dt pinv(J(theta_k)) (Pd - P0)/T`` for k = 0..N-1, dt = T/N.
    No feedback, no limits: the result's position_error and within_limits say how it went.
    """
    t0 = clock()
    leg = get_leg(leg)
    fast = _fast(leg)
    q = [float(v) for v in seed]
    p0 = fast.fk(q)
    dt = duration / steps
    vx, vy, vz = ((float(t) - p) / duration for t, p in zip(target, p0))
    zeros = [0.0] * 6
    path = [q]
    for _ in range(steps):
        cols = fast.fk_jac(q)[3]
        step = _pinv_times(cols, zeros, vx, vy, vz)
        q = [v + dt * s for v, s in zip(q, step)]
        path.append(q)
    path = np.array(path)
    q = path[-1].copy()
    error = float(np.linalg.norm(foot_position(leg, q) - target))
    inside = bool(np.all(leg.within_limits(path)))
    return IKResult(q=q, path=path, time=np.linspace(0.0, duration, steps + 1),
                    position_error=error, iterations=steps, method=METHOD_PAPER,
                    within_limits=inside, success=bool(error <= tol and inside),
                    solve_time=clock() - t0, target=np.array(target, dtype=float))


def _solve_robust(leg, target, seed, tol, timeout, max_iterations, rng, path_duration, clock):
    t_start = clock()
    fast = _fast(leg)
    tx, ty, tz = (float(v) for v in target)
    lower, upper = fast.lower, fast.upper
    ref = [float(v) for v in seed]
    tol2 = tol * tol
    deadline = t_start + timeout
    best_err2, best_q, best_iterates, best_len = math.inf, list(ref), [list(ref)], 1
    iterations = restarts = 0
    start = list(ref)
    timed_out = False
    while True:
        q = list(start)
        iterates = [list(q)]
        history = []
        attempt = 0
        while True:
            px, py, pz, cols = fast.fk_jac(q)
            ex, ey, ez = tx - px, ty - py, tz - pz
            err2 = ex * ex + ey * ey + ez * ez
            if err2 < best_err2:
                best_err2, best_q, best_iterates, best_len = err2, q, iterates, len(iterates)
            if err2 <= tol2:
                break
            history.append(err2)
            if (attempt >= ATTEMPT_ITERATIONS or iterations >= max_iterations
                    or (attempt >= STALL_WINDOW
                        and err2 > STALL_RATIO * STALL_RATIO * history[-STALL_WINDOW - 1]
                        and err2 > 1e4 * tol2)):
                break
            if (iterations & 7) == 7 and clock() > deadline:
                timed_out = True
                break
            # Null-space pull toward the seed (only while far from the target: the last
            # iterations are pure damped Gauss-Newton, which converges quadratically).
            pull = K_NULL if err2 > NULL_OFF2 else 0.0
            zs = [pull * (r - v) for r, v in zip(ref, q)]
            dq = _dls_step(cols, zs, ex, ey, ez, DAMPING + LM_GAIN * err2, None)
            # Active set: a joint at a bound that the step pushes outward is frozen, re-solve.
            frozen = [(v <= lo and s < 0.0) or (v >= hi and s > 0.0)
                      for v, s, lo, hi in zip(q, dq, lower, upper)]
            if any(frozen):
                zs = [0.0 if f else z for z, f in zip(zs, frozen)]
                dq = _dls_step(cols, zs, ex, ey, ez, DAMPING + LM_GAIN * err2, frozen)
            big = max(abs(v) for v in dq)
            scale = MAX_STEP / big if big > MAX_STEP else 1.0
            q = [min(max(v + scale * s, lo), hi) for v, s, lo, hi in zip(q, dq, lower, upper)]
            iterates.append(q)
            iterations += 1
            attempt += 1
        if err2 <= tol2 or timed_out or iterations >= max_iterations:
            break
        restarts += 1
        rng = np.random.default_rng(rng)     # an int seed the first time, then the generator
        start = [float(v) for v in rng.uniform(lower, upper)]
    error = math.sqrt(best_err2)
    q_best = np.array(best_q)
    path = _robust_path(seed, best_iterates[:best_len])
    # Every iterate is clamped into the box and the seed->restart segment joins two in-limit
    # points of a convex box, so the whole path is inside the limits by construction.
    inside = all(lo <= v <= hi for v, lo, hi in zip(best_q, lower, upper))
    result = IKResult(
        q=q_best, path=path, time=np.arange(len(path)) * (path_duration / max(1, len(path) - 1)),
        position_error=error, iterations=iterations, method=METHOD_ROBUST,
        within_limits=inside, success=error <= tol,
        restarts=restarts, solve_time=clock() - t_start, target=np.array(target))
    if error <= tol:
        return result
    where = (f'closest in-limit foot position found is {error:.6f} m away (tolerance {tol:g} m) '
             f'after {iterations} iterations, {restarts} restarts')
    if timed_out:
        raise IKTimeout(f'IK timeout after {timeout:g} s: {where}', error, result)
    raise UnreachableTarget(f'target not reachable inside the joint limits: {where}', error,
                            result)


def _pinv_times(cols, zeros, vx, vy, vz):
    """
    Return pinv(J) v for the 3x6 Jacobian columns ``cols``, as MATLAB's pinv would.

    J^T (J J^T)^-1 v when J has full row rank (the usual case, exact there); numpy's SVD pinv
    when J J^T is numerically singular (relative determinant below PINV_SINGULAR).
    """
    a00 = a01 = a02 = a11 = a12 = a22 = 0.0
    for cx, cy, cz in cols:
        a00 += cx * cx
        a01 += cx * cy
        a02 += cx * cz
        a11 += cy * cy
        a12 += cy * cz
        a22 += cz * cz
    det = (a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a02 * a12)
           + a02 * (a01 * a12 - a02 * a11))
    scale = (a00 + a11 + a22) / 3.0
    if det <= PINV_SINGULAR * scale * scale * scale:
        return (np.linalg.pinv(np.array(cols).T) @ [vx, vy, vz]).tolist()
    return _dls_step(cols, zeros, vx, vy, vz, 0.0, None)


def _dls_step(cols, zs, ex, ey, ez, lam, frozen):
    """Damped least-squares step dq = z + J^T (J J^T + lam I)^-1 (e - J z) (frozen columns 0)."""
    if frozen is not None:
        cols = [(0.0, 0.0, 0.0) if f else c for c, f in zip(cols, frozen)]
    a00 = a01 = a02 = a11 = a12 = a22 = 0.0
    jzx = jzy = jzz = 0.0
    for (cx, cy, cz), zj in zip(cols, zs):
        a00 += cx * cx
        a01 += cx * cy
        a02 += cx * cz
        a11 += cy * cy
        a12 += cy * cz
        a22 += cz * cz
        jzx += cx * zj
        jzy += cy * zj
        jzz += cz * zj
    a00 += lam
    a11 += lam
    a22 += lam
    rx, ry, rz = ex - jzx, ey - jzy, ez - jzz
    # Symmetric positive-definite 3x3 solve by the adjugate.
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    inv_det = 1.0 / (a00 * c00 + a01 * c01 + a02 * c02)
    wx = (c00 * rx + c01 * ry + c02 * rz) * inv_det
    wy = (c01 * rx + c11 * ry + c12 * rz) * inv_det
    wz = (c02 * rx + c12 * ry + c22 * rz) * inv_det
    return [zj + cx * wx + cy * wy + cz * wz for (cx, cy, cz), zj in zip(cols, zs)]


def _robust_path(seed, iterates):
    """Join seed, (if the attempt began elsewhere) a straight joint-space segment, iterates."""
    seed = np.asarray(seed, dtype=float)
    iterates = np.asarray(iterates, dtype=float)
    gap = float(np.max(np.abs(iterates[0] - seed)))
    if gap == 0.0:
        return iterates
    n = max(1, int(math.ceil(gap / PATH_SEGMENT_STEP)))
    s = np.linspace(0.0, 1.0, n + 1)[:-1, None]
    return np.vstack([seed + s * (iterates[0] - seed), iterates])
