"""
The report's figures as PNG files (matplotlib, Agg backend, no display).

Each ``fig_*`` writes its file(s) into ``out`` and returns the path(s), or None (``[]``) when the
recording has no data for it. Figures of recorded data take a
:class:`hubo_bringup.recording.Recording`; times on their axes are seconds since its ``t0``.
Fig. 3 (workspace) and Fig. 17 (vibration) are drawn by the packages that own their math
(:func:`hubo_kinematics.workspace.plot_workspace`, :func:`hubo_vibration.plot.plot_hip_traces`);
the IK demonstration (Fig. 5) is computed by :func:`hubo_kinematics.demo.ik_demo`.
"""

from hubo_description import registry
from hubo_description.frames import point_from_dh_base
from hubo_dynamics.balance_plot import plot_loaded_torques, plot_zmp_path
from hubo_kinematics.demo import ik_demo
from hubo_kinematics.kinematics import foot_position
from hubo_kinematics.workspace import plot_workspace
from hubo_vibration.plant import AXES as HIP_AXES
from hubo_vibration.plot import HipTrace, plot_hip_traces
import numpy as np

from .segments import EVENT_SLACK_S, gait_plan, pose_transitions

WORKSPACE_SAMPLES = 4000                # foot positions drawn per leg in workspace.png
WORKSPACE_SEED = 0
FIGURE_DPI = 110


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    _plt().close(fig)
    return path


def _leg_names(model, leg):
    return list(model.leg(leg).joint_names)


def _shade_motions(ax, rec):
    for k, (name, start, end, _) in enumerate(rec.motion_windows()):
        ax.axvspan(start, end, color=f'C{k % 10}', alpha=0.06)
        ax.text(start, 1.0, f' {name}', transform=ax.get_xaxis_transform(), fontsize=7,
                va='top')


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


def fig_foot_positions(rec, model, out):
    """Both feet [m] in base_link over time (FK of the recorded joint angles)."""
    js = rec.stream(registry.JOINT_STATES)
    if js is None:
        return None
    plt = _plt()
    t = js.times - rec.t0
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for leg, style in zip(registry.LEGS, ('-', '--')):
        q = js.array('position', _leg_names(model, leg))
        ok = np.all(np.isfinite(q), axis=1)
        p = np.full((len(t), 3), np.nan)
        p[ok] = point_from_dh_base(foot_position(leg, q[ok]), registry.FRAME_BASE_LINK)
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
    walks = [w for w in rec.motion_windows() if w[0] == registry.MOTION_WALK]
    if tq is None or not walks:
        return None
    plan = gait_plan(walks[0][3])
    segments = pose_transitions(plan) if plan is not None else []
    if not segments:
        return None
    start = plan['t'] - rec.t0
    plt = _plt()
    t = tq.times - rec.t0 - start
    names = _leg_names(model, registry.LEG_LEFT)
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


def _balance_plans_by_motion(rec):
    """
    ``{motion: balance plan}``: the balance of each motion window's plan.

    A balance plan belongs to the window it arrived in (it follows its /hubo/trajectory plan by
    the balance node's computing time); of a looping motion the later ones (its gait alone).
    """
    out = {}
    for name, start, end, _ in rec.motion_windows():
        mine = [p for p in sorted(rec.balance_plans, key=lambda p: p['recv'])
                if start - EVENT_SLACK_S <= p['recv'] - rec.t0 < end]
        if mine:
            out[name] = mine[1] if len(mine) > 1 else mine[0]
    return out


def fig_balance(rec, model, out):
    """Draw the ZMP path over the footprints of each walk, and the ZMP margin over plan time."""
    plans = _balance_plans_by_motion(rec)
    walks = [dict(plan, label=f'"{name}" (one pass)') for name, plan in plans.items()
             if name.startswith(registry.MOTION_WALK) and len(plan['times'])]
    if not walks:
        return None
    return plot_zmp_path(out / 'zmp_footprints.png', walks,
                         (model.sole.length, model.sole.width),
                         'Zero moment point of the walk over its footprints (/hubo/balance_plan; '
                         'pelvis upright, support foot at rest)')


