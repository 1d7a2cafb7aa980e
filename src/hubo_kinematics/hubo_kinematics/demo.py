"""
The report's IK demonstration (section C, Fig. 5), computed: pure numpy, no plot.

The right foot starts at :data:`IK_START_DH` (reached by the robust solver) and the report's
open-loop pinv(J) scheme (``method='paper'``) moves it towards :data:`IK_TARGET_DH` on a straight
line; the joint path and the foot path it gives are what Fig. 5 shows.
"""

from typing import NamedTuple

from hubo_description import registry
import numpy as np

from .ik import IKResult, solve_ik
from .kinematics import foot_position

IK_DEMO_LEG = registry.LEG_RIGHT
IK_START_DH = (-0.125, 0.23, -1.21)     # [m] in dh_base, report section C, Fig. 5
IK_TARGET_DH = (-0.5, -0.6, -0.5)       # [m] in dh_base


class IKDemo(NamedTuple):
    """
    The demonstration's result.

    Fields:
        leg: the leg moved.
        start, target: the straight line's end points (3,) [m] in dh_base.
        start_q: joint angles (6,) [rad] at ``start`` (robust IK), the paper scheme's seed.
        result: the paper scheme's IKResult (joint path (K, 6) [rad] over ``result.time`` [s]).
        foot_path: foot positions (K, 3) [m] in dh_base along the joint path (FK).
    """

    leg: str
    start: tuple
    target: tuple
    start_q: np.ndarray
    result: IKResult
    foot_path: np.ndarray


def ik_demo(model=None):
    """Run the IK demonstration with ``model`` (default :func:`load_model`); return an IKDemo."""
    start = solve_ik(IK_DEMO_LEG, np.array(IK_START_DH), model=model)
    result = solve_ik(IK_DEMO_LEG, np.array(IK_TARGET_DH), seed=start.q, method='paper',
                      model=model)
    return IKDemo(IK_DEMO_LEG, IK_START_DH, IK_TARGET_DH, start.q, result,
                  foot_position(IK_DEMO_LEG, result.path, model))
