"""The report's IK demonstration (Fig. 5): the paper scheme from the start to the target point."""

from hubo_description.model import load_model
from hubo_kinematics.demo import (ik_demo, IK_START_DH, IK_START_Q_DEG, IK_TARGET_DH,
                                  robust_start_q)
from hubo_kinematics.kinematics import foot_position
import numpy as np
import pytest

MODEL = load_model()


def test_ik_demo_runs_the_paper_scheme_along_the_line():
    demo = ik_demo()
    res = demo.result
    assert (demo.leg, demo.target) == ('right', IK_TARGET_DH)
    assert res.method == 'paper' and res.path.shape == (res.iterations + 1, 6)
    np.testing.assert_allclose(res.path[0], demo.start_q)
    np.testing.assert_allclose(demo.foot_path, foot_position('right', res.path))
    np.testing.assert_allclose(demo.foot_path[0], demo.start, atol=1e-12)
    # Open loop: it ends near the target, not on it.
    assert 1e-4 < res.position_error < 5e-3


def test_the_default_start_is_a_configuration_whose_foot_is_the_report_start_point():
    demo = ik_demo()
    np.testing.assert_allclose(demo.start_q, np.radians(IK_START_Q_DEG), atol=1e-15)
    np.testing.assert_allclose(demo.start, IK_START_DH, atol=5e-3)    # the report's 2 decimals


def test_the_end_error_depends_on_the_start_configuration():
    """The README's two results: from the default start, and from the robust solver's."""
    lower, upper = (np.degrees(b) for b in (MODEL.leg('right').lower, MODEL.leg('right').upper))
    default = ik_demo()
    robust = ik_demo(start_q=robust_start_q())
    np.testing.assert_allclose(robust.start, IK_START_DH, atol=1e-6)
    assert default.result.position_error == pytest.approx(1.059e-3, abs=1e-6)
    assert robust.result.position_error == pytest.approx(1.144e-3, abs=1e-6)
    # Both end out of a limit: the ankle pitch from the default start, the hip pitch from the
    # robust one (joint order: hip yaw, roll, pitch, knee, ankle pitch, ankle roll).
    end_default, end_robust = (np.degrees(d.result.path[-1]) for d in (default, robust))
    assert end_default[4] == pytest.approx(-119.4, abs=0.05) and end_default[4] < lower[4]
    assert end_robust[2] == pytest.approx(-104.9, abs=0.05) and end_robust[2] < lower[2]
    assert not default.result.within_limits and not robust.result.within_limits
