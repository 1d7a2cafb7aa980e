"""
ROS 2 node hubo_dynamics: Newton-Euler joint torques of each /joint_states sample and plan.

Subscribes ``/hubo/trajectory`` (JointTrajectory, PLAN_QOS) and ``/joint_states`` (JointState,
STREAM_QOS; all 12 suite joints required, any order; velocities optional). Publishes
``/hubo/joint_torques`` (JointState: suite joint order, position and velocity used, effort [N m],
the sample's header) per sample and ``/hubo/trajectory_torques`` (the plan with effort filled,
PLAN_QOS) once per plan. Accelerations: from the plan when the sample matches it
(:mod:`hubo_dynamics.plan`), else the filtered finite difference
(:mod:`hubo_dynamics.differentiation`), per ``acceleration_source``. Bad messages are counted,
logged (once per kind, then at most every 5 s) and skipped.
"""

import collections
import enum
import time

from hubo_common.ros import (duration_to_seconds, header_stamp, joint_trajectory_bytes, PLAN_QOS,
                             restamped, run_node, STAMP_BYTES, stream_executor, STREAM_QOS)
from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics.differentiation import FilteredDifferentiator
from hubo_dynamics.plan import Plan, PlanError
from hubo_dynamics.rnea import LegDynamics, rnea_fast, rnea_robot
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

LOG_PERIOD_S = 5.0
_MASS_TEXT = '6 link masses [kg] >= 0, DH order (default: the model file estimates), '


class AccelerationSource(enum.Enum):
    AUTO = 'auto'                        # plan when the sample matches it, else finite difference
    PLAN = 'plan'                        # plan only: unmatched samples are skipped
    FINITE_DIFFERENCE = 'finite_difference'


def _range(lo, hi):
    return [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]


