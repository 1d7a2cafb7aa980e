"""
``hubo-report BAG -o DIR``: the report's figures from a recorded bag, as PNG files + an index.

What the report's MATLAB GUI showed, written as files (matplotlib, Agg backend, no display):

- ``joint_angles.png``: the 12 joint angles [deg] over time (from ``/joint_states``);
- ``foot_positions.png``: both feet [m] in base_link over time (forward kinematics of the
  recorded joint angles, ``hubo_kinematics.kinematics.foot_position``);
- ``torques_<k>_<motion>.png``: joint torques [N m] per joint for each motion played
  (report Figs. 7-9 and the walk overview; the motions from hubo-bringup's
  ``/hubo/bringup/motion`` requests, else one per ``/hubo/trajectory`` plan);
- ``walk_poses.png``: left-leg torques for each pose transition of the walk (Figs. 10-15;
  transitions = the plan's segments, split where every joint velocity of the plan is zero);
- ``vibration.png``: swing-leg hip roll and pitch with PD (``/hubo/vibration/state``) and
  without (``/hubo/vibration/open_loop``) against the commanded angle (Fig. 17);
- ``workspace.png``: sampled foot workspace of both legs within the joint limits (Fig. 3);
- ``ik_demo.png``: the report's open-loop IK of the right leg from (-0.125, 0.23, -1.21) to
  (-0.5, -0.6, -0.5) in dh_base (Fig. 5), computed directly.

``index.md`` and ``index.html`` list the figures with one line each (and the bag's topics).
Times on the axes are seconds since the first recorded ``/joint_states`` sample (header stamps).
"""

import argparse
import html
from pathlib import Path
import sys

from hubo_description import registry
import numpy as np

from .bag import bag_summary, read_messages

IK_START_DH = (-0.125, 0.23, -1.21)     # [m] report section C, Fig. 5
IK_TARGET_DH = (-0.5, -0.6, -0.5)       # [m]
EVENT_SLACK_S = 0.2                     # [s] a plan may arrive this much before its request
ZERO_VELOCITY_TOL = 1e-6                # [rad/s] plan points below this are pose boundaries
WORKSPACE_SAMPLES = 4000
LEG_PREFIX = {'left': 'l_', 'right': 'r_'}


def _stamp(header, fallback_ns):
    t = header.stamp.sec + header.stamp.nanosec * 1e-9
    return t if t > 0.0 else fallback_ns * 1e-9


def _duration(d):
    return d.sec + d.nanosec * 1e-9


class Stream:
    """A JointState topic as arrays: t (N,) [s], names, position/velocity/effort (N, J)."""

    def __init__(self):
        self.t, self.names, self.rows = [], None, {'position': [], 'velocity': [], 'effort': []}
        self.name_rows = []

    def add(self, t, msg):
        """Append one message (rows with other joint names are kept with their names)."""
        self.t.append(t)
        names = list(msg.name)
        self.names = self.names or names
        self.name_rows.append(names)
        for key in self.rows:
            values = np.asarray(getattr(msg, key), dtype=float)
            self.rows[key].append(values if len(values) == len(names) else
                                  np.full(len(names), np.nan))

    def array(self, key, names=None):
        """(N, len(names)) values of ``key`` for ``names`` (NaN where a row lacks a name)."""
        names = names or self.names or []
        out = np.full((len(self.t), len(names)), np.nan)
        for i, (row_names, values) in enumerate(zip(self.name_rows, self.rows[key])):
            index = {n: k for k, n in enumerate(row_names)}
            for j, n in enumerate(names):
                if n in index:
                    out[i, j] = values[index[n]]
        return out

    @property
    def times(self):
        """(N,) [s]."""
        return np.asarray(self.t, dtype=float)


