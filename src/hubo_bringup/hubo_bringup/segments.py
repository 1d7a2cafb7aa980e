"""
Motion segmentation of a recording (pure numpy): which motion played when, and the walk's poses.

Plans are the dicts of :class:`hubo_bringup.recording.Recording` (``t`` start stamp [s],
``recv`` receive time [s], ``name``, ``time`` (K,) [s] plan time, ``position`` (K, J) [rad],
``velocity`` (K, J) [rad/s]);
events are hubo-bringup's ``/hubo/bringup/motion`` requests ``(receive time [s], motion)``.
"""

from hubo_description import registry
from hubo_trajectory.gait import exit_transition_count
import numpy as np

EVENT_SLACK_S = 0.2                     # [s] a plan may arrive this much before its request
ZERO_VELOCITY_TOL = 1e-6                # [rad/s] plan points below this are pose boundaries
MIN_TRANSITION_S = 1e-6                 # [s] shorter spans between poses are no transition
WALK_POSES = 6                          # the gait's poses (report Fig. 6)
STAND_TOL = 1e-9                        # [rad] a plan ending with all joints this near 0 stands


def motion_name(plan, index):
    """
    Name the motion of a plan: its header.frame_id when that names a motion, else ``motion<k>``.

    >>> motion_name({'name': 'walk'}, 0), motion_name({'name': ''}, 2)
    ('walk', 'motion2')
    """
    name = str(plan.get('name', '')).split(':')[0].strip()
    return name if name in registry.MOTIONS else f'motion{index}'


def motion_windows(plans, events, t0, t_last):
    """
    ``[(name, t_start, t_end, plans)]`` [s since ``t0``]: one window per motion played.

    With hubo-bringup's ``/hubo/bringup/motion`` events, a window runs from one request to the
    next and holds the plans received in it (a looping motion's later passes included); its
    start is the first plan's start stamp. Without events, every plan is a window of its own,
    named ``motion<k>``. No window ends after ``t_last`` [s, absolute].
    """
    plans = sorted(plans, key=lambda p: p['recv'])
    t_last -= t0
    windows = []
    if events:
        events = sorted(events)
        for k, (t_req, name) in enumerate(events):
            t_next = events[k + 1][0] if k + 1 < len(events) else float('inf')
            mine = [p for p in plans if t_req - EVENT_SLACK_S <= p['recv'] < t_next]
            start = (mine[0]['t'] if mine else t_req) - t0
            end = min(t_next - t0, t_last)
            windows.append((name or f'motion{k}', max(start, 0.0), end, mine))
        return [w for w in windows if w[2] > w[1]]
    for k, plan in enumerate(sorted(plans, key=lambda p: p['t'])):
        start = plan['t'] - t0
        end = plans[k + 1]['t'] - t0 if k + 1 < len(plans) else t_last
        windows.append((motion_name(plan, k), max(start, 0.0), end, [plan]))
    return windows


def pose_boundaries(times, velocities, tol=ZERO_VELOCITY_TOL):
    """
    Plan times [s] where every joint velocity is zero: the poses between cubic segments.

    Runs of consecutive zero-velocity points (a held pose) keep their first and last time.

    >>> pose_boundaries(np.array([0., 1, 2, 3]), np.array([[0.], [1], [0], [0]]))
    [0.0, 2.0, 3.0]
    """
    if len(times) == 0 or velocities.size == 0:
        return []
    still = np.all(np.abs(velocities) <= tol, axis=1)
    out = []
    for k in np.flatnonzero(still):
        prev_still = k > 0 and still[k - 1]
        next_still = k + 1 < len(still) and still[k + 1]
        if not (prev_still and next_still):
            out.append(float(times[k]))
    return out


def gait_plan(walk_plans):
    """Return the plan of a walk window that holds its gait alone (None without plans)."""
    if not walk_plans:
        return None
    # A looping walk's later plans are its looped part alone (the poses, without the blend-in
    # and the entry from stand).
    return walk_plans[1] if len(walk_plans) > 1 else walk_plans[0]


def pose_transitions(plan, count=WALK_POSES, exit_count=None):
    """
    Return the walk body's ``count`` pose transitions in ``plan``: ``[(a, b)]`` plan times [s].

    They are the last ``count`` transitions, but for a walk that does not loop: its plan ends
    with an exit back to stand after the body, ``exit_count`` transitions (default the gait's,
    :func:`hubo_trajectory.gait.exit_transition_count`), skipped when the plan ends at rest in
    stand (every joint 0) and holds ``count + exit_count`` transitions or more.

    >>> pose_transitions({'time': np.array([0., 1, 2, 3]),
    ...                   'velocity': np.array([[0.], [1], [0], [0]])})
    [(0.0, 2.0), (2.0, 3.0)]
    >>> t = np.arange(0.0, 10.5, 0.5)                      # at rest at every whole second
    >>> walk = {'time': t, 'velocity': (np.arange(t.size) % 2)[:, None] * 1.0,
    ...         'position': np.where(t[:, None] < 10.0, 0.3, 0.0)}     # ends in stand
    >>> pose_transitions(walk, exit_count=3)
    [(1.0, 2.0), (2.0, 3.0), (3.0, 4.0), (4.0, 5.0), (5.0, 6.0), (6.0, 7.0)]
    """
    bounds = pose_boundaries(plan['time'], plan['velocity'])
    spans = [(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b - a > MIN_TRANSITION_S]
    position = np.asarray(plan.get('position', np.zeros((0, 0))))
    if position.size and np.all(np.abs(position[-1]) <= STAND_TOL):
        exit_count = exit_transition_count() if exit_count is None else exit_count
        if len(spans) >= count + exit_count:
            spans = spans[:len(spans) - exit_count]
    return spans[-count:]
