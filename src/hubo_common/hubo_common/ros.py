"""
ROS 2 plumbing shared by every node of the suite: QoS profiles, message helpers, main loop.

This is shell code (it imports rclpy); the math lives in the pure-numpy cores.
"""

import os
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from . import shutdown
from .cdr import skip_doubles, skip_string, uint_at
from .timing import duration_parts

# Streams (/joint_states, torques, vibration): reliable with a deep queue, so that the 12-22 ms
# scheduler stalls of a small VM become latency instead of losses.
STREAM_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                        history=HistoryPolicy.KEEP_LAST)
# One-shot plans (/hubo/trajectory, /hubo/trajectory_torques): late subscribers get the last one.
PLAN_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      history=HistoryPolicy.KEEP_LAST,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The robot description (/robot_description, the URDF): latched as robot_state_publisher does.
DESCRIPTION_QOS = PLAN_QOS

# Services and their clients: rclpy's default queue of 10 requests (and 10 replies per client)
# drops calls silently when more are waiting, which 8 concurrent clients of the kinematics node
# did (bench/load_services: 21 of 4,000 lost at depth 10, 0 of 6,000 at depth 1000).
SERVICE_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST)

# [s] Longest slice of the spin loop; a stop request ends one at once (hubo_common.shutdown).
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
    sec, nanosec = duration_parts(t)
    return duration_type(sec=sec, nanosec=nanosec)


def joint_trajectory_bytes(msg):
    """
    Serialize a trajectory_msgs/JointTrajectory exactly (CDR): what ``publish(msg)`` would send.

    rclpy's ``serialize_message`` returns rmw_fastrtps's *estimated* size here: 16 bytes of
    garbage per point more than the message, which readers that check the size (rosbags) refuse.
    The message's own size is found by walking its CDR (XCDR1: doubles aligned to 8 bytes).

    >>> from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    >>> msg = JointTrajectory(joint_names=['a'], points=[JointTrajectoryPoint(positions=[1.0])])
    >>> len(joint_trajectory_bytes(msg))   # 4 + 8 + 8 + 12 + 4 + (4 + 4 + 8 + 12 + 8)
    72
    """
    from rclpy.serialization import serialize_message
    raw = serialize_message(msg)
    names, pos = uint_at(raw, skip_string(raw, 8))       # after stamp, frame_id
    for _ in range(names):
        pos = skip_string(raw, pos)
    points, pos = uint_at(raw, pos)
    for _ in range(points):
        for _ in range(4):                               # positions ... effort
            pos = skip_doubles(raw, pos)
        pos += -pos % 4
        pos += 8                                         # time_from_start
    return raw[:4 + pos]


class Spinner:
    """
    Spin one executor in slices that a stop request ends at once (from the signal thread).

    The EventsExecutor (rclpy.experimental) spins until a stop future completes (a slice ends
    only at its timeout or that future: no return to Python per callback); rclpy's own executors
    spin one callback at a time and are woken by a guard condition of the node (the
    EventsExecutor does not support guard conditions, rclpy's executors do not end a
    ``spin_once`` on ``wake()``).
    """

    def __init__(self, node, executor):
        self.node, self.executor = node, executor
        self.events = not isinstance(executor, rclpy.executors.Executor)
        self.stop = Future() if self.events else None
        self.guard = None if self.events else node.create_guard_condition(lambda: None)

    def spin(self, timeout):
        """Process callbacks for at most ``timeout`` [s] (less when woken)."""
        if self.events:
            self.executor.spin_until_future_complete(self.stop, timeout_sec=timeout)
        else:
            self.executor.spin_once(timeout_sec=timeout)

    def wake(self):
        """End the current slice (thread safe)."""
        if self.events:
            if not self.stop.done():
                self.stop.set_result(True)
        else:
            self.guard.trigger()

    def close(self):
        """Release the guard condition (before the node is destroyed)."""
        if self.guard is not None:
            self.node.destroy_guard_condition(self.guard)
            self.guard = None


# [s] A stopping node waits at most this long, in all, for its readers to acknowledge what it
# published (a reader that died without unmatching would otherwise hold the stop up).
DELIVERY_TIMEOUT_S = 0.5


