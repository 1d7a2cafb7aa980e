"""Errors of the trajectory core: every refused request raises one of these, with a reason."""


from hubo_description.errors import PlanError

__all__ = ['JointLimitError', 'PlanError', 'UnknownMotion']


class UnknownMotion(PlanError):
    """The motion name is not one of the library's motions."""


class JointLimitError(PlanError):
    """A planned sample leaves the joint limits (the plan is refused, never clipped)."""
