"""
Node ``hubo_recorder``: records the suite's topics into a rosbag2 bag (MCAP, version 9).

Subscriptions are raw (``raw=True``): the CDR bytes from DDS go into the bag unchanged, without
a deserialise/serialise round trip. Messages are written as they arrive; a timer flushes the bag
to disk every ``flush_period`` seconds. On SIGINT/SIGTERM the bag is closed (MCAP summary and
``metadata.yaml``) with every received message in it, and the counts per topic are printed.

``/hubo/recorder/status`` (std_msgs/String, JSON ``{"bag": path, "counts": {topic: n}}``) says
every second, and at each topic's first message, what has been recorded (hubo-bringup waits for
it before playing).

Transient-local topics (the plans) are subscribed transient-local, so a plan published before
the recorder started is recorded too. ``offered_qos_profiles`` in the bag are the publishers'
QoS as discovered (falling back to the suite's known QoS), so ``ros2 bag play`` replays the plans
latched.

Parameters: ``bag_path`` (string, required; when it exists, e.g. after a crash and restart,
the first free ``<bag_path>_N`` is used), ``topics`` (string array; suite topics by default,
others typed from the ROS graph), ``flush_period`` [s].
"""

import importlib
import json
import os
import signal
import sys
import time

from hubo_common.ros import Spinner, stream_executor
from hubo_description import registry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from .bag import BagWriter, make_typestore, qos
from .suite import RECORDER, TOPICS, TOPICS_BY_NAME

STREAM_DEPTH = 1000
DISCOVERY_PERIOD_S = 0.5
STATUS_PERIOD_S = 1.0


def ros_type(msgtype):
    """Import the rclpy message class of a ``pkg/msg/Name`` type name."""
    pkg, _, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.msg'), name)


def to_bag_qos(profile):
    """Convert an rclpy QoSProfile to rosbags QoS (for the bag's offered_qos_profiles)."""
    return qos(reliable=profile.reliability != ReliabilityPolicy.BEST_EFFORT,
               transient_local=profile.durability == DurabilityPolicy.TRANSIENT_LOCAL,
               depth=max(1, int(profile.depth)),
               keep_all=profile.history == HistoryPolicy.KEEP_ALL)


def free_bag_path(path):
    """
    Return ``path``, or ``path_1``, ``path_2``, ... (the first that does not exist yet).

    >>> free_bag_path('/nonexistent/hubo_bag')
    '/nonexistent/hubo_bag'
    """
    candidate, n = str(path), 0
    while os.path.exists(candidate):
        n += 1
        candidate = f'{path}_{n}'
    return candidate


