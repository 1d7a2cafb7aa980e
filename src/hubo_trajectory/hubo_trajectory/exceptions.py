"""Errors of the trajectory core: every refused request raises one of these, with a reason."""


class PlanError(ValueError):
    """A motion cannot be planned as requested (bad parameter, limits, NaN, unreachable)."""


class UnknownMotion(PlanError):
    """The motion name is not one of the library's motions."""


class JointLimitError(PlanError):
    """A planned sample leaves the joint limits (the plan is refused, never clipped)."""
