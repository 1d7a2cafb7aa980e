"""
Exceptions of the kinematics core (pure Python, no ROS).

All derive from :class:`KinematicsError`. ``InvalidRequest`` is also a ``ValueError`` so that
callers that already catch ``ValueError`` for bad input keep working.
"""


class KinematicsError(Exception):
    """Base class of every error raised by the kinematics core."""


class InvalidRequest(KinematicsError, ValueError):
    """The request itself is malformed: unknown leg or frame, wrong shape, NaN/inf, bad seed."""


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


class IKTimeout(UnreachableTarget):
    """The time budget ran out before the solver met the tolerance (target may be reachable)."""
