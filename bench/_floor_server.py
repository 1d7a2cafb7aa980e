"""
Floor services of ``bench/load_services --single``: the round trip of rclpy without kinematics.

One node, run as the kinematics node is run (``run_node``, an EventsExecutor), serving:

  /bench/trivial               std_srvs/Trigger, answered at once: the trivial service
  /bench/replay/compute_fk     ComputeFK, answered with one response made at start-up
  /bench/replay/solve_ik       SolveIK, the same

The replayed responses are the kinematics node's own answers
(``hubo_kinematics.answers.fk_answer`` and ``ik_answer``) to the bench's fixed requests
(``_service_load.single_requests``), so their round trip is the floor of these message types:
everything the real service costs except the kinematics (the request taken and converted, the
empty response rclpy builds for the callback, the answer converted and sent, the client
converting it back). Usage (the bench starts it): ``python -m _floor_server`` with ``bench/`` and
the source tree on PYTHONPATH.
"""

from _service_load import REPLAY_FK, REPLAY_IK, single_requests, TRIVIAL  # noqa: I100
from hubo_common.params import defaults
from hubo_common.ros import run_node, SERVICE_QOS
from hubo_description.model import load_model
from hubo_interfaces.srv import ComputeFK, SolveIK
from hubo_kinematics.answers import fk_answer, frame_transforms, ik_answer, SPECS
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from std_srvs.srv import Trigger


class FloorNode(Node):
    """The trivial service and the two replays."""

    def __init__(self, **kwargs):
        super().__init__('bench_floor', **kwargs)
        model = load_model()
        transforms = frame_transforms(model)
        params = defaults(SPECS)
        requests = single_requests()
        self.fk = fk_answer(requests['compute_fk'], ComputeFK.Response(), model, transforms,
                            lambda: 0)
        self.ik = ik_answer(requests['solve_ik'], SolveIK.Response(), model, transforms, params)
        self.create_service(Trigger, TRIVIAL, self._trivial, qos_profile=SERVICE_QOS)
        self.create_service(ComputeFK, REPLAY_FK, lambda request, response: self.fk,
                            qos_profile=SERVICE_QOS)
        self.create_service(SolveIK, REPLAY_IK, lambda request, response: self.ik,
                            qos_profile=SERVICE_QOS)

    @staticmethod
    def _trivial(request, response):
        response.success = True
        return response


def main():
    """Serve until SIGINT/SIGTERM."""
    run_node(FloorNode, executor_factory=EventsExecutor)


if __name__ == '__main__':
    main()