class Recording:
    """Everything the figures need from one bag."""

    def __init__(self, bag):
        self.bag = Path(bag)
        self.topics, self.storage, self.version = bag_summary(self.bag)
        self.streams = {}
        self.plans = []
        self.torque_plans = []
        self.events = []
        for topic, t_ns, msg in read_messages(self.bag):
            if topic == registry.BRINGUP_MOTION:
                self.events.append((t_ns * 1e-9, str(msg.data).split()[0] if msg.data else ''))
            elif topic in (registry.TRAJECTORY, registry.TRAJECTORY_TORQUES):
                plan = {'t': _stamp(msg.header, t_ns), 'recv': t_ns * 1e-9,
                        'name': msg.header.frame_id, 'joints': list(msg.joint_names),
                        'time': np.array([_duration(p.time_from_start) for p in msg.points]),
                        'position': _points(msg, 'positions'),
                        'velocity': _points(msg, 'velocities'),
                        'effort': _points(msg, 'effort')}
                (self.plans if topic == registry.TRAJECTORY else self.torque_plans).append(plan)
            elif hasattr(msg, 'name') and hasattr(msg, 'position'):
                self.streams.setdefault(topic, Stream()).add(_stamp(msg.header, t_ns), msg)
        js = self.streams.get(registry.JOINT_STATES)
        self.t0 = js.t[0] if js and js.t else min(
            [s.t[0] for s in self.streams.values() if s.t] + [p['t'] for p in self.plans] + [0])

    def stream(self, topic):
        """Return the Stream of ``topic``, or None when nothing was recorded."""
        s = self.streams.get(topic)
        return s if s is not None and s.t else None

    def motion_windows(self):
        """
        ``[(name, t_start, t_end, plans)]`` [s, relative]: one window per motion played.

        With hubo-bringup's ``/hubo/bringup/motion`` events in the bag, a window runs from one
        request to the next and holds the plans received in it (a looping motion's later passes
        included); its start is the first plan's start stamp. Without events, every plan is a
        window of its own, named ``motion<k>``.
        """
        plans = sorted(self.plans, key=lambda p: p['recv'])
        js = self.stream(registry.JOINT_STATES)
        t_last = (js.t[-1] if js else max([p['t'] for p in plans] + [self.t0])) - self.t0
        windows = []
        if self.events:
            events = sorted(self.events)
            for k, (t_req, name) in enumerate(events):
                t_next = events[k + 1][0] if k + 1 < len(events) else float('inf')
                mine = [p for p in plans if t_req - EVENT_SLACK_S <= p['recv'] < t_next]
                start = (mine[0]['t'] if mine else t_req) - self.t0
                end = min(t_next - self.t0, t_last)
                windows.append((name or f'motion{k}', max(start, 0.0), end, mine))
            return [w for w in windows if w[2] > w[1]]
        for k, plan in enumerate(sorted(plans, key=lambda p: p['t'])):
            start = plan['t'] - self.t0
            end = plans[k + 1]['t'] - self.t0 if k + 1 < len(plans) else t_last
            windows.append((motion_name(plan, k), max(start, 0.0), end, [plan]))
        return windows


def _points(msg, field):
    rows = [np.asarray(getattr(p, field), dtype=float) for p in msg.points]
    if not rows or any(len(r) != len(msg.joint_names) for r in rows):
        return np.zeros((len(rows), 0))
    return np.vstack(rows)


def motion_name(plan, index):
    """
    Name the motion of a plan: its header.frame_id when that names a motion, else ``motion<k>``.

    >>> motion_name({'name': 'walk'}, 0), motion_name({'name': ''}, 2)
    ('walk', 'motion2')
    """
    name = str(plan.get('name', '')).split(':')[0].strip()
    return name if name in registry.MOTIONS else f'motion{index}'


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


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


def _leg_names(model, leg):
    return [n for n in model.joint_names if n.startswith(LEG_PREFIX[leg])]


def fig_joint_angles(rec, model, out):
    """Joint angles [deg] of both legs over time."""
    js = rec.stream(registry.JOINT_STATES)
    if js is None:
        return None
    plt = _plt()
    t = js.times - rec.t0
    fig, axes = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    for ax, leg in zip(axes, registry.LEGS):
        names = _leg_names(model, leg)
        q = js.array('position', names)
        for j, n in enumerate(names):
            ax.plot(t, np.degrees(q[:, j]), label=n)
        _shade_motions(ax, rec)
        ax.set_title(f'{leg} leg joint angles (/joint_states)')
        ax.set_ylabel('angle [deg]')
        ax.legend(loc='upper right', fontsize=7, ncol=3)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel('time [s]')
    return _save(fig, out / 'joint_angles.png')


