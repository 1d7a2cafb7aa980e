"""
ROS 2 node ``hubo_vibration``: the swing-leg hip vibration loop, simulated in real time.

Subscribes ``/joint_states``; publishes ``/hubo/vibration/state`` (PD loop) and
``/hubo/vibration/open_loop`` (uncontrolled plant), JointState with the swing leg's hip roll and
pitch (position [rad], velocity [rad/s]); serves ``/hubo/vibration/inject_disturbance``.
The loop steps by the node clock (use_sim_time honoured): each timer tick runs every step due.
"""

from collections import deque
import time

from hubo_common.ros import run_node, SERVICE_QOS, stream_executor, STREAM_QOS
from hubo_description import registry
from hubo_description.model import load_model
from hubo_interfaces.srv import InjectDisturbance
import numpy as np
from rcl_interfaces.msg import (FloatingPointRange, ParameterDescriptor, ParameterType,
                                SetParametersResult)
import rclpy.logging
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState

from .config import DEFAULTS, loop_config, plant_defaults
from .controller import DesignError
from .reference import hip_angles, hip_joint_names, SWING_MODES, SwingLegSelector
from .simulation import OMEGA, THETA, VibrationEngine

DOUBLE, BOOL, STRING = ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_BOOL, \
    ParameterType.PARAMETER_STRING
STATS_LEN = 100_000                 # ticks kept for the loop statistics
DESIGN_KEYS = tuple(DEFAULTS) + ('roll_num', 'roll_den', 'pitch_num', 'pitch_den')


def _descriptor(kind, text, lo=None, hi=None, read_only=False):
    ranges = [FloatingPointRange(from_value=lo, to_value=hi)] if lo is not None else []
    return ParameterDescriptor(type=kind, description=text, floating_point_range=ranges,
                               read_only=read_only)


