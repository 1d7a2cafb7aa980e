"""The report's IK demonstration (Fig. 5): the paper scheme from the start to the target point."""

from hubo_kinematics.demo import ik_demo, IK_START_DH, IK_TARGET_DH
from hubo_kinematics.kinematics import foot_position
import numpy as np


def test_ik_demo_runs_the_paper_scheme_along_the_line():
    demo = ik_demo()
    res = demo.result
    assert (demo.leg, demo.start, demo.target) == ('right', IK_START_DH, IK_TARGET_DH)
    assert res.method == 'paper' and res.path.shape == (res.iterations + 1, 6)
    np.testing.assert_allclose(res.path[0], demo.start_q)
    np.testing.assert_allclose(demo.foot_path, foot_position('right', res.path))
    np.testing.assert_allclose(demo.foot_path[0], IK_START_DH, atol=1e-6)
    # Open loop: it ends near the target (README: 1.14 mm off), outside the hip-pitch limit.
    assert 1e-4 < res.position_error < 5e-3 and not res.within_limits
