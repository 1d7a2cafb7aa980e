"""
The report's IK demonstration (section C, Fig. 5), computed: pure numpy, no plot.

The right leg starts at a joint configuration, by default :data:`IK_START_Q_DEG`, whose foot is
the report's start point :data:`IK_START_DH` to the report's 2 decimals, and the report's
open-loop pinv(J) scheme (``method='paper'``) moves the foot from there towards
:data:`IK_TARGET_DH` on a straight line; the joint path and the foot path it gives are what
Fig. 5 shows. The report gives the start point, not the configuration, and the scheme is open
loop, so its end error depends on the configuration chosen: with the default 1.059 mm, the
ankle pitch ending at -119.4 deg; from the robust solver's answer for the start point
(:func:`robust_start_q`) 1.144 mm, the hip pitch ending at -104.9 deg (both limits -90 deg).
"""

from typing import NamedTuple

from hubo_description import registry
import numpy as np

from .ik import IKResult, solve_ik
from .kinematics import foot_position

IK_DEMO_LEG = registry.LEG_RIGHT
IK_START_DH = (-0.125, 0.23, -1.21)     # [m] in dh_base, report section C, Fig. 5
IK_TARGET_DH = (-0.5, -0.6, -0.5)       # [m] in dh_base
IK_START_Q_DEG = (0.0, 0.0, 0.0, 30.0, -30.0, 0.0)
"""The demonstration's default start configuration [deg]: its foot is IK_START_DH to 5 mm."""


class IKDemo(NamedTuple):
    """
    The demonstration's result.

    Fields:
        leg: the leg moved.
        start, target: the straight line's end points (3,) [m] in dh_base; ``start`` is the
            foot of ``start_q``.
        start_q: joint angles (6,) [rad] the paper scheme starts from.
        result: the paper scheme's IKResult (joint path (K, 6) [rad] over ``result.time`` [s]).
        foot_path: foot positions (K, 3) [m] in dh_base along the joint path (FK).
    """

    leg: str
    start: tuple
    target: tuple
    start_q: np.ndarray
    result: IKResult
    foot_path: np.ndarray


def robust_start_q(model=None):
    """Return the robust solver's joint angles (6,) [rad] for the report's start point."""
    return solve_ik(IK_DEMO_LEG, np.array(IK_START_DH), model=model).q


def ik_demo(model=None, start_q=None):
    """
    Run the IK demonstration; return an IKDemo.

    ``model``: default :func:`load_model`. ``start_q``: the start configuration (6,) [rad]
    (None: :data:`IK_START_Q_DEG`); the straight line starts at its foot.
    """
    start_q = np.radians(IK_START_Q_DEG) if start_q is None else np.asarray(start_q, float)
    start = tuple(float(x) for x in foot_position(IK_DEMO_LEG, start_q, model))
    result = solve_ik(IK_DEMO_LEG, np.array(IK_TARGET_DH), seed=start_q, method='paper',
                      model=model)
    return IKDemo(IK_DEMO_LEG, start, IK_TARGET_DH, result.path[0], result,
                  foot_position(IK_DEMO_LEG, result.path, model))