def _shade_motions(ax, rec):
    for k, (name, start, end, _) in enumerate(rec.motion_windows()):
        ax.axvspan(start, end, color=f'C{k % 10}', alpha=0.06)
        ax.text(start, 1.0, f' {name}', transform=ax.get_xaxis_transform(), fontsize=7,
                va='top')


def fig_foot_positions(rec, model, out):
    """Both feet [m] in base_link over time (FK of the recorded joint angles)."""
    from hubo_description.frames import point_from_dh_base
    from hubo_kinematics.kinematics import foot_position
    js = rec.stream(registry.JOINT_STATES)
    if js is None:
        return None
    plt = _plt()
    t = js.times - rec.t0
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for leg, style in (('left', '-'), ('right', '--')):
        q = js.array('position', _leg_names(model, leg))
        ok = np.all(np.isfinite(q), axis=1)
        p = np.full((len(t), 3), np.nan)
        p[ok] = point_from_dh_base(foot_position(leg, q[ok]), 'base_link')
        for k, (ax, axis) in enumerate(zip(axes, ('x (forward)', 'y (left)', 'z (up)'))):
            ax.plot(t, p[:, k], style, label=f'{leg} foot')
            ax.set_ylabel(f'{axis} [m]')
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc='upper right', fontsize=8)
    axes[0].set_title('Foot positions in base_link (forward kinematics of /joint_states)')
    axes[-1].set_xlabel('time [s]')
    return _save(fig, out / 'foot_positions.png')


def fig_torques_per_motion(rec, model, out):
    """One figure per motion window: torques [N m] of every joint, left and right leg."""
    tq = rec.stream(registry.JOINT_TORQUES)
    if tq is None:
        return []
    plt = _plt()
    t = tq.times - rec.t0
    paths = []
    windows = rec.motion_windows() or [('all', 0.0, float(t[-1]), None)]
    for k, (name, start, end, _) in enumerate(windows):
        sel = (t >= start) & (t <= end)
        if not np.any(sel):
            continue
        fig, axes = plt.subplots(1, 2, figsize=(13, 5), sharey=True)
        for ax, leg in zip(axes, registry.LEGS):
            names = _leg_names(model, leg)
            tau = tq.array('effort', names)[sel]
            for j, n in enumerate(names):
                ax.plot(t[sel] - start, tau[:, j], label=n)
            ax.set_title(f'{leg} leg')
            ax.set_xlabel(f'time since {name} started [s]')
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        axes[0].set_ylabel('joint torque [N m]')
        fig.suptitle(f'Joint torques, "{name}" motion (/hubo/joint_torques, Newton-Euler)')
        paths.append(_save(fig, out / f'torques_{k}_{name}.png'))
    return paths


