"""
Console script ``gait_plot``: draw the six walk poses as stick figures to a PNG.

Top row: sagittal view (base_link x forward, z up); bottom row: frontal view (y left, z up),
both from the forward kinematics link frames of hubo_kinematics. The support leg is drawn solid,
the swing leg dashed; the grey line is the ground (the support sole's height).

Usage: ``gait_plot [-o gait_poses.png] [--step-length M] [--step-height M] [--crouch M]``
(defaults from config/gait.yaml).
"""

import argparse
import sys

from hubo_description import registry
from hubo_description.frames import point_from_dh_base
from hubo_description.model import load_model
from hubo_kinematics.kinematics import link_frames
import numpy as np

from .exceptions import PlanError
from .gait import gait_poses
from .settings import default_settings

STICK_FRAMES = (0, 1, 4, 5, 7)  # origin, hip, knee, ankle, foot tip
COLORS = {registry.LEG_LEFT: 'tab:blue', registry.LEG_RIGHT: 'tab:red'}


def leg_points(model, leg_name, q_leg):
    """Stick-figure points (5, 3) [m] in base_link: hip centre, hip, knee, ankle, foot tip."""
    frames = link_frames(model.leg(leg_name), q_leg, model)
    return point_from_dh_base(frames[list(STICK_FRAMES), :3, 3], registry.FRAME_BASE_LINK,
                              model)


def plot_gait(out_path, step_length, step_height, crouch, model=None):
    """Write the figure of the six gait poses to ``out_path`` (PNG); returns the poses."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    model = model or load_model()
    poses = gait_poses(model, step_length, step_height, crouch)
    fig, axes = plt.subplots(2, len(poses), figsize=(3.0 * len(poses), 7.5), sharey=True)
    for k, pose in enumerate(poses):
        ground = pose.feet[pose.support][2]
        for row, (axis, label) in enumerate(((0, 'x forward [m]'), (1, 'y left [m]'))):
            ax = axes[row, k]
            ax.axhline(ground, color='0.6', linewidth=2)
            for name, cols in zip(registry.LEGS, (slice(0, 6), slice(6, 12))):
                pts = leg_points(model, name, pose.q[cols])
                style = '-' if name == pose.support else '--'
                ax.plot(pts[:, axis], pts[:, 2], style, marker='o', color=COLORS[name],
                        linewidth=2.5, markersize=4)
            ax.set_aspect('equal')
            ax.set_xlim(-0.55, 0.55)
            ax.set_ylim(-1.35, 0.1)
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f'pose {k + 1}\n{pose.name}', fontsize=9)
        axes[0, 0].set_ylabel('sagittal view: z up [m]')
        axes[1, 0].set_ylabel('frontal view (from the front): z up [m]')
    fig.suptitle(f'HUBO FX-1 walk, the six poses (step length {step_length} m, step height '
                 f'{step_height} m, crouch {crouch} m), base_link, fixed hip\n'
                 'blue = left leg, red = right leg; solid = support, dashed = swing; '
                 'grey = ground (support sole)')
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    return poses


def main(argv=None):
    """Entry point of the ``gait_plot`` console script."""
    defaults = default_settings()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('-o', '--output', default='gait_poses.png', help='PNG file to write')
    parser.add_argument('--step-length', type=float, default=defaults['walk.step_length'])
    parser.add_argument('--step-height', type=float, default=defaults['walk.step_height'])
    parser.add_argument('--crouch', type=float, default=defaults['walk.crouch'])
    args = parser.parse_args(argv)
    try:
        poses = plot_gait(args.output, args.step_length, args.step_height, args.crouch)
    except PlanError as exc:
        print(f'gait_plot: {exc}', file=sys.stderr)
        return 1
    names = load_model().joint_names
    print(f'wrote {args.output}; joint angles [deg]:')
    print('pose  ' + ' '.join(f'{n:>13}' for n in names))
    for k, pose in enumerate(poses):
        print(f'{k + 1:>4}  ' + ' '.join(f'{v:13.1f}' for v in np.degrees(pose.q)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
