"""Client helper for ``/hubo/play_motion`` (for the ``hubo play`` CLI subcommand and tests)."""

from hubo_common import services
from hubo_common.ros import SERVICE_QOS
from hubo_description import registry
from hubo_interfaces.srv import PlayMotion
import rclpy

SERVICE = registry.PLAY_MOTION


def play_motion(node, motion, loop=False, speed=1.0, timeout=10.0, executor=None):
    """
    Call ``/hubo/play_motion`` from ``node``; return the PlayMotion response.

    Waits at most ``timeout`` [s] for the service and the answer, spinning ``executor`` (or a
    private SingleThreadedExecutor holding ``node`` for the call) in short ``spin_once`` steps.
    Raises TimeoutError (``hubo_common.services.ServiceUnavailable``) when the service is not
    there or does not answer in time. A refused
    request is not an exception: check ``response.success`` and ``response.message``.
    """
    client = node.create_client(PlayMotion, SERVICE, qos_profile=SERVICE_QOS)
    own = executor is None
    if own:
        executor = rclpy.executors.SingleThreadedExecutor()
        executor.add_node(node)
    try:
        request = PlayMotion.Request(motion=str(motion), loop=bool(loop), speed=float(speed))
        # One budget for both waits, as before: the answer gets what discovery left over.
        return services.call(client, request, executor, timeout)
    finally:
        node.destroy_client(client)
        if own:
            executor.remove_node(node)


def main(argv=None):
    """``python -m hubo_trajectory.client MOTION [--loop] [--speed S]``: play one motion."""
    import argparse
    parser = argparse.ArgumentParser(description='Play a motion of the hubo_trajectory node.')
    parser.add_argument('motion', help='stand, swing, kick, walk or walk_balanced')
    parser.add_argument('--loop', action='store_true', help='repeat until another motion')
    parser.add_argument('--speed', type=float, default=1.0, help='speed factor (1 = nominal)')
    parser.add_argument('--timeout', type=float, default=10.0, help='[s] wait for the service')
    args, ros_args = parser.parse_known_args(argv)
    rclpy.init(args=ros_args)
    node = rclpy.create_node('hubo_play_client')
    try:
        response = play_motion(node, args.motion, args.loop, args.speed, args.timeout)
        print(f'{"ok" if response.success else "refused"}: {response.message} '
              f'(duration {response.duration:.3f} s)')
        return 0 if response.success else 1
    except TimeoutError as exc:
        print(f'error: {exc}')
        return 2
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    import sys
    sys.exit(main())
