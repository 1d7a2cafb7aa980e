"""
Errors shared by the suite's cores (pure Python, no ROS): one class per kind of refusal.

``KinematicsError`` is the base of every error of the model, frames and kinematics
(:mod:`hubo_kinematics.exceptions` adds the solver's). ``InvalidRequest`` and ``PlanError`` are
also ``ValueError``, so callers that already catch ``ValueError`` for bad input keep working.
"""


class KinematicsError(Exception):
    """Base class of every error raised by the kinematics core."""


class InvalidRequest(KinematicsError, ValueError):
    """The request itself is malformed: unknown leg or frame, wrong shape, NaN/inf, bad seed."""


class PlanError(ValueError):
    """
    A plan cannot be made or used.

    Raised for a motion that cannot be planned as requested (bad parameter, limits, NaN,
    unreachable) and for a received plan whose arrays are malformed (shapes, times, NaN).
    """
