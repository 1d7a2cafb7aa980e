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
  (-0.5, -0.6, -0.5) in dh_base (Fig. 5), computed directly, from the start configuration
  ``--ik-start-deg`` (default (0, 0, 0, 30, -30, 0) deg: its foot is that point to 2 decimals).

``index.md`` and ``index.html`` list the figures with one line each (and the bag's topics).
Times on the axes are seconds since the first recorded ``/joint_states`` sample (header stamps).
"""

import argparse
from pathlib import Path
import sys

from hubo_description.model import load_model
from hubo_kinematics.demo import IK_DEMO_LEG
import numpy as np

from . import figures
from .bag import recover_bag
from .index import write_index
from .recording import Recording


def write_report(bag, out, direct=True, ik_start_q=None):
    """
    Read ``bag``, write every figure and the index into ``out``; return the index path.

    ``ik_start_q``: the IK demonstration's start configuration (6,) [rad] (None: its default,
    ``hubo_kinematics.demo.IK_START_Q_DEG``).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    model = load_model()
    rec = Recording(bag)
    made_files, notes = [], []
    steps = [('joint angles', lambda: figures.fig_joint_angles(rec, model, out)),
             ('foot positions', lambda: figures.fig_foot_positions(rec, model, out)),
             ('torques', lambda: figures.fig_torques_per_motion(rec, model, out)),
             ('walk poses', lambda: figures.fig_walk_poses(rec, model, out)),
             ('vibration', lambda: figures.fig_vibration(rec, out)),
             ('balance', lambda: figures.fig_balance(rec, model, out)),
             ('loaded torques', lambda: figures.fig_loaded_torques(rec, model, out))]
    if direct:
        steps += [('workspace', lambda: figures.fig_workspace(out)),
                  ('IK demonstration', lambda: figures.fig_ik_demo(model, out, ik_start_q))]
    for what, make in steps:
        try:
            made = make()
        except Exception as err:  # noqa: B902 - one failing figure must not lose the others
            notes.append(f'{what}: not drawn ({type(err).__name__}: {err})')
            continue
        if made is None or made == []:
            notes.append(f'{what}: no data in the bag')
        else:
            made_files += made if isinstance(made, list) else [made]
    return write_index(out, made_files, rec, notes)


def main(argv=None):
    """Console script ``hubo-report``."""
    p = argparse.ArgumentParser(prog='hubo-report', description=__doc__.strip(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('bag', type=Path, help='rosbag2 directory (with metadata.yaml)')
    p.add_argument('-o', '--out', type=Path, default=None,
                   help='output directory (default BAG/report)')
    p.add_argument('--no-direct', action='store_true',
                   help='skip the figures computed directly (workspace, IK demonstration)')
    p.add_argument('--ik-start-deg', type=float, nargs=6, metavar='Q', default=None,
                   help='start configuration of the IK demonstration [deg], right hip yaw to '
                        'ankle roll (default 0 0 0 30 -30 0: its foot is the start point of '
                        'the report to its 2 decimals)')
    p.add_argument('--recover', action='store_true',
                   help='BAG was never closed (recorder killed): rebuild its flushed part as '
                        'BAG_recovered first')
    args = p.parse_args(argv)
    if args.recover:
        fixed = args.bag.with_name(args.bag.name + '_recovered')
        counts = recover_bag(args.bag, fixed)
        print(f'hubo-report: recovered {sum(counts.values())} messages into {fixed}')
        args.bag = fixed
    if not (args.bag / 'metadata.yaml').is_file():
        hint = ' (try --recover)' if list(args.bag.glob('*.mcap')) else ''
        print(f'hubo-report: {args.bag} is not a rosbag2 bag (no metadata.yaml){hint}',
              file=sys.stderr)
        return 2
    ik_start_q = None
    if args.ik_start_deg is not None:
        ik_start_q = np.radians(args.ik_start_deg)
        leg = load_model().leg(IK_DEMO_LEG)
        bad = [f'{name} {deg:g} deg not in [{np.degrees(lo):.1f}, {np.degrees(hi):.1f}]'
               for name, deg, q, lo, hi in zip(leg.joint_names, args.ik_start_deg,
                                               ik_start_q, leg.lower, leg.upper)
               if not (np.isfinite(q) and lo <= q <= hi)]
        if bad:
            print('hubo-report: --ik-start-deg outside the joint limits: ' + '; '.join(bad),
                  file=sys.stderr)
            return 2
    index = write_report(args.bag, args.out or args.bag / 'report', not args.no_direct,
                         ik_start_q)
    print(f'hubo-report: wrote {index} and {index.with_suffix(".html").name}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
