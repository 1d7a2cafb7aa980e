"""
ROS 2 node hubo_dynamics: Newton-Euler joint torques of each /joint_states sample and plan.

Subscribes ``/hubo/trajectory`` (JointTrajectory, PLAN_QOS) and ``/joint_states`` (JointState,
STREAM_QOS; all 12 suite joints required, any order; velocities optional). Publishes
``/hubo/joint_torques`` (JointState: suite joint order, position and velocity used, effort [N m],
the sample's header) per sample and ``/hubo/trajectory_torques`` (the plan with effort filled,
PLAN_QOS) once per plan. Accelerations: from the plan when the sample matches it
(:mod:`hubo_dynamics.plan`), else the filtered finite difference
(:mod:`hubo_dynamics.differentiation`), per ``acceleration_source`` (:mod:`hubo_dynamics.stream`,
whose SPECS are the parameters). Bad messages are counted, logged (once per kind, then at most
every 5 s) and skipped.
"""

from hubo_common.cdr import header_stamp, JointStateWriter, restamped, STAMP_BYTES
from hubo_common.params import NodeParameters
from hubo_common.ros import joint_trajectory_bytes, PLAN_QOS, run_node, stream_executor, STREAM_QOS
from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics.leg_dynamics import LegDynamics
from hubo_dynamics.robot import rnea_robot
from hubo_dynamics.stream import LegTorques, model_defaults, RejectLog, SPECS, StreamInput
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

LOG_PERIOD_S = 5.0


class DynamicsNode(Node):
    """Torques of the /joint_states stream and of each plan (thin shell of hubo_dynamics)."""

    def __init__(self, **kwargs):
        super().__init__(registry.NODE_DYNAMICS, **kwargs)
        self._model = load_model()
        self._names = self._model.joint_names
        self._write = JointStateWriter(self._names)
        self._reject = RejectLog(self.get_logger().warning, LOG_PERIOD_S)
        self._input = StreamInput(self._names, self._reject)
        self._plan = self._plan_raw = None
        self._plan_cache = None      # (plan bytes after the stamp, Plan, torque plan bytes)
        self._params = NodeParameters(self, SPECS, model_defaults(self._model),
                                      on_change=self._apply)
        self._apply()
        self._torque_pub = self.create_publisher(JointState, registry.JOINT_TORQUES, STREAM_QOS)
        self._plan_pub = self.create_publisher(JointTrajectory, registry.TRAJECTORY_TORQUES,
                                               PLAN_QOS)
        # Raw: a looping motion republishes the same plan at every pass, restamped; such a
        # plan is recognised by its bytes, and its torques are not computed again.
        self.create_subscription(JointTrajectory, registry.TRAJECTORY, self._on_plan, PLAN_QOS,
                                 raw=True)
        # Raw in, bytes out (hubo_common.cdr): rclpy's message objects cost most CPU at 1 kHz.
        self.create_subscription(JointState, registry.JOINT_STATES, self._on_joint_state,
                                 STREAM_QOS, raw=True)

    def _apply(self, changed=None):
        p = self._params.values
        self._gravity = float(p['gravity'])
        self._legs = {side: LegDynamics.from_leg(self._model.leg(side), p[f'link_masses_{side}'])
                      for side in registry.LEGS}
        self._torques = LegTorques(self._legs, self._gravity)
        self._input.configure(p)
        self._plan_cache = None
        if self._plan_raw is not None:
            self._on_plan(self._plan_raw)

    def _on_joint_state(self, raw):
        sample = self._input.sample(raw, self._plan)
        if sample is None:
            return
        msg, q, qd_used, qdd = sample
        tau = self._torques(q, qd_used, qdd)
        self._torque_pub.publish(self._write(msg.header, q, qd_used, tau))

    def _on_plan(self, raw):
        """
        Take a plan (serialized JointTrajectory): match samples to it, publish its torques.

        A looping motion's plan comes again at each pass as the same bytes but the stamp: it
        restamps the last Plan and torque plan (microseconds, not the 40-50 ms of computing
        some 600 points again, which delayed the torque stream). Other plans are computed.
        """
        sec, nanosec = header_stamp(raw)
        stamp = sec + nanosec * 1e-9
        unstamped = (raw[:STAMP_BYTES.start], raw[STAMP_BYTES.stop:])
        self._plan_raw = raw
        if self._plan_cache is not None and self._plan_cache[0] == unstamped:
            _, plan, torque_raw = self._plan_cache
            self._plan = plan.restamped(stamp if stamp > 0.0 else None)
            self._plan_pub.publish(restamped(torque_raw, sec, nanosec))
            return
        msg = deserialize_message(raw, JointTrajectory)
        plan = self._input.plan_of(msg, stamp)
        if plan is None:
            return
        self._plan = plan
        tau = rnea_robot(self._model, plan.positions, plan.velocities, plan.accelerations,
                         gravity=self._gravity, legs=self._legs)
        out = JointTrajectory(header=msg.header, joint_names=list(self._names))
        out.points = [JointTrajectoryPoint(positions=p.tolist(), velocities=v.tolist(),
                                           accelerations=a.tolist(), effort=e.tolist(),
                                           time_from_start=pt.time_from_start)
                      for p, v, a, e, pt in zip(plan.positions, plan.velocities,
                                                plan.accelerations, tau, msg.points)]
        torque_raw = joint_trajectory_bytes(out)
        self._plan_cache = (unstamped, plan, torque_raw)
        self._plan_pub.publish(torque_raw)
        self.get_logger().info(f'plan of {len(plan.times)} points, {plan.duration:.3f} s: '
                               'torques out')


def main(args=None, placeholder=None):
    """Console script ``dynamics_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(DynamicsNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