def deliver_last_samples(node, timeout=DELIVERY_TIMEOUT_S):
    """
    Wait until every reliable reader has acknowledged what ``node``'s publishers sent.

    A reliable writer repairs lost samples only while it exists: destroyed right after its last
    publish, it can leave a sample with one reader and not another (a CI run found the last 3
    /joint_states samples of a stopping suite in a separate subscriber but not in the bag).
    Returns whether all were acknowledged within ``timeout`` [s].
    """
    from rclpy.duration import Duration
    deadline = time.monotonic() + timeout
    acked = True
    for publisher in list(node.publishers):
        left = max(0.0, deadline - time.monotonic())
        try:
            acked = publisher.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))) and acked
        except Exception:  # noqa: B902 - best effort publishers, a context already shut down
            pass
    return acked


def spin_until_shutdown(node, executor=None):
    """
    Spin ``node`` until a stop is requested, then destroy it and shut rclpy down, in that order.

    A stop is requested by SIGINT/SIGTERM once :func:`hubo_common.shutdown.install` has set
    the handlers (:func:`run_node` does), or by :func:`hubo_common.shutdown.request`; the
    loop also ends when the context is shut down elsewhere. The loop checks between callbacks,
    so every callback runs on a valid context (no "publisher's context is invalid" at a stop);
    the executor is woken at once by the stop request (:class:`Spinner`). Slices have a finite
    timeout: a bare ``rclpy.spin`` was seen to hang in ``wait_set.wait`` on SIGTERM, and the
    EventsExecutor of this rclpy busy-loops without one.
    """
    context = node.context
    if executor is None:
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = Spinner(node, executor)
    shutdown.add_wake_hook(spinner.wake)
    try:
        while not shutdown.requested() and context.ok():
            try:
                spinner.spin(SPIN_PERIOD_S)
            except ExternalShutdownException:
                break
            except Exception:
                # With the context shut down by someone else (rclpy.shutdown from another
                # thread) a callback's publish fails: that is a shutdown, not a crash.
                if context.ok():
                    raise
                break
    except KeyboardInterrupt:   # spun without run_node's handlers: Ctrl-C stops it too
        pass
    finally:
        shutdown.remove_wake_hook(spinner.wake)
        spinner.close()
        executor.remove_node(node)
        executor.shutdown()       # the EventsExecutor drops its callbacks while they are valid
        deliver_last_samples(node)
        node.destroy_node()
        if context is rclpy.get_default_context():
            rclpy.try_shutdown()        # which also lets a later rclpy.init start afresh
        else:
            rclpy.try_shutdown(context=context)


def ros_arguments(args):
    """
    Return the ``--ros-args ...`` part of a command line (empty when there is none).

    >>> ros_arguments(['prog', 'x', '--ros-args', '-r', '__node:=a'])
    ['--ros-args', '-r', '__node:=a']
    """
    args = list(args)
    return args[args.index('--ros-args'):] if '--ros-args' in args else []


def run_node(node_factory, args=None, executor_factory=None, placeholder=None):
    """
    Console-script body: init rclpy, build the node, spin until a stop request, clean up.

    SIGINT and SIGTERM request the stop (:mod:`hubo_common.shutdown`; rclpy's own handlers,
    which shut the context down under running callbacks, are not installed). ``args`` None
    means ``sys.argv`` as for ``rclpy.init``.

    ``placeholder``: the hook for a warm standby process (a process started ahead of need that
    becomes a node). It is a node that already holds this process's DDS participant, made
    after the caller installed the stop handlers (:func:`hubo_common.shutdown.install`) and
    initialised rclpy with ``SignalHandlerOptions.NO``, as this function does. ``rclpy.init`` is
    then skipped, ``node_factory`` gets the command line's ROS arguments as its keyword
    ``cli_args`` (of ``rclpy.node.Node``) and the placeholder is destroyed once the node exists:
    the participant lives on with it, so the running suite matches the node's endpoints within
    milliseconds instead of after a new participant's discovery, and a signal that came during
    the hand-over is not lost.
    """
    if placeholder is None:
        # Off the main thread no handler can be set: rclpy's then, as before.
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO
                   if shutdown.install() else None)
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
        stopped = not rclpy.ok()  # the context was shut down during start-up
        rclpy.try_shutdown()
        if stopped:
            return
        raise
    spin_until_shutdown(node, executor_factory() if executor_factory else None)
