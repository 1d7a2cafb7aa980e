"""
ROS 2 node ``hubo_kinematics``: forward and inverse kinematics of the HUBO FX-1 legs as services.

Services:
    ``/hubo/compute_fk`` (hubo_interfaces/srv/ComputeFK): foot-tip pose and 3x6 position Jacobian
    (18 values, row-major, [m/rad]) in ``frame_id`` ('' = base_link, or dh_base).
    ``/hubo/solve_ik`` (hubo_interfaces/srv/SolveIK): joint positions for a foot-tip position,
    ``method`` '' (robust damped least squares, the default) or 'paper' (the report's open-loop
    scheme). ``success`` is true when the answer can be used: for the robust method, the target
    is reached within ``ik_tolerance`` inside the joint limits; for 'paper', the method ran
    (it is open loop by design): the message then states its honest ``position_error`` and
    whether its path leaves the joint limits. Failures (unknown leg or frame, wrong length,
    NaN/inf, seed outside the limits, target out of reach, timeout) answer ``success=false`` with
    a message saying what is wrong; for unreachable targets the best configuration found and its
    distance are returned too. The path is a JointTrajectory with the leg's six joint names
    (paper: t = k T/N; robust: solver iterates spread over ``path_duration``, a pseudo-time).

Topic: ``/robot_description`` (std_msgs/String, transient local): the URDF of the model
(:mod:`hubo_description.urdf`), for robot_state_publisher and RViz.

Parameters (:data:`hubo_kinematics.answers.SPECS`, validated; ranges in the descriptors):
``ik_tolerance`` [m], ``ik_timeout`` [s], ``ik_max_iterations``, ``paper_steps``,
``path_duration`` [s], ``rng_seed`` (each request uses a fresh generator with this seed, so equal
requests get equal answers).

Concurrency: one EventsExecutor thread, no callback groups. The solvers are CPU-bound pure Python:
under the GIL a multi-threaded executor would not serve two requests faster, and rclpy's
MultiThreadedExecutor adds latency (see PLATFORM_NOTES); concurrent clients are queued and each
request is bounded by its timeout (robust) or step count (paper). The EventsExecutor halves the
round-trip latency of the SingleThreadedExecutor here; it is spun with a finite timeout.

Per request, the shell does no numpy and no parameter lookups: :mod:`hubo_kinematics.answers`
fills the response in place from scalar code and the parameter values kept current by a callback
(``bench/load_services --single`` compares the round trips with a trivial service's and with the
same answers replayed by a server that computes nothing).
"""

from hubo_common.params import NodeParameters
from hubo_common.ros import DESCRIPTION_QOS, run_node, SERVICE_QOS
from hubo_description import registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_interfaces.srv import ComputeFK, SolveIK
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from std_msgs.msg import String

from .answers import fk_answer, frame_transforms, ik_answer, SPECS


class KinematicsNode(Node):
    """Thin shell: messages and parameters in, core calls, messages out."""

    def __init__(self, **kwargs):
        super().__init__(registry.NODE_KINEMATICS, **kwargs)
        self.model = load_model()
        # dh_base -> frame as floats, for the scalar per-request code (no numpy per call).
        self._frames = frame_transforms(self.model)
        # The values used per request, kept current by NodeParameters (no lookups per call).
        self._params = NodeParameters(self, SPECS).values
        self.create_service(ComputeFK, registry.COMPUTE_FK, self._guarded(self._compute_fk),
                            qos_profile=SERVICE_QOS)
        self.create_service(SolveIK, registry.SOLVE_IK, self._guarded(self._solve_ik),
                            qos_profile=SERVICE_QOS)
        # The URDF of the same model, latched, as robot_state_publisher publishes it.
        self._description = self.create_publisher(String, registry.ROBOT_DESCRIPTION,
                                                  DESCRIPTION_QOS)
        self._description.publish(String(data=robot_urdf(self.model)))
        self.get_logger().info('serving /hubo/compute_fk and /hubo/solve_ik; '
                               'publishing /robot_description')

    def _guarded(self, callback):
        """Wrap a service callback: an unexpected error answers success=false, never kills."""
        def wrapper(request, response):
            try:
                return callback(request, response)
            except Exception as exc:  # noqa: B902 - the node must never die on a request
                self.get_logger().error(f'internal error: {exc!r}')
                response.success, response.message = False, f'internal error: {exc!r}'
                return response
        return wrapper

    def _now_ns(self):
        return self.get_clock().now().nanoseconds

    def _compute_fk(self, request, response):
        return fk_answer(request, response, self.model, self._frames, self._now_ns)

    def _solve_ik(self, request, response):
        return ik_answer(request, response, self.model, self._frames, self._params)


def main(args=None, placeholder=None):
    """Console script ``kinematics_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(KinematicsNode, args=args, executor_factory=EventsExecutor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
