"""
ROS 2 plumbing shared by every node of the suite: QoS profiles, message helpers, main loop.

This is shell code (it imports rclpy); the math lives in the pure-numpy cores.
"""

import signal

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


def run_node(node_factory, args=None, executor_factory=None):
    """Console-script body: init rclpy, build the node, spin until shutdown."""
    # rclpy's SIGINT handler shuts the context down and then chains to Python's, whose
    # KeyboardInterrupt would land inside whatever callback runs (logged as FATAL by the
    # executor). The context shutdown alone ends the spin loop, so Python's part is a no-op.
    signal.signal(signal.SIGINT, lambda signum, frame: None)
    rclpy.init(args=args)
    try:
        node = node_factory()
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
