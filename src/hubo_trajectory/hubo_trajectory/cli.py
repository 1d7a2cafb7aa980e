"""``hubo play MOTION [--loop] [--speed S]``: the ``hubo`` CLI subcommand for /hubo/play_motion."""

from hubo_common.services import call_service
from hubo_description import registry
from hubo_kinematics.cli import EXIT_FAILED, EXIT_OK


def _play(args):
    from hubo_interfaces.srv import PlayMotion
    request = PlayMotion.Request(motion=args.motion, loop=args.loop, speed=args.speed)
    resp = call_service(PlayMotion, registry.PLAY_MOTION, request, args.wait)
    print(f'success: {str(resp.success).lower()}')
    print(f'message: "{resp.message}"')
    print(f'duration: {resp.duration:.3f}')
    return EXIT_OK if resp.success else EXIT_FAILED


def register(subparsers):
    """Add ``hubo play MOTION [--loop] [--speed S]``."""
    p = subparsers.add_parser('play', help='play a motion via /hubo/play_motion')
    p.add_argument('motion', help='stand, swing, kick, walk or walk_balanced')
    p.add_argument('--loop', action='store_true', help='repeat until another motion is asked')
    p.add_argument('--speed', type=float, default=1.0, help='speed factor (1.0 = nominal)')
    p.add_argument('--wait', type=float, default=10.0, metavar='S',
                   help='seconds to wait for the service (default 10)')
    p.set_defaults(func=_play)
