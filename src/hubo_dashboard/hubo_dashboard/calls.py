"""
The page's calls as service requests of the suite, and their answers as JSON objects.

Runs in the web server's threads: each call validates its payload (:mod:`hubo_dashboard.inputs`,
nothing is sent otherwise), sends the request with ``call_async`` and waits for the answer on
an event that the node's executor sets; a service that is not there or does not answer in
time gives ``ok: false`` with the reason. The answers say ``ok`` and the service's own
``message``, so that a refusal reads as the service words it.
"""

import math
import threading

from geometry_msgs.msg import PointStamped
from hubo_interfaces.srv import ComputeFK, InjectDisturbance, PlayMotion, SolveIK

from .inputs import disturbance_request, fk_request, ik_request, play_request

WAIT_FOR_SERVICE_S = 2.0


class SuiteCalls:
    """The page's ``fk``, ``ik``, ``play`` and ``disturb`` calls over the node's clients."""

    def __init__(self, clients, timeout):
        """``clients``: {'fk', 'ik', 'play', 'disturb'} -> rclpy Client; ``timeout`` [s]."""
        self.clients, self.timeout = clients, float(timeout)

    def _call(self, name, request):
        client = self.clients[name]
        if not client.wait_for_service(timeout_sec=WAIT_FOR_SERVICE_S):
            return None, f'{client.srv_name} is not available (is the suite running?)'
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(self.timeout):
            client.remove_pending_request(future)
            return None, f'{client.srv_name} did not answer within {self.timeout:g} s'
        return future.result(), None

    def fk(self, payload):
        """Foot pose of the FK panel's joints: position [m], quaternion (x, y, z, w)."""
        leg, q, frame = fk_request(payload)
        response, error = self._call('fk', ComputeFK.Request(leg=leg, joint_positions=q,
                                                             frame_id=frame))
        if error:
            return {'ok': False, 'message': error}
        pose = response.foot_pose
        p, o = pose.pose.position, pose.pose.orientation
        return {'ok': response.success, 'message': response.message,
                'frame': pose.header.frame_id, 'position': [p.x, p.y, p.z],
                'orientation': [o.x, o.y, o.z, o.w], 'jacobian': list(response.jacobian)}

    def ik(self, payload):
        """Joints [deg and rad] for the IK panel's target, its position error [m]."""
        leg, (x, y, z), frame, method = ik_request(payload)
        target = PointStamped()
        target.header.frame_id = frame
        target.point.x, target.point.y, target.point.z = x, y, z
        response, error = self._call('ik', SolveIK.Request(leg=leg, target=target,
                                                           method=method))
        if error:
            return {'ok': False, 'message': error}
        q = list(response.joint_positions)
        return {'ok': response.success, 'message': response.message, 'joints_rad': q,
                'joints_deg': [math.degrees(v) for v in q],
                'position_error': response.position_error}

    def play(self, payload):
        """Play a motion: ``/hubo/play_motion``'s answer and the pass duration [s]."""
        motion, loop, speed = play_request(payload)
        response, error = self._call('play', PlayMotion.Request(motion=motion, loop=loop,
                                                                speed=speed))
        if error:
            return {'ok': False, 'message': error}
        return {'ok': response.success, 'message': response.message,
                'duration': response.duration}

    def disturb(self, payload):
        """Disturb the hip vibration plant (``/hubo/vibration/inject_disturbance``)."""
        axis, kind, magnitude = disturbance_request(payload)
        response, error = self._call('disturb', InjectDisturbance.Request(
            axis=axis, kind=kind, magnitude=magnitude))
        if error:
            return {'ok': False, 'message': error}
        return {'ok': response.success, 'message': response.message}
