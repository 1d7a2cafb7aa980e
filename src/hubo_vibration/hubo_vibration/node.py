"""
ROS 2 node ``hubo_vibration``: the swing-leg hip vibration loop, simulated in real time.

Subscribes ``/joint_states``; publishes ``/hubo/vibration/state`` (PD loop) and
``/hubo/vibration/open_loop`` (uncontrolled plant), JointState with the swing leg's hip roll and
pitch (position [rad], velocity [rad/s]); serves ``/hubo/vibration/inject_disturbance``.
The loop steps by the node clock (use_sim_time honoured): each timer tick runs every step due
(:mod:`hubo_vibration.loop`). Parameters: :data:`hubo_vibration.config.SPECS`, defaults in
``config/hubo_vibration.yaml`` and the model (plant).
"""

from hubo_common.cdr import JointStateReader
from hubo_common.params import NodeParameters
from hubo_common.ros import run_node, SERVICE_QOS, stream_executor, STREAM_QOS
from hubo_common.timing import NS_PER_S
from hubo_description import registry
from hubo_description.model import load_model
from hubo_interfaces.srv import InjectDisturbance
import rclpy.logging
from rclpy.node import Node
from sensor_msgs.msg import JointState

from .config import defaults, design_reason, loop_config, SPECS
from .loop import decimation, HipLoop
from .reference import hip_joint_names
from .simulation import OMEGA, THETA

# The rows of HipLoop.tick's states that each topic publishes (simulation.ROWS).
OUTPUT_ROWS = ((registry.VIBRATION_STATE, slice(0, 2)),
               (registry.VIBRATION_OPEN_LOOP, slice(2, 4)))


class VibrationNode(Node):
    """Thin shell around :class:`~hubo_vibration.loop.HipLoop`."""

    def __init__(self, **kwargs):
        """Declare parameters, build the loop, create the timer, topics and service."""
        super().__init__(registry.NODE_VIBRATION, **kwargs)
        model = load_model()
        self.params = NodeParameters(self, SPECS, defaults(model), check=design_reason,
                                     on_change=self._changed)
        p = self.params.values
        cfg = loop_config(p)
        steps = decimation(p['rate'], p['publish_rate'])
        timer = self.create_timer(steps * cfg.dt, self._on_tick)
        first_call = self.get_clock().now().nanoseconds + (timer.time_until_next_call() or 0)
        self.loop = HipLoop(cfg, hip_joint_names(model), p['control_enabled'], p['swing_leg'],
                            steps, first_call)
        self.pubs = [(self.create_publisher(JointState, topic, STREAM_QOS), rows)
                     for topic, rows in OUTPUT_ROWS]
        # Raw (hubo_common.cdr): at 1 kHz, rclpy's conversion of each 12-joint JointState to
        # Python objects cost more than the loop itself; only names and positions are read.
        self._read = JointStateReader()
        self.create_subscription(JointState, registry.JOINT_STATES, self._on_joint_states,
                                 STREAM_QOS, raw=True)
        self.create_service(InjectDisturbance, registry.INJECT_DISTURBANCE,
                            self._on_inject, qos_profile=SERVICE_QOS)

    def _changed(self, names):
        p = self.params.values
        if names - {'swing_leg'}:        # the design or control_enabled (the rates are fixed)
            self.loop.configure(loop_config(p), p['control_enabled'])
        if 'swing_leg' in names:
            self.loop.set_swing_leg(p['swing_leg'])

    def _on_joint_states(self, raw):
        try:
            msg = self._read(raw)
        except ValueError as exc:
            self.loop.bad_messages += 1           # as follow() counts the messages it refuses
            return self._skip(exc)
        try:
            self.loop.follow(msg.names, msg.position, self.get_clock().now().nanoseconds,
                             msg.velocity)
        except ValueError as exc:
            self._skip(exc)

    def _skip(self, exc):
        self.get_logger().warn(f'skipping bad /joint_states ({self.loop.bad_messages}): {exc}',
                               throttle_duration_sec=5.0)

    def _on_inject(self, request, response):
        try:
            self.loop.engine.inject(request.axis, request.kind, float(request.magnitude))
        except ValueError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.success = True
        response.message = f'{request.kind} {request.magnitude:g} on {request.axis or "both"}'
        return response

    def _on_tick(self):
        stamps, states = self.loop.tick(self.get_clock().now().nanoseconds)
        names = self.loop.joint_names()
        for stamp, state in zip(stamps, states):
            for pub, rows in self.pubs:
                msg = JointState(name=names, position=state[rows, THETA].tolist(),
                                 velocity=state[rows, OMEGA].tolist())
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, NS_PER_S)
                pub.publish(msg)

    def destroy_node(self):
        """Log the loop statistics, then destroy."""
        # run_node destroys the node before it shuts the context down; destroyed after a
        # shutdown (by someone else), the node's logger would also try /rosout ("Failed to
        # publish log message to rosout"): a logger of no node only prints.
        logger = self.get_logger() if self.context.ok() else \
            rclpy.logging.get_logger(f'{self.get_name()}.shutdown')
        logger.info(self.loop.stats())
        return super().destroy_node()


def main(args=None, placeholder=None):
    """Console script ``vibration_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(VibrationNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