def fig_walk_poses(rec, model, out):
    """Left-leg torques [N m] for each pose transition of the first walk plan (Figs. 10-15)."""
    tq = rec.stream(registry.JOINT_TORQUES)
    walks = [w for w in rec.motion_windows() if w[0] == 'walk']
    if tq is None or not walks:
        return None
    name, start, end, plans = walks[0]
    if not plans:
        return None
    # A looping walk's later plans are its looped part alone (the poses, without the blend-in).
    plan = plans[1] if len(plans) > 1 else plans[0]
    start = plan['t'] - rec.t0
    bounds = pose_boundaries(plan['time'], plan['velocity'])
    segments = [(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b - a > 1e-6]
    if not segments:
        return None
    segments = segments[-6:] if len(segments) > 6 else segments
    plt = _plt()
    t = tq.times - rec.t0 - start
    names = _leg_names(model, 'left')
    tau = tq.array('effort', names)
    cols = 3
    rows = int(np.ceil(len(segments) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(14, 4 * rows), squeeze=False)
    for i, (a, b) in enumerate(segments):
        ax = axes.flat[i]
        sel = (t >= a) & (t <= b)
        for j, n in enumerate(names):
            ax.plot(t[sel] - a, tau[sel, j], label=n)
        ax.set_title(f'walk pose {i + 1} (plan {a:.2f}-{b:.2f} s)')
        ax.set_xlabel('time in segment [s]')
        ax.set_ylabel('torque [N m]')
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(segments):]:
        ax.axis('off')
    axes.flat[0].legend(fontsize=7)
    fig.suptitle('Left-leg joint torques for each pose of the walk (report Figs. 10-15)')
    return _save(fig, out / 'walk_poses.png')


def fig_vibration(rec, out):
    """Swing-leg hip roll/pitch with PD, without PD, and the commanded angle (Fig. 17)."""
    closed = rec.stream(registry.VIBRATION_STATE)
    opened = rec.stream(registry.VIBRATION_OPEN_LOOP)
    if closed is None and opened is None:
        return None
    js = rec.stream(registry.JOINT_STATES)
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True)
    for col, axis in enumerate(('roll', 'pitch')):
        for stream, label, style in ((opened, 'without PD (open loop)', 'tab:red'),
                                     (closed, 'with PD', 'tab:blue')):
            if stream is None:
                continue
            t, value, ref = _axis_series(stream, js, axis)
            axes[0, col].plot(t - rec.t0, np.degrees(value), color=style, label=label, lw=0.8)
            axes[1, col].plot(t - rec.t0, np.degrees(value - ref), color=style, label=label,
                              lw=0.8)
            if stream is closed or closed is None:
                axes[0, col].plot(t - rec.t0, np.degrees(ref), 'k--', lw=0.8,
                                  label='commanded (/joint_states)')
        axes[0, col].set_title(f'swing-leg hip {axis}')
        axes[0, col].set_ylabel('angle [deg]')
        axes[1, col].set_title(f'hip {axis} vibration (actual - commanded)')
        axes[1, col].set_ylabel('deviation [deg]')
        axes[1, col].set_xlabel('time [s]')
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc='upper right')
    fig.suptitle('Swing-leg vibration with and without the PD controller (report Fig. 17)')
    return _save(fig, out / 'vibration.png')


def _axis_series(stream, js, axis):
    """Return times, the value of the joint named ``*_hip_<axis>`` per message, and its command."""
    t = stream.times
    value = np.full(len(t), np.nan)
    ref = np.full(len(t), np.nan)
    names = [next((n for n in row if n.endswith(f'hip_{axis}')), None)
             for row in stream.name_rows]
    for i, (row, values, n) in enumerate(zip(stream.name_rows, stream.rows['position'], names)):
        if n is not None:
            value[i] = values[row.index(n)]
    if js is not None:
        jt = js.times
        for n in {n for n in names if n}:
            cmd = js.array('position', [n])[:, 0]
            sel = np.array([m == n for m in names])
            ref[sel] = np.interp(t[sel], jt, cmd)
    else:
        ref[:] = 0.0
    return t, value, ref


def fig_workspace(model, out, n=WORKSPACE_SAMPLES):
    """Plot the sampled foot workspace of both legs in dh_base (Fig. 3)."""
    from hubo_kinematics.workspace import sample_workspace
    plt = _plt()
    fig = plt.figure(figsize=(12, 5.5))
    ax3 = fig.add_subplot(1, 2, 1, projection='3d')
    ax2 = fig.add_subplot(1, 2, 2)
    rng = np.random.default_rng(0)
    for leg, colour in (('left', 'tab:blue'), ('right', 'tab:red')):
        p = sample_workspace(leg, n, rng)
        ax3.scatter(p[:, 0], p[:, 1], p[:, 2], s=0.5, alpha=0.3, color=colour,
                    label=f'{leg} leg')
        ax2.scatter(p[:, 0], p[:, 2], s=0.5, alpha=0.3, color=colour, label=f'{leg} leg')
    ax3.set_xlabel('x (left) [m]')
    ax3.set_ylabel('y (backward) [m]')
    ax3.set_zlabel('z (up) [m]')
    ax3.set_title(f'Foot workspace, {n} samples per leg (dh_base)')
    ax3.legend(markerscale=10)
    ax2.set_xlabel('x (left) [m]')
    ax2.set_ylabel('z (up) [m]')
    ax2.set_title('Front view (x-z)')
    ax2.set_aspect('equal')
    ax2.legend(markerscale=10)
    ax2.grid(alpha=0.3)
    fig.suptitle('Workspace of the legs within the joint limits (report Fig. 3)')
    return _save(fig, out / 'workspace.png')


