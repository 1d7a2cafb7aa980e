"""
The entry script's own ROS node, ``hubo_bringup``: is the suite up, and play the motions.

It checks that every node, service and (when recording) recorded stream is there, announces each
motion on ``/hubo/bringup/motion`` and requests it with ``/hubo/play_motion`` (resent while
unanswered), and displaces the vibration plant with ``/hubo/vibration/inject_disturbance``.
The entry script (:mod:`hubo_bringup.main`) spins it from its supervision loop.
"""

import json
import time

from hubo_common.ros import SERVICE_QOS
from hubo_description import registry
from hubo_interfaces.srv import InjectDisturbance, PlayMotion
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from .suite import NODES, RECORDER

NODE_NAME = 'hubo_bringup'
PLAY_RETRY_S = 2.0
PLAY_ATTEMPTS = 5


class Conductor:
    """The entry script's own small ROS node: readiness checks and /hubo/play_motion calls."""

    def __init__(self, keys, record, page_url=None):
        """
        Join the ROS graph to watch the nodes of ``keys`` (and the recorder if ``record``).

        ``page_url``: the dashboard's page, up once it answers (its node is in the graph
        before its web server listens).
        """
        rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(NODE_NAME)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.expected = [NODES[k].name for k in keys] + ([RECORDER.name] if record else [])
        self.services = [s for k in keys for s in NODES[k].services]
        self.play_client = self.node.create_client(
            PlayMotion, registry.PLAY_MOTION, qos_profile=SERVICE_QOS) \
            if 'trajectory' in keys else None
        self.disturb_client = self.node.create_client(
            InjectDisturbance, registry.INJECT_DISTURBANCE, qos_profile=SERVICE_QOS) \
            if 'vibration' in keys else None
        self._future = None
        self._future_t = None
        self.recorder_counts = {}
        # With the trajectory node running every node streams: the first motion waits until
        # the recorder receives each stream (its DDS discovery of each publisher is done).
        self.recorded_streams = [t for k in keys for t in NODES[k].streams] \
            if record and 'trajectory' in keys else []
        self.page_url, self.page_up = page_url, page_url is None
        self.motion_pub = self.node.create_publisher(String, registry.BRINGUP_MOTION, QoSProfile(
            depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        if record:
            self.node.create_subscription(String, registry.RECORDER_STATUS, self._on_status, 10)

    def _on_status(self, msg):
        try:
            self.recorder_counts = dict(json.loads(msg.data).get('counts', {}))
        except (ValueError, AttributeError):
            pass

    def spin(self, timeout=0.05):
        """Process callbacks for at most ``timeout`` [s]."""
        self.executor.spin_once(timeout_sec=timeout)

    def missing(self):
        """Nodes and services not yet visible (empty when everything is up)."""
        names = {n for n, _ in self.node.get_node_names_and_namespaces()}
        services = {n for n, _ in self.node.get_service_names_and_types()}
        missing = [n for n in self.expected if n not in names]
        missing += [s for s in self.services if s not in services]
        missing += [f'recorder receiving {t}' for t in self.recorded_streams
                    if not self.recorder_counts.get(t)]
        if self.play_client is not None and not self.play_client.service_is_ready():
            missing.append(f'{registry.PLAY_MOTION} (client)')
        if not self.page_up:
            from hubo_dashboard.settings import page_answers
            self.page_up = page_answers(self.page_url)
            if not self.page_up:
                missing.append(f'dashboard page {self.page_url}')
        return missing

    def request(self, motion, loop, speed):
        """Ask for ``motion`` with /hubo/play_motion (asynchronously; resent if unanswered)."""
        self._request = PlayMotion.Request(motion=motion, loop=bool(loop), speed=float(speed))
        self._attempts = 0
        self.motion_pub.publish(String(data=motion))
        self._send()

    def disturb(self, angle):
        """Displace both hip axes of the vibration plant by ``angle`` [rad] (fire and forget)."""
        if self.disturb_client is not None and angle and self.disturb_client.service_is_ready():
            self.disturb_client.call_async(InjectDisturbance.Request(
                axis='', kind='angle', magnitude=float(angle)))

    def _send(self):
        self._future = self.play_client.call_async(self._request)
        self._future_t = time.monotonic()
        self._attempts += 1

    def response(self):
        """
        ``(done, response_or_None)``; None when PLAY_ATTEMPTS tries went unanswered.

        A request to a trajectory node that was just restarted can go to the dead process
        (DDS still lists it until its lease expires): an unanswered request is sent again
        after PLAY_RETRY_S seconds.
        """
        if self._future is None:
            return False, None
        if self._future.done():
            fut, self._future = self._future, None
            return True, fut.result()
        if time.monotonic() - self._future_t > PLAY_RETRY_S:
            self.node.get_logger().debug('play_motion unanswered, sending again')
            self._future.cancel()
            if self._attempts >= PLAY_ATTEMPTS:
                self._future = None
                return True, None
            self._send()
        return False, None

    def close(self):
        """Destroy the node, shut rclpy down."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        rclpy.try_shutdown()