def fig_loaded_torques(rec, model, out):
    """Draw the support-loaded joint torques next to the report's hanging-leg ones, per walk."""
    loaded = rec.stream(registry.LOADED_TORQUES)
    hanging = rec.stream(registry.JOINT_TORQUES)
    if loaded is None or hanging is None:
        return []
    names = list(model.joint_names)
    t, th = loaded.times - rec.t0, hanging.times - rec.t0
    tau_loaded, tau_hanging = loaded.array('effort', names), hanging.array('effort', names)
    paths = []
    for name, start, end, _ in rec.motion_windows():
        sel = (t >= start) & (t <= end)
        if not name.startswith(registry.MOTION_WALK) or not np.any(sel):
            continue
        hang = np.stack([np.interp(t[sel], th, col) for col in tau_hanging.T], axis=1)
        paths.append(plot_loaded_torques(
            out / f'loaded_torques_{name}.png', t[sel] - start, names, tau_loaded[sel], hang,
            f'Joint torques of "{name}" with the body on the support legs '
            "(/hubo/loaded_torques) and of the report's hanging legs"))
    return paths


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


def _hip_traces(stream, js, t0):
    """``{axis: HipTrace}`` of a vibration stream (None: None), times relative to ``t0``."""
    if stream is None:
        return None
    traces = {}
    for axis in HIP_AXES:
        t, value, ref = _axis_series(stream, js, axis)
        traces[axis] = HipTrace(t - t0, value, ref)
    return traces


def fig_vibration(rec, out):
    """Swing-leg hip roll/pitch with PD, without PD, and the commanded angle (Fig. 17)."""
    closed = rec.stream(registry.VIBRATION_STATE)
    opened = rec.stream(registry.VIBRATION_OPEN_LOOP)
    if closed is None and opened is None:
        return None
    js = rec.stream(registry.JOINT_STATES)
    return plot_hip_traces(
        out / 'vibration.png',
        with_pd=_hip_traces(closed, js, rec.t0), without_pd=_hip_traces(opened, js, rec.t0),
        command_label='commanded (/joint_states)')


def fig_workspace(out):
    """Plot the sampled foot workspace of both legs in dh_base (Fig. 3)."""
    return plot_workspace(out / 'workspace.png', n=WORKSPACE_SAMPLES, rng=WORKSPACE_SEED)


def fig_ik_demo(model, out, start_q=None):
    """Joint path and foot path of the report's open-loop IK (Fig. 5) from ``start_q`` [rad]."""
    demo = ik_demo(model, start_q)
    res = demo.result
    plt = _plt()
    fig = plt.figure(figsize=(13, 5.5))
    ax1 = fig.add_subplot(1, 2, 1)
    for j, n in enumerate(_leg_names(model, demo.leg)):
        ax1.plot(res.time, np.degrees(res.path[:, j]), label=n)
    ax1.set_xlabel('path time t [s] (P(t) moves on a straight line in T = '
                   f'{res.time[-1]:g} s)')
    ax1.set_ylabel('joint angle [deg]')
    ax1.set_title(f'Right-leg joint angles, open-loop pinv(J) IK, {res.iterations} steps')
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7)
    ax2 = fig.add_subplot(1, 2, 2, projection='3d')
    p = demo.foot_path
    line = np.array([demo.start, demo.target])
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
    start = ', '.join(f'{x:.3f}' for x in demo.start)
    q0 = ', '.join(f'{x:.4g}' for x in np.degrees(demo.start_q))
    fig.suptitle(f'IK demonstration: ({start}) -> {demo.target} m (report Fig. 5), '
                 f'from q = ({q0}) deg')
    return _save(fig, out / 'ik_demo.png')
