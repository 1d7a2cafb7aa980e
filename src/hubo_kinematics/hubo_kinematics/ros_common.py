"""
ROS 2 plumbing shared by every node of the suite: QoS profiles, message helpers, main loop.

This is shell code (it imports rclpy); the math lives in the pure-numpy cores.
"""

import os
import signal
import sys

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Streams (/joint_states, torques, vibration): reliable with a deep queue, so that the 12-22 ms
# scheduler stalls of a small VM become latency instead of losses.
STREAM_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                        history=HistoryPolicy.KEEP_LAST)
# One-shot plans (/hubo/trajectory, /hubo/trajectory_torques): late subscribers get the last one.
PLAN_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      history=HistoryPolicy.KEEP_LAST,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)

# Services and their clients: rclpy's default queue of 10 requests (and 10 replies per client)
# drops calls silently when more are waiting, which 8 concurrent clients of the kinematics node
# did (bench/load_services: 21 of 4,000 lost at depth 10, 0 of 6,000 at depth 1000).
SERVICE_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST)

SPIN_PERIOD_S = 0.2
# Executor of the stream nodes (trajectory, dynamics, vibration): 'events' (default) or 'single'.
EXECUTOR_ENV = 'HUBO_EXECUTOR'


def stream_executor():
    """
    Return the executor of a stream node: rclpy's EventsExecutor, or SingleThreaded on request.

    The EventsExecutor has the lower jitter at 1 kHz (bench/trajectory, bench/dynamics measure
    both); ``$HUBO_EXECUTOR=single`` selects rclpy's SingleThreadedExecutor instead.
    """
    if os.environ.get(EXECUTOR_ENV, 'events') == 'single':
        return rclpy.executors.SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def seconds_to_duration(t, duration_type):
    """Fill a builtin_interfaces Duration-like ``duration_type`` from ``t`` [s] (t >= 0)."""
    sec = int(np.floor(t))
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return duration_type(sec=sec, nanosec=nanosec)


def duration_to_seconds(duration):
    """Seconds [s] of a builtin_interfaces Duration or Time."""
    return duration.sec + duration.nanosec * 1e-9


def all_finite(values):
    """Return True when every value of the sequence is a finite float."""
    return bool(np.all(np.isfinite(np.asarray(values, dtype=float))))


def spin_until_shutdown(node, executor=None):
    """
    Spin ``node`` until SIGINT/SIGTERM, then destroy it and shut rclpy down cleanly.

    Uses a loop of ``spin_once`` with a finite timeout: a bare ``rclpy.spin`` was seen to hang
    in ``wait_set.wait`` on SIGTERM from a non-interactive shell, and the EventsExecutor of this
    rclpy busy-loops without a timeout. rclpy's own SIGINT/SIGTERM handlers (installed by
    ``rclpy.init``) shut the context down, which ends the loop.
    """
    if executor is None:
        executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok():
            try:
                executor.spin_once(timeout_sec=SPIN_PERIOD_S)
            except Exception:
                # A signal may shut the context down while a callback runs; its publish then
                # fails. That is a shutdown, not a crash; anything else is a real error.
                if rclpy.ok():
                    raise
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.remove_node(node)
        node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()


# Filled by hubo_bringup.standby (a warm standby process about to become a node): rclpy is
# initialised already and this placeholder node holds the process's DDS participant, which the
# rest of the suite has discovered. See :func:`adopt_standby`.
_STANDBY = {}


def adopt_standby(placeholder):
    """
    Tell :func:`run_node` that it runs in a warm standby (``hubo_bringup.standby``).

    ``placeholder`` is the hidden node that created this process's DDS participant (one per
    rclpy context). :func:`run_node` then skips ``rclpy.init``, gives the node its command-line
    ROS arguments as ``cli_args`` and destroys the placeholder once the real node exists (the
    participant lives on with it), so the node's endpoints are matched by the running suite
    within milliseconds instead of after a new participant's discovery.
    """
    _STANDBY['placeholder'] = placeholder


def ros_arguments(args):
    """
    Return the ``--ros-args ...`` part of a command line (empty when there is none).

    >>> ros_arguments(['prog', 'x', '--ros-args', '-r', '__node:=a'])
    ['--ros-args', '-r', '__node:=a']
    """
    args = list(args)
    return args[args.index('--ros-args'):] if '--ros-args' in args else []


def run_node(node_factory, args=None, executor_factory=None):
    """
    Console-script body: init rclpy, build the node, spin until shutdown.

    ``node_factory`` accepts the keyword ``cli_args`` of ``rclpy.node.Node`` (used in a warm
    standby, see :func:`adopt_standby`; ``args`` None means ``sys.argv`` as for ``rclpy.init``).
    """
    placeholder = _STANDBY.pop('placeholder', None)
    if placeholder is None:
        # rclpy's SIGINT handler shuts the context down and then chains to Python's, whose
        # KeyboardInterrupt would land inside whatever callback runs (logged as FATAL by the
        # executor). The context shutdown alone ends the spin loop, so Python's part is a
        # no-op. It must be set before rclpy.init (which wraps it): setting it afterwards
        # replaces rclpy's handler, which is why a warm standby, initialised already, has
        # done it itself.
        signal.signal(signal.SIGINT, lambda signum, frame: None)
        rclpy.init(args=args)
    try:
        if placeholder is None:
            node = node_factory()
        else:
            node = node_factory(cli_args=ros_arguments(sys.argv if args is None else args))
            placeholder.destroy_node()
    except (KeyboardInterrupt, ExternalShutdownException):
        rclpy.try_shutdown()
        return
    except Exception:
        stopped = not rclpy.ok()  # a SIGTERM during start-up invalidates the context
        rclpy.try_shutdown()
        if stopped:
            return
        raise
    spin_until_shutdown(node, executor_factory() if executor_factory else None)