class DynamicsNode(Node):

    def __init__(self, **kwargs):
        super().__init__('hubo_dynamics', **kwargs)
        self._model = load_model()
        self._names = self._model.joint_names
        self._index = {name: i for i, name in enumerate(self._names)}
        self._rejected = collections.Counter()
        self._last_log = {}
        self._order_cache = (None, None)
        self._plan = self._plan_raw = None
        self._plan_cache = None      # (plan bytes after the stamp, Plan, torque plan bytes)
        legs = self._model.legs
        for name, value, text, extra in (
                ('gravity', self._model.gravity, 'gravity [m/s^2], base acceleration +g along z0',
                 {'floating_point_range': _range(0.0, 100.0)}),
                ('link_masses_left', legs['left'].link_mass.tolist(), _MASS_TEXT + 'left leg', {}),
                ('link_masses_right', legs['right'].link_mass.tolist(), _MASS_TEXT + 'right leg',
                 {}),
                ('acceleration_source', 'auto', 'auto (plan when matched, else finite '
                 'difference) | plan (unmatched samples skipped) | finite_difference', {}),
                ('filter_time_constant', 0.01, 'finite-difference low-pass time constant [s]',
                 {'floating_point_range': _range(0.0, 10.0)}),
                ('plan_position_tolerance', 1e-5, 'plan match tolerance on positions [rad]',
                 {'floating_point_range': _range(1e-12, 1.0)}),
                ('plan_velocity_tolerance', 1e-4, 'plan match tolerance on velocities [rad/s]',
                 {'floating_point_range': _range(1e-12, 10.0)})):
            self.declare_parameter(name, value, ParameterDescriptor(description=text, **extra))
        self.add_on_set_parameters_callback(self._validate)
        self._apply({p: self.get_parameter(p).value for p in self._parameter_names()})
        self.add_post_set_parameters_callback(lambda params: self._apply(
            {p: self.get_parameter(p).value for p in self._parameter_names()}))
        self._torque_pub = self.create_publisher(JointState, registry.JOINT_TORQUES, STREAM_QOS)
        self._plan_pub = self.create_publisher(JointTrajectory, registry.TRAJECTORY_TORQUES,
                                               PLAN_QOS)
        # Raw: a looping motion republishes the same plan at every pass, restamped; such a
        # plan is recognised by its bytes, and its torques are not computed again.
        self.create_subscription(JointTrajectory, registry.TRAJECTORY, self._on_plan, PLAN_QOS,
                                 raw=True)
        self.create_subscription(JointState, registry.JOINT_STATES, self._on_joint_state,
                                 STREAM_QOS)

    @staticmethod
    def _parameter_names():
        return ('gravity', 'link_masses_left', 'link_masses_right', 'acceleration_source',
                'filter_time_constant', 'plan_position_tolerance', 'plan_velocity_tolerance')

    def _validate(self, params):
        for p in params:
            if p.name.startswith('link_masses_'):
                m = np.asarray(p.value, dtype=float)
                if m.shape != (6,) or not np.all(np.isfinite(m)) or np.any(m < 0.0):
                    return SetParametersResult(successful=False,
                                               reason=f'{p.name}: 6 finite masses >= 0 [kg]')
            if p.name == 'acceleration_source' and p.value not in {
                    s.value for s in AccelerationSource}:
                return SetParametersResult(successful=False, reason='acceleration_source: one of '
                                           + ', '.join(s.value for s in AccelerationSource))
        return SetParametersResult(successful=True)

    def _apply(self, p):
        self._gravity = float(p['gravity'])
        self._legs = {side: LegDynamics.from_leg(self._model.leg(side), p[f'link_masses_{side}'])
                      for side in registry.LEGS}
        self._source = AccelerationSource(p['acceleration_source'])
        self._diff = FilteredDifferentiator(len(self._names), p['filter_time_constant'])
        self._tolerances = (p['plan_position_tolerance'], p['plan_velocity_tolerance'])
        self._plan_cache = None
        if self._plan_raw is not None:
            self._on_plan(self._plan_raw)

    def _reject(self, kind):
        self._rejected[kind] += 1
        now = time.monotonic()
        if now - self._last_log.get(kind, -LOG_PERIOD_S) >= LOG_PERIOD_S:
            self._last_log[kind] = now
            self.get_logger().warning(f'skipped message: {kind} ({self._rejected[kind]} so far)')

    def _order(self, names):
        """Index of each suite joint in ``names``, or the reason why there is none."""
        names = tuple(names)
        if self._order_cache[0] == names:
            return self._order_cache[1]
        if any(n not in self._index for n in names):
            return 'unknown joint names'
        if len(set(names)) != len(names) or len(names) != len(self._names):
            return 'missing or duplicate joints'
        order = np.array([names.index(n) for n in self._names])
        self._order_cache = (names, order)
        return order

    def _torques(self, q, qd, qdd):
        return np.concatenate([rnea_fast(self._legs[side], q[k:k + 6], qd[k:k + 6],
                                         qdd[k:k + 6], self._gravity)
                               for side, k in (('left', 0), ('right', 6))])

    def _on_joint_state(self, msg):
        order = self._order(msg.name)
        if isinstance(order, str):
            return self._reject(order)
        n = len(msg.name)
        if len(msg.position) != n or len(msg.velocity) not in (0, n):
            return self._reject('wrong array lengths')
        q = np.asarray(msg.position, dtype=float)[order]
        qd = np.asarray(msg.velocity, dtype=float)[order] if len(msg.velocity) else None
        if not np.all(np.isfinite(q)) or (qd is not None and not np.all(np.isfinite(qd))):
            return self._reject('non-finite values')
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        qd_used, qdd, _ = self._diff.update(stamp, q, qd)
        if self._source is not AccelerationSource.FINITE_DIFFERENCE and qd is not None \
                and self._plan is not None:
            t, qdd_plan = self._plan.match(q, qd, stamp)
            qdd = qdd_plan if t is not None else qdd
            if t is None and self._source is AccelerationSource.PLAN:
                return self._reject('sample does not match the plan')
        elif self._source is AccelerationSource.PLAN:
            return self._reject('no plan (or no velocities) for acceleration_source=plan')
        out = JointState(header=msg.header, name=list(self._names))
        out.position, out.velocity = q.tolist(), np.asarray(qd_used, dtype=float).tolist()
        out.effort = self._torques(q, qd_used, qdd).tolist()
        self._torque_pub.publish(out)

    def _on_plan(self, raw):
        """
        Take a plan (serialized JointTrajectory): match samples to it, publish its torques.

        hubo_trajectory republishes the plan of a looping motion at each pass as the same bytes
        with a new header stamp (CDR bytes 4..12). Such a plan restamps the last Plan, and its
        torque plan, restamped the same way, is published again: microseconds instead of the
        40-50 ms of converting, computing and serializing some 600 points, which delayed the
        torque stream by as much at every pass. Any other plan (serialized anew, equal plans
        can differ in their CDR padding bytes) is computed.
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
        order = self._order(msg.joint_names)
        if isinstance(order, str):
            return self._reject(f'plan: {order}')
        try:
            fields = [np.array([getattr(pt, f) for pt in msg.points], dtype=float)
                      for f in ('positions', 'velocities', 'accelerations')]
            times = [duration_to_seconds(pt.time_from_start) for pt in msg.points]
            plan = Plan(times, *(x[:, order] for x in fields), *self._tolerances,
                        start_stamp=stamp if stamp > 0.0 else None)
        except (ValueError, IndexError, PlanError) as exc:
            return self._reject(f'plan: {exc.__class__.__name__} (lengths, NaN or times)')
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
        self.get_logger().info(f'plan of {len(times)} points, {plan.duration:.3f} s: torques out')


def main(args=None, placeholder=None):
    """Console script ``dynamics_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(DynamicsNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
