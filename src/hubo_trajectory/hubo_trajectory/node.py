"""
ROS 2 node ``hubo_trajectory``: plays the motions of hubo_trajectory.motions (thin shell).

Publishes ``/joint_states`` (sensor_msgs/JointState: the 12 joint names, position [rad] and
velocity [rad/s], header.stamp = the sample time) at ``rate`` Hz, always: while a motion plays
the plan's state at the sample time; when idle (after a non-looping motion ends, or before any:
the zero stand pose) the held last pose with zero velocity. Sample times lie on a fixed grid
``origin + k / rate`` of the node's clock (ROS time: ``use_sim_time`` is honoured); each timer
tick publishes every grid sample due by then (hubo_common.timing): a late tick catches up, the
stream neither drifts nor loses samples (beyond 0.1 s of stall the oldest are dropped, with a
throttled warning). With use_sim_time nothing is published before the first /clock message; the
initial motion starts at the first tick with a running clock. The plan goes on /hubo/trajectory
(JointTrajectory, PLAN_QOS): points on a ``plan_dt`` grid plus every knot, ``header.stamp`` = its
start (maybe later than now); a looping motion republishes its looped part at each pass.

Service ``/hubo/play_motion`` (hubo_interfaces/srv/PlayMotion) switches motion with a blend from
the current state (hubo_trajectory.motions), or, while a walk loops, where its pass ends after its
exit (a foot stays on the ground; player.plan_request); a refused request (unknown motion, bad
speed, unreachable target, joint limits) answers success=false with the reason, changes nothing.
Parameters: see hubo_trajectory.settings.SPECS (validated on every change, hubo_common.params).
"""

import threading

from hubo_common.cdr import header, JointStateWriter, restamped
from hubo_common.params import NodeParameters
from hubo_common.ros import (joint_trajectory_bytes, PLAN_QOS, run_node, SERVICE_QOS,
                             stream_executor, STREAM_QOS)
from hubo_common.timing import NS_PER_S, SampleGrid
from hubo_description import registry
from hubo_description.model import load_model
from hubo_interfaces.srv import PlayMotion
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState as JointStateMsg
from trajectory_msgs.msg import JointTrajectory

from .exceptions import PlanError
from .messages import plan_message
from .motions import prepare_motions
from .player import plan_request, Player
from .settings import default_settings, motion_settings, SPECS

MAX_CATCH_UP_S = 0.1  # [s] a late tick publishes the samples it missed, up to this much


class TrajectoryNode(Node):
    """Timer-driven /joint_states publisher plus the /hubo/play_motion service."""

    def __init__(self, **kwargs):
        super().__init__(registry.NODE_TRAJECTORY, **kwargs)
        self.model = load_model()
        self.params = NodeParameters(self, SPECS, default_settings(), on_change=self._changed)
        self.state_pub = self.create_publisher(JointStateMsg, registry.JOINT_STATES, STREAM_QOS)
        self.plan_pub = self.create_publisher(JointTrajectory, registry.TRAJECTORY, PLAN_QOS)
        self.create_service(PlayMotion, registry.PLAY_MOTION, self._on_play_motion,
                            qos_profile=SERVICE_QOS)
        # The looped part of a looping motion, serialized once, republished restamped.
        self.player, self.body_raw = Player(len(self.model.joint_names)), None
        self.write = JointStateWriter(self.model.joint_names)  # bytes: cheaper at 1 kHz
        self.timer, self.grid, self.dropped = None, None, 0
        self._start_timer()
        self.initial = self.params.values['initial_motion']  # played at the first tick
        threading.Thread(target=prepare_motions, daemon=True,
                         args=(self.model, motion_settings(self.params.values))).start()

    def _start_timer(self):
        if self.timer is not None:
            self.destroy_timer(self.timer)
        rate = self.params.values['rate']
        self.timer = self.create_timer(1.0 / rate, self._on_timer)
        first_call = self.get_clock().now().nanoseconds + (self.timer.time_until_next_call() or 0)
        self.grid = SampleGrid(rate, first_call, max_catch_up=MAX_CATCH_UP_S * rate)

    def _changed(self, names):
        if 'rate' in names:
            self._start_timer()

    def play(self, motion, loop, speed):
        """Plan and start ``motion`` (player.plan_request); returns (ok, message, duration [s])."""
        now = self.get_clock().now()
        try:
            plan, t0, when = plan_request(self.player, motion, motion_settings(self.params.values),
                                          self.model, loop, speed, now.nanoseconds)
        except PlanError as exc:
            return False, str(exc), 0.0
        dt, stamp = self.params.values['plan_dt'], Time(nanoseconds=t0).to_msg()
        self.player.start(plan, t0, now.nanoseconds)
        self.plan_pub.publish(plan_message(plan, stamp, plan.tabulate(dt)))
        self.body_raw = joint_trajectory_bytes(plan_message(plan, stamp, plan.tabulate(
            dt, plan.loop_start))) if loop else None
        return True, (f'playing {motion} ({"loop, " if loop else ""}speed {speed:g}, '
                      f'{plan.duration:.3f} s, {len(plan.segments)} segments{when})'), \
            plan.duration

    def _on_play_motion(self, request, response):
        try:
            response.success, response.message, response.duration = self.play(
                request.motion, request.loop, request.speed)
        except Exception as exc:  # noqa: B902 - a bad request must never kill the node
            response.success, response.message, response.duration = False, repr(exc), 0.0
        if not response.success:
            self.get_logger().warn(f'play_motion refused: {response.message}')
        return response

    def _on_timer(self):
        try:
            self._tick()
        except Exception:  # noqa: B902 - see below
            # The suite's run loop stops between callbacks (hubo_common.ros.spin_until_shutdown),
            # so a signal never invalidates the context under this callback; a context shut down
            # by someone else (rclpy.shutdown from another thread) fails the publish: that is a
            # shutdown, and caught here, since an EventsExecutor logs an escaped one as FATAL.
            if self.context.ok():
                raise

    def _tick(self):
        now_ns = self.get_clock().now().nanoseconds
        if now_ns == 0:  # use_sim_time and no /clock yet: time has not started
            return
        if self.initial:  # first tick: the clock runs (also with use_sim_time)
            ok, message, _ = self.play(self.initial, False, 1.0)
            (self.get_logger().info if ok else self.get_logger().error)(message)
            self.initial = ''
            now_ns = self.get_clock().now().nanoseconds   # after the cold first plan (0.1-0.3 s)
        stamps, dropped = self.grid.due(now_ns)
        if dropped:
            self.dropped += dropped
            self.get_logger().warn(f'{self.dropped} samples dropped after stalls',
                                   throttle_duration_sec=5.0)
        for stamp_ns in stamps:
            pass_start = self.player.new_pass(stamp_ns)
            if pass_start is not None and self.body_raw is not None:
                # The same bytes each pass but the stamp (hubo_dynamics relies on it to skip
                # recomputing the plan's torques).
                self.plan_pub.publish(restamped(self.body_raw, *divmod(pass_start, NS_PER_S)))
            state = self.player.state_at(stamp_ns)
            self.state_pub.publish(self.write(header(*divmod(stamp_ns, NS_PER_S)), state.q,
                                              state.qd))


def main(args=None, placeholder=None):
    """Console script ``trajectory_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(TrajectoryNode, args=args, executor_factory=stream_executor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