def ik_demo(model=None):
    """Compute the IK demonstration: (q at the start point, IKResult of the paper method)."""
    from hubo_kinematics.ik import solve_ik
    start = solve_ik('right', np.array(IK_START_DH), model=model)
    result = solve_ik('right', np.array(IK_TARGET_DH), seed=start.q, method='paper',
                      model=model)
    return start.q, result


def fig_ik_demo(model, out):
    """Joint path and foot path of the report's open-loop IK (Fig. 5)."""
    from hubo_kinematics.kinematics import foot_position
    q0, res = ik_demo(model)
    plt = _plt()
    fig = plt.figure(figsize=(13, 5.5))
    ax1 = fig.add_subplot(1, 2, 1)
    names = _leg_names(model, 'right')
    for j, n in enumerate(names):
        ax1.plot(res.time, np.degrees(res.path[:, j]), label=n)
    ax1.set_xlabel('path time t [s] (P(t) moves on a straight line in T = '
                   f'{res.time[-1]:g} s)')
    ax1.set_ylabel('joint angle [deg]')
    ax1.set_title(f'Right-leg joint angles, open-loop pinv(J) IK, {res.iterations} steps')
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7)
    ax2 = fig.add_subplot(1, 2, 2, projection='3d')
    p = foot_position('right', res.path)
    line = np.array([IK_START_DH, IK_TARGET_DH])
    ax2.plot(p[:, 0], p[:, 1], p[:, 2], label='foot path (FK of the joint path)')
    ax2.plot(line[:, 0], line[:, 1], line[:, 2], 'k--', label='desired straight line')
    ax2.scatter(*line.T, color=['tab:green', 'tab:red'], s=30)
    ax2.set_xlabel('x (left) [m]')
    ax2.set_ylabel('y (backward) [m]')
    ax2.set_zlabel('z (up) [m]')
    limits = 'inside' if res.within_limits else 'OUTSIDE'
    ax2.set_title(f'Foot path in dh_base: final error {res.position_error * 1e3:.2f} mm, '
                  f'path {limits} the limits', fontsize=9)
    ax2.legend(fontsize=7)
    fig.suptitle('IK demonstration: (-0.125, 0.23, -1.21) -> (-0.5, -0.6, -0.5) m '
                 '(report Fig. 5)')
    return _save(fig, out / 'ik_demo.png')


DESCRIPTIONS = {
    'joint_angles.png': 'Joint angles of both legs over the recording (/joint_states); '
                        'shaded: the motions played.',
    'foot_positions.png': 'Foot positions in base_link from forward kinematics of the '
                          'recorded joint angles.',
    'walk_poses.png': "Left-leg torques during each of the walk's pose transitions "
                      '(report Figs. 10-15).',
    'vibration.png': 'Swing-leg hip roll and pitch with the PD loop and open loop, against '
                     'the commanded angle (report Fig. 17).',
    'workspace.png': 'Foot workspace of both legs sampled within the joint limits '
                     '(report Fig. 3).',
    'ik_demo.png': "Report's open-loop pinv(J) IK of the right leg, joint and foot paths "
                   '(report Fig. 5).',
}


def describe(path):
    """One line about a figure file."""
    name = Path(path).name
    if name.startswith('torques_'):
        motion = name[:-4].split('_', 2)[-1]
        fig = {'stand': ' (report Fig. 7)', 'swing': ' (Fig. 8)', 'kick': ' (Fig. 9)',
               'walk': ' (Figs. 10-15 overview)'}.get(motion, '')
        return f'Joint torques of every joint while "{motion}" played{fig}.'
    return DESCRIPTIONS.get(name, name)


