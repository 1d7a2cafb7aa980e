"""
ROS 2 node ``hubo_dashboard``: the report's GUI (section E) as a live web page of the suite.

Serves ``http://<host>:<port>/`` (default ``http://127.0.0.1:8080/``: loopback only) with
:mod:`hubo_dashboard.web`. It talks to the suite only through its public interfaces:

* calls ``/hubo/compute_fk``, ``/hubo/solve_ik``, ``/hubo/play_motion`` and
  ``/hubo/vibration/inject_disturbance`` for the page's panels (:mod:`hubo_dashboard.calls`,
  every input validated first);
* subscribes ``/joint_states``, ``/hubo/joint_torques``, ``/hubo/vibration/state`` and
  ``/open_loop`` (raw, best effort: a display never slows the streams; read with
  ``hubo_common.cdr``), ``/robot_description`` (the 3D view's URDF) and
  ``/hubo/bringup/motion``; the page gets their decimated windows (:mod:`hubo_dashboard.live`)
  over NiceGUI's websocket (:mod:`hubo_dashboard.page`).

Parameters: ``host``, ``port``, ``update_rate``, ``view_rate``, ``figure_rate`` [Hz], ``window``
[s], ``call_timeout`` [s]
(:data:`hubo_dashboard.settings.SPECS`).
"""

import struct

from hubo_common.cdr import header_stamp, JointStateReader
from hubo_common.params import NodeParameters
from hubo_common.ros import DESCRIPTION_QOS, PLAN_QOS, run_node, SERVICE_QOS, stream_executor
from hubo_description import registry
from hubo_interfaces.srv import ComputeFK, InjectDisturbance, PlayMotion, SolveIK
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from .calls import SuiteCalls
from .live import LiveState, POINTS_PER_S, RateGate
from .settings import SPECS
from .web import DashboardServer

RATES = ('update_rate', 'view_rate', 'figure_rate')
# A display takes what it can: best effort never makes a reliable publisher wait or resend.
DISPLAY_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
STREAMS = {registry.JOINT_STATES: 'joints', registry.JOINT_TORQUES: 'torques',
           registry.VIBRATION_STATE: 'vibration_state',
           registry.VIBRATION_OPEN_LOOP: 'vibration_open_loop'}


class DashboardNode(Node):
    """Thin shell: topics into :class:`LiveState`, the page's calls into services."""

    def __init__(self, **kwargs):
        super().__init__(registry.NODE_DASHBOARD, **kwargs)
        p = NodeParameters(self, SPECS).values
        self.live, self._urdf = LiveState(p['window']), None
        for topic, stream in STREAMS.items():
            # Joint states: read twice as often as the table shows one, so each tick has a new
            # one; the figures' streams: as often as their windows keep a point.
            rate = 2.0 * p['update_rate'] if stream == 'joints' else POINTS_PER_S
            self.create_subscription(JointState, topic, self._stream_callback(stream, rate),
                                     DISPLAY_QOS, raw=True)
        self.create_subscription(String, registry.ROBOT_DESCRIPTION, self._on_description,
                                 DESCRIPTION_QOS)
        self.create_subscription(String, registry.BRINGUP_MOTION,
                                 lambda msg: self.live.set_motion(msg.data), PLAN_QOS)
        clients = {name: self.create_client(kind, service, qos_profile=SERVICE_QOS)
                   for name, kind, service in (
                       ('fk', ComputeFK, registry.COMPUTE_FK), ('ik', SolveIK, registry.SOLVE_IK),
                       ('play', PlayMotion, registry.PLAY_MOTION),
                       ('disturb', InjectDisturbance, registry.INJECT_DISTURBANCE))}
        self.calls = SuiteCalls(clients, p['call_timeout'])
        try:
            self.server = DashboardServer(p['host'], p['port'], self, self.calls,
                                          [1.0 / p[rate] for rate in RATES], p['window']).start()
        except OSError as exc:
            raise RuntimeError(f'cannot serve on {p["host"]}:{p["port"]}: {exc}') from None
        self.get_logger().info(f'dashboard at {self.server.url}')

    def _stream_callback(self, stream, rate_hz):
        gate, read = RateGate(rate_hz), JointStateReader()

        def callback(raw):
            # Only what the page can show is read: the stamp decides, before the message.
            try:
                sec, nanosec = header_stamp(raw)
                if not gate(sec + 1e-9 * nanosec):
                    return
                msg = read(raw)
            except (ValueError, struct.error):
                return                     # a display skips what it cannot read
            if stream == 'joints':
                self.live.joint_state(msg.stamp, msg.names, msg.position)
            else:
                self.live.sample(stream, msg.stamp, msg.names,
                                 msg.effort if stream == 'torques' else msg.position)
        return callback

    def _on_description(self, msg):
        self._urdf = msg.data

    # The web server's backend (its threads): the live data and the URDF.
    def latest(self):
        """Return the latest joint state (:meth:`LiveState.latest`)."""
        return self.live.latest()

    def update(self, since):
        """Return what is new for one tab (:meth:`LiveState.update`)."""
        return self.live.update(since)

    def urdf(self):
        """Return the last /robot_description, or None."""
        return self._urdf

    def destroy_node(self):
        """Stop the web server (its event streams end: the tabs reconnect later), then the node."""
        self.server.stop()
        return super().destroy_node()


def main(args=None, placeholder=None):
    """Console script ``dashboard_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(DashboardNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