class VibrationNode(Node):
    """Thin shell around :class:`~hubo_vibration.simulation.VibrationEngine`."""

    def __init__(self, **kwargs):
        """Declare parameters, build the engine, create the topics, service and timer."""
        super().__init__('hubo_vibration', **kwargs)
        self.hip_names = hip_joint_names(load_model())
        plant = plant_defaults(load_model())
        specs = {
            'rate': (DEFAULTS['rate'], _descriptor(DOUBLE, 'loop rate [Hz]', 10.0, 20000.0,
                                                   read_only=True)),
            'publish_rate': (100.0, _descriptor(DOUBLE, 'state publish rate [Hz] (<= rate, '
                                                'decimated)', 1.0, 20000.0, read_only=True)),
            'control_enabled': (True, _descriptor(BOOL, 'PD loop on (else u = r)')),
            'closed_loop_frequency': (DEFAULTS['closed_loop_frequency'], _descriptor(
                DOUBLE, 'closed-loop natural frequency wc [rad/s] of both axes (double pole at '
                '-wc); must exceed the plant w_n', 0.0, 1000.0)),
            'derivative_filter_tau': (DEFAULTS['derivative_filter_tau'], _descriptor(
                DOUBLE, 'dirty-derivative time constant [s] (0: ideal rate), < 1/(2 wc)',
                0.0, 1.0)),
            'feedforward': (DEFAULTS['feedforward'], _descriptor(
                STRING, "'inverse' (Kff = den/num, zero static error) or 'unity' (Kff = 1)")),
            'swing_leg': ('auto', _descriptor(STRING, "'auto' (hip moving most), 'left', "
                                              "'right'")),
        }
        for key, value in plant.items():
            specs[key] = (value, _descriptor(DOUBLE, f'plant {key}: theta/u = num/(s^2 + den) '
                                             '[1/s^2] (default from the model)', 0.0, 1e6))
        for name, (default, desc) in specs.items():
            self.declare_parameter(name, default, desc)
        self.cfg = loop_config(self._values())
        self.engine = VibrationEngine(self.cfg.plants, self.cfg.gains, self.cfg.dt,
                                      self._p('control_enabled'))
        self.selector = SwingLegSelector(self._p('swing_leg'))
        self.ref, self.hips = np.zeros(2), None
        self.decimation = max(1, int(round(self._p('rate') / self._p('publish_rate'))))
        self.bad_messages, self.skipped_steps = 0, 0
        self.t0_ns, self.k_done, self.last_js_ns = None, 0, None
        self.lateness, self.compute, self.batch = (deque(maxlen=STATS_LEN) for _ in range(3))
        self.pub_state = self.create_publisher(JointState, registry.VIBRATION_STATE, STREAM_QOS)
        self.pub_open = self.create_publisher(JointState, registry.VIBRATION_OPEN_LOOP, STREAM_QOS)
        self.create_subscription(JointState, registry.JOINT_STATES, self._on_joint_states,
                                 STREAM_QOS)
        self.create_service(InjectDisturbance, registry.INJECT_DISTURBANCE,
                            self._on_inject, qos_profile=SERVICE_QOS)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_timer(self.decimation * self.cfg.dt, self._on_tick)

    def _p(self, name):
        return self.get_parameter(name).value

    def _values(self, overrides=None):
        values = {k: self._p(k) for k in DESIGN_KEYS}
        values.update(overrides or {})
        return values

    def _on_set_parameters(self, params):
        new = {p.name: p.value for p in params}
        if new.get('swing_leg', 'auto') not in SWING_MODES:
            return SetParametersResult(successful=False,
                                       reason=f'swing_leg must be one of {SWING_MODES}')
        try:
            cfg = loop_config(self._values({k: v for k, v in new.items() if k in DESIGN_KEYS}))
        except (DesignError, TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.cfg = cfg
        self.engine.configure(cfg.plants, cfg.gains, cfg.dt,
                              new.get('control_enabled', self._p('control_enabled')))
        if 'swing_leg' in new:
            old = self.selector.leg
            self.selector = SwingLegSelector(new['swing_leg'], initial=old)
            if self.selector.leg != old:                 # the new swing leg starts at rest
                self.ref = self.hips[self.selector.leg] if self.hips else np.zeros(2)
                self.engine.reset(self.ref)
        return SetParametersResult(successful=True)

    def _on_joint_states(self, msg):
        now = self.get_clock().now().nanoseconds
        try:
            hips = hip_angles(list(msg.name), list(msg.position), self.hip_names)
        except (ValueError, TypeError) as exc:
            self.bad_messages += 1
            self.get_logger().warn(f'skipping bad /joint_states ({self.bad_messages}): {exc}',
                                   throttle_duration_sec=5.0)
            return
        first, leg = self.last_js_ns is None, self.selector.leg
        dt = 0.0 if first else (now - self.last_js_ns) * 1e-9
        self.last_js_ns = now
        if self.selector.update(hips, dt) != leg or first:
            self.engine.reset(hips[self.selector.leg])   # the new swing leg starts at rest
        self.ref, self.hips = hips[self.selector.leg], hips

    def _on_inject(self, request, response):
        try:
            self.engine.inject(request.axis, request.kind, float(request.magnitude))
        except ValueError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.success = True
        response.message = f'{request.kind} {request.magnitude:g} on {request.axis or "both"}'
        return response

    def _on_tick(self):
        now = self.get_clock().now().nanoseconds
        if self.t0_ns is None or now < self.t0_ns + self.k_done * self.cfg.dt * 1e9 - 1e8:
            self.t0_ns, self.k_done = now, 0          # first tick, or the clock jumped back
        due = int((now - self.t0_ns) * 1e-9 / self.cfg.dt + 1e-6)
        n = due - self.k_done
        limit = int(round(1.0 / self.cfg.dt))         # at most 1 s of catch-up per tick
        if n > limit:
            self.skipped_steps += n - limit
            self.k_done, n = due - limit, limit
        if n <= 0:
            return
        start = time.perf_counter()
        states = self.engine.advance(n, self.ref)
        k = self.k_done + 1 + np.arange(n)
        self.k_done = due
        self.compute.append((time.perf_counter() - start) / n)
        self.lateness.append((now - self.t0_ns) * 1e-9 - due * self.cfg.dt)   # newest step
        self.batch.append(n)
        names = list(self.hip_names[self.selector.leg])
        for i in np.nonzero(k % self.decimation == 0)[0]:
            stamp = Time(nanoseconds=self.t0_ns + int(round(k[i] * self.cfg.dt * 1e9)),
                         clock_type=self.get_clock().clock_type).to_msg()
            for pub, rows in ((self.pub_state, slice(0, 2)), (self.pub_open, slice(2, 4))):
                msg = JointState(name=names, position=states[i, rows, THETA].tolist(),
                                 velocity=states[i, rows, OMEGA].tolist())
                msg.header.stamp = stamp
                pub.publish(msg)

    def loop_stats(self):
        """One line: steps, simulated span, lag of the newest step, batch and compute per step."""
        late, comp = np.array(self.lateness or [0.0]), np.array(self.compute or [0.0])
        pct = np.percentile
        return (f'loop stats: steps={self.engine.steps} sim_s={self.k_done * self.cfg.dt:.3f} '
                f'ticks={len(late)} skipped={self.skipped_steps} bad_msgs={self.bad_messages} '
                f'batch_max={max(self.batch or [0])} '
                f'lag_ms_p50={1e3 * pct(late, 50):.3f} lag_ms_p99={1e3 * pct(late, 99):.3f} '
                f'step_us_p50={1e6 * pct(comp, 50):.2f} step_us_p99={1e6 * pct(comp, 99):.2f}')

    def destroy_node(self):
        """Log the loop statistics, then destroy."""
        # run_node destroys the node before it shuts the context down; destroyed after a
        # shutdown (by someone else), the node's logger would also try /rosout ("Failed to
        # publish log message to rosout"): a logger of no node only prints.
        logger = self.get_logger() if self.context.ok() else \
            rclpy.logging.get_logger(f'{self.get_name()}.shutdown')
        logger.info(self.loop_stats())
        return super().destroy_node()


def main(args=None, placeholder=None):
    """Console script ``vibration_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(VibrationNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