class Recorder(Node):
    """Subscribe to the topics raw and append every message to the bag."""

    def __init__(self, **kwargs):
        super().__init__(RECORDER.name, **kwargs)
        self.declare_parameter('bag_path', '', ParameterDescriptor(
            description='Directory of the bag to write (if it exists: the first free '
                        '<bag_path>_N).', read_only=True))
        self.declare_parameter('topics', [t.name for t in TOPICS], ParameterDescriptor(
            description='Topics to record (suite topics are typed in advance, others from the '
                        'ROS graph).', read_only=True))
        self.declare_parameter('flush_period', 0.5, ParameterDescriptor(
            description='Seconds between flushes of the bag to disk [s].',
            floating_point_range=[FloatingPointRange(from_value=0.05, to_value=10.0)]))
        self.add_on_set_parameters_callback(self._on_params)
        path = self.get_parameter('bag_path').value
        if not path:
            raise ValueError('parameter bag_path is required')
        path = free_bag_path(path)
        if path != self.get_parameter('bag_path').value:
            # A restart after a crash: the first part stays readable with hubo-report --recover.
            self.get_logger().warning(f'bag_path exists (restarted?): recording to {path}')
        self.bag = BagWriter(path, make_typestore()).create()
        self.topics = list(self.get_parameter('topics').value)
        self._subs = {}
        self._pending = [t for t in self.topics if not self._subscribe_known(t)]
        self._flush_timer = self.create_timer(self.get_parameter('flush_period').value,
                                              self.bag.flush)
        self._graph_timer = self.create_timer(DISCOVERY_PERIOD_S, self._discover)
        self._status_pub = self.create_publisher(String, registry.RECORDER_STATUS, 10)
        self._status_timer = self.create_timer(STATUS_PERIOD_S, self._publish_status)
        self.get_logger().info(f'recording {len(self.topics)} topics to {path}')

    def _on_params(self, params):
        for p in params:
            if p.name == 'flush_period':
                self._flush_timer.timer_period_ns = int(p.value * 1e9)
        return SetParametersResult(successful=True)

    def _subscribe_known(self, topic):
        info = TOPICS_BY_NAME.get(topic)
        if info is None:
            return False
        self._subscribe(topic, info.msgtype, info.latched)
        return True

    def _subscribe(self, topic, msgtype, latched):
        durability = DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE
        profile = QoSProfile(depth=10 if latched else STREAM_DEPTH, durability=durability,
                             reliability=ReliabilityPolicy.RELIABLE)
        self._subs[topic] = self.create_subscription(
            ros_type(msgtype), topic, lambda data: self._on_message(topic, msgtype, data),
            profile, raw=True)

    def _discover(self):
        if not self._pending:
            self._graph_timer.cancel()
            return
        types = dict(self.get_topic_names_and_types())
        for topic in list(self._pending):
            if topic in types and types[topic]:
                pubs = self.get_publishers_info_by_topic(topic)
                latched = any(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                              for p in pubs)
                try:
                    self._subscribe(topic, types[topic][0], latched)
                except (ImportError, AttributeError) as err:
                    self.get_logger().warning(f'cannot record {topic}: {err}')
                self._pending.remove(topic)

    def _offered_qos(self, topic):
        pubs = self.get_publishers_info_by_topic(topic)
        if pubs:
            return [to_bag_qos(p.qos_profile) for p in pubs]
        info = TOPICS_BY_NAME.get(topic)
        latched = bool(info and info.latched)
        return [qos(transient_local=latched, depth=1 if latched else STREAM_DEPTH)]

    def _on_message(self, topic, msgtype, data):
        stamp = self.get_clock().now().nanoseconds
        first = not self.bag.has_topic(topic)
        offered = self._offered_qos(topic) if first else ()
        self.bag.write(topic, msgtype, data, stamp, offered)
        if first:
            self._publish_status()

    def _publish_status(self):
        self._status_pub.publish(String(data=json.dumps(
            {'bag': str(self.bag.path), 'counts': self.bag.counts})))

    def close(self):
        """Close the bag and return the message counts per topic."""
        return self.bag.close()


def format_counts(path, counts):
    """Readable summary of the counts per topic."""
    lines = [f'bag {path}: {sum(counts.values())} messages']
    width = max([len(t) for t in counts] + [5])
    lines += [f'  {topic:<{width}}  {n:>7}' for topic, n in sorted(counts.items())]
    return '\n'.join(lines)


def spin_and_drain(node, stop, executor=None, drain_s=0.3, drain_max_s=3.0):
    """
    Spin ``node`` until ``stop()`` is true, then take what is still queued in DDS.

    The executor is a stream node's (``stream_executor``: the EventsExecutor, spun in slices
    that run many callbacks each; about 2,200 messages/s come in while the suite streams at
    1 kHz). The drain spins until no callback ran for ``drain_s`` [s] (at most
    ``drain_max_s`` [s]).
    """
    executor = executor or stream_executor()
    executor.add_node(node)
    spinner = Spinner(node, executor)
    try:
        while not stop() and rclpy.ok():
            spinner.spin(0.1)
        t_end = time.monotonic() + drain_max_s
        idle_since = time.monotonic()
        before = sum(node.bag.counts.values())
        while rclpy.ok() and time.monotonic() < t_end and time.monotonic() - idle_since < drain_s:
            spinner.spin(0.02)
            now_count = sum(node.bag.counts.values())
            if now_count != before:
                before, idle_since = now_count, time.monotonic()
    finally:
        spinner.close()
        executor.remove_node(node)


def main(args=None):
    """Console script ``recorder_node``: record until SIGINT/SIGTERM, then close the bag."""
    stop = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda s, f: stop.append(s))
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = Recorder()
    except Exception as err:  # noqa: B902 - report any start-up error and exit non-zero
        print(f'hubo_recorder: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        spin_and_drain(node, lambda: bool(stop))
    finally:
        counts = node.close()
        print(format_counts(node.bag.path, counts), flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
