"""``hubo disturb [--axis A] [--kind K] MAGNITUDE``: the ``hubo`` CLI subcommand."""

from hubo_common.services import call_service
from hubo_description import registry
from hubo_kinematics.cli import EXIT_FAILED, EXIT_OK

SERVICE = registry.INJECT_DISTURBANCE


def _disturb(args):
    from hubo_interfaces.srv import InjectDisturbance
    request = InjectDisturbance.Request(axis=args.axis, kind=args.kind,
                                        magnitude=args.magnitude)
    resp = call_service(InjectDisturbance, SERVICE, request, args.wait)
    print(f'success: {str(resp.success).lower()}')
    print(f'message: "{resp.message}"')
    return EXIT_OK if resp.success else EXIT_FAILED


def register(subparsers):
    """Add ``hubo disturb MAGNITUDE [--axis roll|pitch] [--kind angle|impulse]``."""
    p = subparsers.add_parser('disturb', help=f'disturb the vibration plant via {SERVICE}')
    p.add_argument('magnitude', type=float, help='[rad] for angle, [rad/s] for impulse')
    p.add_argument('--axis', default='', help='roll, pitch or "" (both, default)')
    p.add_argument('--kind', default='angle', help='angle (default) or impulse')
    p.add_argument('--wait', type=float, default=10.0, metavar='S',
                   help='seconds to wait for the service (default 10)')
    p.set_defaults(func=_disturb)
