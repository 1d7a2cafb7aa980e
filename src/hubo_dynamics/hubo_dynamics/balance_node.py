"""
ROS 2 node hubo_balance: whole-body balance and support-loaded torques (issue 15, thin shell).

Beyond the report's fixed-base model (``/hubo/joint_torques`` stays that model): the pelvis is
upright, a foot in contact is at rest in the world, the pelvis/torso and rider of the model file
ride on base_link (:mod:`hubo_dynamics.balance`).

Subscribes ``/hubo/trajectory`` (JointTrajectory, PLAN_QOS) and ``/joint_states`` (JointState,
STREAM_QOS; all 12 suite joints, any order; velocities needed). Publishes per sample
``/hubo/balance`` (hubo_interfaces/Balance: COM, contact wrench, ZMP, support polygon, margin)
and ``/hubo/loaded_torques`` (JointState, effort = tau = rnea - J^T f [N m] with the ground's
wrench on the feet in contact, suite joint order), and per plan ``/hubo/balance_plan``
(hubo_interfaces/BalancePlan, PLAN_QOS: one Balance per plan point, the pelvis's world path, the
smallest margin). Accelerations as in hubo_dynamics' torque node (the plan when a sample matches
it, else the filtered finite difference, per ``acceleration_source``). Bad messages are counted,
logged (once per kind, then at most every 5 s) and skipped, as there.
"""

from hubo_common.cdr import header_stamp, JointStateWriter, STAMP_BYTES
from hubo_common.params import NodeParameters
from hubo_common.ros import PLAN_QOS, run_node, stream_executor, STREAM_QOS
from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics.balance import balance_sample, balance_samples, world_path
from hubo_dynamics.balance_messages import balance_bytes, balance_plan_bytes, smallest_margin
from hubo_dynamics.stream import RejectLog, SPECS as TORQUE_SPECS, StreamInput
from hubo_interfaces.msg import Balance, BalancePlan
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

LOG_PERIOD_S = 5.0
# The torque node's parameters but its model overrides: the balance is the model file's robot.
SPECS = tuple(s for s in TORQUE_SPECS if s.name != 'gravity' and not s.name.startswith('link_'))


class BalanceNode(Node):
    """Balance and loaded torques of the /joint_states stream and of each plan."""

    def __init__(self, **kwargs):
        super().__init__(registry.NODE_BALANCE, **kwargs)
        self._model = load_model()
        self._write = JointStateWriter(self._model.joint_names)
        self._reject = RejectLog(self.get_logger().warning, LOG_PERIOD_S)
        self._input = StreamInput(self._model.joint_names, self._reject)
        self._plan = self._plan_raw = None
        self._plan_cache = None      # (plan bytes after the stamp, Plan, its balance, world path)
        self._params = NodeParameters(self, SPECS, {}, on_change=self._apply)
        self._apply()
        self._balance_pub = self.create_publisher(Balance, registry.BALANCE, STREAM_QOS)
        self._torque_pub = self.create_publisher(JointState, registry.LOADED_TORQUES, STREAM_QOS)
        self._plan_pub = self.create_publisher(BalancePlan, registry.BALANCE_PLAN, PLAN_QOS)
        self.create_subscription(JointTrajectory, registry.TRAJECTORY, self._on_plan, PLAN_QOS,
                                 raw=True)
        self.create_subscription(JointState, registry.JOINT_STATES, self._on_joint_state,
                                 STREAM_QOS, raw=True)

    def _apply(self, changed=None):
        p = self._params.values
        self._input.configure(p)
        self._plan_cache = None
        if self._plan_raw is not None:
            self._on_plan(self._plan_raw)

    def _on_joint_state(self, raw):
        sample = self._input.sample(raw, self._plan)
        if sample is None:
            return
        msg, q, qd_used, qdd = sample
        balance = balance_sample(self._model, q, qd_used, qdd)
        self._balance_pub.publish(balance_bytes(balance, 0, msg.sec, msg.nanosec))
        self._torque_pub.publish(self._write(msg.header, q, qd_used, balance.loaded_torques[0]))

    def _on_plan(self, raw):
        """Take a plan (serialized JointTrajectory): match samples to it, publish its balance."""
        sec, nanosec = header_stamp(raw)
        stamp = sec + nanosec * 1e-9
        unstamped = (raw[:STAMP_BYTES.start], raw[STAMP_BYTES.stop:])
        self._plan_raw = raw
        if self._plan_cache is not None and self._plan_cache[0] == unstamped:
            # A looping motion's next pass: the same plan restamped; its balance is not redone.
            _, plan, balance, base_world = self._plan_cache
            self._plan = plan.restamped(stamp if stamp > 0.0 else None)
        else:
            plan = self._input.plan_of(deserialize_message(raw, JointTrajectory), stamp)
            if plan is None:
                return
            self._plan = plan
            balance = balance_samples(self._model, plan.positions, plan.velocities,
                                      plan.accelerations)
            base_world = world_path(plan.times, balance)[0]
            self._plan_cache = (unstamped, plan, balance, base_world)
            k = smallest_margin(balance)
            self.get_logger().info(f'plan of {len(plan.times)} points: balance out, smallest '
                                   f'ZMP margin {balance.margin[k] * 1e3:.1f} mm at '
                                   f'{plan.times[k]:.3f} s')
        self._plan_pub.publish(balance_plan_bytes(plan.times, balance, base_world, sec, nanosec))


def main(args=None, placeholder=None):
    """Console script ``balance_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(BalanceNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
