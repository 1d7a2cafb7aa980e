"""
Exceptions of the kinematics core (pure Python, no ROS).

All derive from :class:`KinematicsError` (:mod:`hubo_description.errors`, with
``InvalidRequest``, which the model and frames raise too). An IK that runs out of time is not
an unreachable target: ``IKTimeout`` is a sibling of ``UnreachableTarget``, not a subclass.
"""

from hubo_description.errors import InvalidRequest, KinematicsError

__all__ = ['IKTimeout', 'InvalidRequest', 'KinematicsError', 'UnreachableTarget']


class UnreachableTarget(KinematicsError):
    """
    No in-limit configuration reaches the target within the tolerance.

    Fields:
        position_error: distance [m] between the target and the best foot position found.
        result: the best :class:`hubo_kinematics.ik.IKResult` found (or None).

    """

    def __init__(self, message, position_error=float('nan'), result=None):
        super().__init__(message)
        self.position_error = position_error
        self.result = result


class IKTimeout(KinematicsError):
    """
    The time budget ran out before the solver met the tolerance (the target may be reachable).

    Fields as :class:`UnreachableTarget`: ``position_error`` [m] and ``result`` (best found).
    """

    def __init__(self, message, position_error=float('nan'), result=None):
        super().__init__(message)
        self.position_error = position_error
        self.result = result
