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

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, Vector3
from hubo_common.cdr import header_stamp, JointStateReader, JointStateWriter, STAMP_BYTES
from hubo_common.params import NodeParameters
from hubo_common.ros import PLAN_QOS, run_node, seconds_to_duration, stream_executor, STREAM_QOS
from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics.balance import balance_sample, balance_samples, support_polygon, world_path
from hubo_dynamics.differentiation import FilteredDifferentiator
from hubo_dynamics.stream import (AccelerationSource, JointOrder, plan_of_message, Rejected,
                                  RejectLog, SPECS as TORQUE_SPECS, stream_sample)
from hubo_interfaces.msg import Balance, BalancePlan
import numpy as np
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory

LOG_PERIOD_S = 5.0
# The torque node's parameters but its model overrides: the balance is the model file's robot.
SPECS = tuple(s for s in TORQUE_SPECS if s.name != 'gravity' and not s.name.startswith('link_'))


def _point(xyz):
    return Point(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def balance_message(model, balance, k, header):
    """Return the hubo_interfaces/Balance of sample ``k`` of ``balance`` with ``header``."""
    msg = Balance(header=header)
    msg.com = _point(balance.com[k])
    wrench = balance.wrench[k]
    msg.contact_wrench.force = Vector3(x=float(wrench[0]), y=float(wrench[1]), z=float(wrench[2]))
    msg.contact_wrench.torque = Vector3(x=float(wrench[3]), y=float(wrench[4]),
                                        z=float(wrench[5]))
    msg.zmp = _point(balance.zmp[k])
    msg.ground_height = float(balance.ground[k])
    msg.zmp_margin = float(balance.margin[k])
    msg.left_contact, msg.right_contact = (bool(c) for c in balance.contact[k])
    msg.left_sole, msg.right_sole = (_point(s) for s in balance.soles[k])
    ground = float(balance.ground[k])
    msg.support_polygon = [Point(x=float(x), y=float(y), z=ground) for x, y in
                           support_polygon(model, balance.soles[k], balance.contact[k])]
    v, a = balance.base_velocity[k], balance.base_acceleration[k]
    msg.base_velocity = Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))
    msg.base_acceleration = Vector3(x=float(a[0]), y=float(a[1]), z=float(a[2]))
    return msg


def balance_plan_message(model, times, balance, header):
    """Return the hubo_interfaces/BalancePlan of a plan's points (``times`` [s] from its start)."""
    base_world, _ = world_path(times, balance)
    # NaN margins are samples in free fall (no ground force): not a smallest margin.
    k_min = int(np.nanargmin(balance.margin)) if np.any(np.isfinite(balance.margin)) else 0
    sample_header = Header(stamp=header.stamp, frame_id=registry.FRAME_BASE_LINK)
    return BalancePlan(
        header=Header(stamp=header.stamp, frame_id=registry.FRAME_BASE_LINK),
        time_from_start=[seconds_to_duration(t, Duration) for t in times],
        samples=[balance_message(model, balance, k, sample_header) for k in range(len(times))],
        base_position=[_point(p) for p in base_world],
        min_zmp_margin=float(balance.margin[k_min]), min_zmp_margin_time=float(times[k_min]))


class BalanceNode(Node):
    """Balance and loaded torques of the /joint_states stream and of each plan."""

    def __init__(self, **kwargs):
        super().__init__(registry.NODE_BALANCE, **kwargs)
        self._model = load_model()
        self._order = JointOrder(self._model.joint_names)
        self._read, self._write = JointStateReader(), JointStateWriter(self._model.joint_names)
        self._reject = RejectLog(self.get_logger().warning, LOG_PERIOD_S)
        self._plan = self._plan_raw = None
        self._plan_cache = None      # (plan bytes after the stamp, Plan, balance plan message)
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
        self._source = AccelerationSource(p['acceleration_source'])
        self._diff = FilteredDifferentiator(len(self._model.joint_names),
                                            p['filter_time_constant'])
        self._tolerances = (p['plan_position_tolerance'], p['plan_velocity_tolerance'])
        self._plan_cache = None
        if self._plan_raw is not None:
            self._on_plan(self._plan_raw)

    def _on_joint_state(self, raw):
        try:
            msg = self._read(raw)
        except ValueError:
            return self._reject('malformed message')
        try:
            q, qd_used, qdd = stream_sample(msg, self._order, self._source, self._diff,
                                            self._plan)
        except Rejected as exc:
            return self._reject(str(exc))
        balance = balance_sample(self._model, q, qd_used, qdd)
        header = Header(stamp=Time(sec=msg.sec, nanosec=msg.nanosec),
                        frame_id=registry.FRAME_BASE_LINK)
        self._balance_pub.publish(balance_message(self._model, balance, 0, header))
        self._torque_pub.publish(self._write(msg.header, q, qd_used, balance.loaded_torques[0]))

    def _on_plan(self, raw):
        """Take a plan (serialized JointTrajectory): match samples to it, publish its balance."""
        sec, nanosec = header_stamp(raw)
        stamp = sec + nanosec * 1e-9
        unstamped = (raw[:STAMP_BYTES.start], raw[STAMP_BYTES.stop:])
        self._plan_raw = raw
        msg = deserialize_message(raw, JointTrajectory)
        if self._plan_cache is not None and self._plan_cache[0] == unstamped:
            # A looping motion's next pass: the same plan restamped; its balance is not redone.
            _, plan, out = self._plan_cache
            self._plan = plan.restamped(stamp if stamp > 0.0 else None)
            out.header.stamp = msg.header.stamp
            for sample in out.samples:
                sample.header.stamp = msg.header.stamp
            self._plan_pub.publish(out)
            return
        try:
            plan = plan_of_message(msg, self._order, self._tolerances, stamp)
        except Rejected as exc:
            return self._reject(str(exc))
        self._plan = plan
        balance = balance_samples(self._model, plan.positions, plan.velocities,
                                  plan.accelerations)
        out = balance_plan_message(self._model, plan.times, balance, msg.header)
        self._plan_cache = (unstamped, plan, out)
        self._plan_pub.publish(out)
        self.get_logger().info(f'plan of {len(plan.times)} points: balance out, smallest ZMP '
                               f'margin {out.min_zmp_margin * 1e3:.1f} mm at '
                               f'{out.min_zmp_margin_time:.3f} s')


def main(args=None, placeholder=None):
    """Console script ``balance_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(BalanceNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
