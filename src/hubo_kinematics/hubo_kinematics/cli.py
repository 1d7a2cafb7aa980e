"""
The ``hubo`` command line: the suite's service calls from a shell (there is no ros2cli here).

Examples::

    hubo fk left 0 0 0 0.5 -0.5 0 [--frame dh_base]
    hubo ik right -0.1 -0.1 -1.1 [--frame dh_base] [--method paper] [--seed q1 ... q6]
    hubo workspace --out workspace.png        # report Fig. 3, no ROS needed

Results print as YAML. Exit status: 0 success, 1 the service answered success=false, 2 usage
error, 3 the service is not available (node not running, or another ROS_DOMAIN_ID).

Extending: a subcommand is a function ``register(subparsers)`` that adds a parser with
``set_defaults(func=handler)``; ``handler(args)`` returns the exit status. Add it to
:data:`COMMANDS` here, or expose it from another package under the entry-point group
``hubo.cli`` (``'name = package.module:register'`` in that package's setup.py).
:func:`call_service` does the waiting and polling for you.
"""

import argparse
from importlib import metadata
import math
import sys

from hubo_common.services import call_service, ServiceUnavailable
from hubo_description import registry

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_NO_SERVICE = 0, 1, 2, 3
ENTRY_POINT_GROUP = 'hubo.cli'


def _yaml_list(values, digits=9):
    return '[' + ', '.join(f'{v:.{digits}g}' for v in values) + ']'


def _yaml_str(text):
    return '"' + str(text).replace('\\', '\\\\').replace('"', '\\"') + '"'


def _fk(args):
    from hubo_interfaces.srv import ComputeFK
    request = ComputeFK.Request(leg=args.leg, joint_positions=args.q, frame_id=args.frame)
    resp = call_service(ComputeFK, registry.COMPUTE_FK, request, args.wait)
    pose = resp.foot_pose.pose
    print(f'success: {str(resp.success).lower()}')
    print(f'message: {_yaml_str(resp.message)}')
    if resp.success:
        print(f'frame_id: {resp.foot_pose.header.frame_id}')
        print('position: ' + _yaml_list([pose.position.x, pose.position.y, pose.position.z]))
        o = pose.orientation
        print('orientation_xyzw: ' + _yaml_list([o.x, o.y, o.z, o.w]))
        print('jacobian:  # [m/rad], rows x y z, columns joints 1..6')
        for row in range(3):
            print('  - ' + _yaml_list(resp.jacobian[6 * row:6 * row + 6]))
    return EXIT_OK if resp.success else EXIT_FAILED


def _ik(args):
    from geometry_msgs.msg import PointStamped
    from hubo_interfaces.srv import SolveIK
    target = PointStamped()
    target.header.frame_id = args.frame
    target.point.x, target.point.y, target.point.z = args.xyz
    request = SolveIK.Request(leg=args.leg, target=target, seed=args.seed or [],
                              method=args.method, timeout=args.ik_timeout)
    resp = call_service(SolveIK, registry.SOLVE_IK, request, args.wait)
    print(f'success: {str(resp.success).lower()}')
    print(f'message: {_yaml_str(resp.message)}')
    if len(resp.joint_positions):
        print('joint_names: [' + ', '.join(resp.path.joint_names) + ']')
        print('joint_positions: ' + _yaml_list(resp.joint_positions))
        print('joint_positions_deg: '
              + _yaml_list([math.degrees(v) for v in resp.joint_positions], 6))
        print(f'position_error: {resp.position_error:.3e}')
        print(f'path_points: {len(resp.path.points)}')
    return EXIT_OK if resp.success else EXIT_FAILED


def _workspace(args):
    from .workspace import plot_workspace
    legs = registry.LEGS if args.leg == 'both' else (args.leg,)
    out = plot_workspace(args.out, legs=legs, n=args.n, rng=args.rng_seed)
    print(f'wrote: {out}')
    return EXIT_OK


def _add_wait(parser):
    parser.add_argument('--wait', type=float, default=10.0, metavar='S',
                        help='seconds to wait for the service (default 10)')


def register_fk(subparsers):
    """Add ``hubo fk LEG q1..q6 [--frame F]``."""
    p = subparsers.add_parser('fk', help='forward kinematics via /hubo/compute_fk')
    p.add_argument('leg', help='left or right')
    p.add_argument('q', type=float, nargs=6, metavar='Q', help='joint angles [rad], DH order')
    p.add_argument('--frame', default='', help='"" or base_link (default), or dh_base')
    _add_wait(p)
    p.set_defaults(func=_fk)


def register_ik(subparsers):
    """Add ``hubo ik LEG x y z [--frame F] [--method paper] [--seed q1..q6]``."""
    p = subparsers.add_parser('ik', help='inverse kinematics via /hubo/solve_ik')
    p.add_argument('leg', help='left or right')
    p.add_argument('xyz', type=float, nargs=3, metavar='X', help='foot target [m]')
    p.add_argument('--frame', default='', help='"" or base_link (default), or dh_base')
    p.add_argument('--method', default='', help='"" (robust, default) or paper')
    p.add_argument('--seed', type=float, nargs=6, metavar='Q', help='start angles [rad]')
    p.add_argument('--ik-timeout', type=float, default=0.0, metavar='S',
                   help='solver time budget [s] (0 = node default)')
    _add_wait(p)
    p.set_defaults(func=_ik)


def register_workspace(subparsers):
    """Add ``hubo workspace [--out PNG] [--n N] [--leg L]`` (report Fig. 3, local, no ROS)."""
    p = subparsers.add_parser('workspace', help='plot the sampled foot workspace to a PNG')
    p.add_argument('--out', default='workspace.png', help='PNG file to write')
    p.add_argument('--n', type=int, default=20000, help='samples per leg')
    p.add_argument('--leg', default='both', choices=registry.LEGS + ('both',))
    p.add_argument('--rng-seed', type=int, default=0)
    p.set_defaults(func=_workspace)


COMMANDS = [register_fk, register_ik, register_workspace]


def _plugin_registrations():
    try:
        eps = metadata.entry_points(group=ENTRY_POINT_GROUP)
    except Exception:  # noqa: B902 - a broken environment must not break the CLI
        return []
    found = []
    for ep in eps:
        try:
            found.append(ep.load())
        except Exception as exc:  # noqa: B902
            print(f'hubo: ignoring plugin {ep.name}: {exc}', file=sys.stderr)
    return found


def build_parser():
    """Return the argparse parser with every registered subcommand."""
    parser = argparse.ArgumentParser(prog='hubo', description='HUBO FX-1 suite commands')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    subparsers.required = True
    for register in COMMANDS + _plugin_registrations():
        register(subparsers)
    return parser


def main(argv=None):
    """Console script ``hubo``."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ServiceUnavailable as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_NO_SERVICE
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
