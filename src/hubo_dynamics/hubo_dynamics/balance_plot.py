"""
Figures of the whole-body balance (issue 15): the ZMP path over the footprints, loaded torques.

Arrays in, PNG out (matplotlib, Agg backend); used by hubo_bringup's report (from a bag's
``/hubo/balance_plan``) and by the benches. World frame: floor z = 0, as
:func:`hubo_dynamics.balance.world_path` gives it; x forward, y left [m].
"""

import numpy as np

FIGURE_DPI = 110


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def footprints(times, soles_world, contact):
    """
    Return the contact intervals ``[(leg index, t_start, t_end, sole_xy (2,))]`` of a plan.

    ``times`` (N,) [s]; ``soles_world`` (N, 2, 3) [m]; ``contact`` (N, 2) bool. A footprint is
    where the sole touched down (first sample of the run).

    >>> c = np.array([[1, 0], [1, 1], [0, 1]], dtype=bool)
    >>> s = np.zeros((3, 2, 3)); s[:, 1, 0] = [0.0, 0.3, 0.3]
    >>> [(leg, t0, t1, xy.tolist()) for leg, t0, t1, xy in footprints([0., 1, 2], s, c)]
    [(0, 0.0, 1.0, [0.0, 0.0]), (1, 1.0, 2.0, [0.3, 0.0])]
    """
    times = np.asarray(times, dtype=float)
    out = []
    for leg in range(2):
        on = np.asarray(contact)[:, leg].astype(int)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on, [0]])))
        for start, stop in zip(edges[::2], edges[1::2]):
            out.append((leg, float(times[start]), float(times[stop - 1]),
                        np.asarray(soles_world)[start, leg, :2].copy()))
    return sorted(out, key=lambda f: f[1])


def plot_zmp_path(path, plans, sole_size, title):
    """
    Draw, per plan, the ZMP and COM paths over its footprints, and the ZMP margin over time.

    ``plans``: list of dicts with ``label``, ``times`` (N,) [s], ``zmp`` (N, 3), ``com`` (N, 3),
    ``soles`` (N, 2, 3) in the world [m], ``contact`` (N, 2) bool, ``margin`` (N,) [m];
    ``sole_size``: (length along x, width along y) [m]. Returns ``path``.
    """
    plt = _plt()
    from matplotlib.patches import Rectangle
    length, width = sole_size
    fig, axes = plt.subplots(len(plans) + 1, 1, figsize=(12, 3.2 * len(plans) + 3.2),
                             squeeze=False)
    axes = axes[:, 0]
    for ax, plan in zip(axes, plans):
        for leg, t0, t1, xy in footprints(plan['times'], plan['soles'], plan['contact']):
            ax.add_patch(Rectangle((xy[0] - length / 2, xy[1] - width / 2), length, width,
                                   facecolor=('tab:blue', 'tab:red')[leg], alpha=0.12,
                                   edgecolor=('tab:blue', 'tab:red')[leg]))
        ax.plot(plan['com'][:, 0], plan['com'][:, 1], color='0.4', lw=1.0, ls='--',
                label='COM (ground projection)')
        ax.plot(plan['zmp'][:, 0], plan['zmp'][:, 1], color='k', lw=1.2, label='ZMP')
        worst = int(np.nanargmin(plan['margin']))
        ax.plot(*plan['zmp'][worst, :2], 'o', color='tab:orange',
                label=f'smallest margin {plan["margin"][worst] * 1e3:.0f} mm '
                      f'(t = {plan["times"][worst]:.2f} s)')
        ax.set_aspect('equal')
        ax.autoscale_view()
        ax.set_xlabel('x (forward) [m]')
        ax.set_ylabel('y (left) [m]')
        ax.set_title(f'{plan["label"]}: footprints (left blue, right red, '
                     f'{width * 1e3:.0f} x {length * 1e3:.0f} mm soles)', fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc='upper left')
    margin_ax = axes[-1]
    for plan in plans:
        margin_ax.plot(plan['times'], plan['margin'] * 1e3, label=plan['label'])
    margin_ax.axhline(0.0, color='k', lw=0.8)
    margin_ax.set_xlabel('plan time [s]')
    margin_ax.set_ylabel('ZMP margin [mm] (> 0 inside)')
    margin_ax.set_title("Distance of the ZMP to the support polygon's edge", fontsize=9)
    margin_ax.grid(alpha=0.3)
    margin_ax.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)
    return path


def plot_loaded_torques(path, times, joint_names, loaded, hanging, title):
    """
    Draw the support-loaded torques next to the report's hanging-leg ones, per leg.

    ``times`` (N,) [s]; ``joint_names`` (12,); ``loaded``, ``hanging`` (N, 12) [N m] in that
    order (left leg first). Solid: loaded (tau = rnea - J^T f); dashed: hanging. Returns ``path``.
    """
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(13, 5), sharey=True)
    for ax, cols, leg in zip(axes, (slice(0, 6), slice(6, 12)), ('left', 'right')):
        for j, name in enumerate(joint_names[cols]):
            k = cols.start + j
            line, = ax.plot(times, loaded[:, k], label=name)
            ax.plot(times, hanging[:, k], ls='--', lw=0.8, color=line.get_color())
        ax.set_title(f'{leg} leg (solid: support-loaded, dashed: report model)', fontsize=9)
        ax.set_xlabel('time [s]')
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel('joint torque [N m]')
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)
    return path