def write_index(out, figures, rec, notes):
    """Write ``index.md`` and ``index.html``; return the Markdown path."""
    rows = [(Path(f).name, describe(f)) for f in figures]
    topics = sorted(rec.topics.items())
    md = [f'# HUBO FX-1 suite report: `{rec.bag}`', '',
          f'Bag: rosbag2 version {rec.version}, storage {rec.storage}.', '', '## Figures', '']
    md += [f'- [{name}]({name}): {text}' for name, text in rows]
    md += ['', '## Topics in the bag', '', '| topic | type | messages |', '|---|---|---|']
    md += [f'| {t} | {ty} | {n} |' for t, (ty, n) in topics]
    if notes:
        md += ['', '## Notes', ''] + [f'- {n}' for n in notes]
    (out / 'index.md').write_text('\n'.join(md) + '\n')
    esc = html.escape
    body = [f'<h1>HUBO FX-1 suite report</h1><p>Bag <code>{esc(str(rec.bag))}</code>: rosbag2 '
            f'version {rec.version}, storage {esc(rec.storage)}.</p><ul>']
    body += [f'<li><a href="{esc(n)}">{esc(n)}</a>: {esc(t)}<br><img src="{esc(n)}" '
             f'width="720"></li>' for n, t in rows]
    body += ['</ul><h2>Topics</h2><table border="1"><tr><th>topic</th><th>type</th>'
             '<th>messages</th></tr>']
    body += [f'<tr><td>{esc(t)}</td><td>{esc(ty)}</td><td>{n}</td></tr>'
             for t, (ty, n) in topics]
    body += ['</table>'] + [f'<p>{esc(n)}</p>' for n in notes]
    (out / 'index.html').write_text('<!DOCTYPE html><html><head><meta charset="utf-8">'
                                    '<title>HUBO FX-1 report</title></head><body>'
                                    + '\n'.join(body) + '</body></html>\n')
    return out / 'index.md'


def write_report(bag, out, direct=True):
    """Read ``bag``, write every figure and the index into ``out``; return the index path."""
    from hubo_description.model import load_model
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    model = load_model()
    rec = Recording(bag)
    figures, notes = [], []
    steps = [('joint angles', lambda: fig_joint_angles(rec, model, out)),
             ('foot positions', lambda: fig_foot_positions(rec, model, out)),
             ('torques', lambda: fig_torques_per_motion(rec, model, out)),
             ('walk poses', lambda: fig_walk_poses(rec, model, out)),
             ('vibration', lambda: fig_vibration(rec, out))]
    if direct:
        steps += [('workspace', lambda: fig_workspace(model, out)),
                  ('IK demonstration', lambda: fig_ik_demo(model, out))]
    for what, make in steps:
        try:
            made = make()
        except Exception as err:  # noqa: B902 - one failing figure must not lose the others
            notes.append(f'{what}: not drawn ({type(err).__name__}: {err})')
            continue
        if made is None or made == []:
            notes.append(f'{what}: no data in the bag')
        else:
            figures += made if isinstance(made, list) else [made]
    return write_index(out, figures, rec, notes)


def main(argv=None):
    """Console script ``hubo-report``."""
    p = argparse.ArgumentParser(prog='hubo-report', description=__doc__.strip(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('bag', type=Path, help='rosbag2 directory (with metadata.yaml)')
    p.add_argument('-o', '--out', type=Path, default=None,
                   help='output directory (default BAG/report)')
    p.add_argument('--no-direct', action='store_true',
                   help='skip the figures computed directly (workspace, IK demonstration)')
    p.add_argument('--recover', action='store_true',
                   help='BAG was never closed (recorder killed): rebuild its flushed part as '
                        'BAG_recovered first')
    args = p.parse_args(argv)
    if args.recover:
        from .bag import recover_bag
        fixed = args.bag.with_name(args.bag.name + '_recovered')
        counts = recover_bag(args.bag, fixed)
        print(f'hubo-report: recovered {sum(counts.values())} messages into {fixed}')
        args.bag = fixed
    if not (args.bag / 'metadata.yaml').is_file():
        hint = ' (try --recover)' if list(args.bag.glob('*.mcap')) else ''
        print(f'hubo-report: {args.bag} is not a rosbag2 bag (no metadata.yaml){hint}',
              file=sys.stderr)
        return 2
    index = write_report(args.bag, args.out or args.bag / 'report', not args.no_direct)
    print(f'hubo-report: wrote {index} and {index.with_suffix(".html").name}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
