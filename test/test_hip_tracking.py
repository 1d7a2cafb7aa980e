"""With control on, the swing hip deviates less from its command than open loop, every motion."""

from hubo_description import registry
from hubo_description.model import load_model
from hubo_trajectory.motions import plan_motion
from hubo_vibration.config import DEFAULTS, loop_config, plant_defaults
from hubo_vibration.reference import hip_joint_names
from hubo_vibration.tracking import deviation_summary, motion_deviations
import numpy as np
import pytest

MODEL = load_model()
CFG = loop_config({**DEFAULTS, **plant_defaults(MODEL)})     # the node's default design
HIPS = hip_joint_names(MODEL)


@pytest.mark.parametrize('motion', registry.MOTIONS)
def test_pd_tracks_better_than_the_open_loop(motion):
    assert DEFAULTS['feedforward'] == 'dynamic'
    plan = plan_motion(motion, model=MODEL)
    sample = plan.sample(np.arange(int(plan.duration / CFG.dt) + 1) * CFG.dt)
    with_pd, open_loop = (deviation_summary(d) for d in motion_deviations(
        CFG, plan.joint_names, sample.q, sample.qd, sample.qdd, HIPS))
    moving = open_loop['peak'] > 1e-9                      # axes the motion moves at all
    if motion == registry.MOTION_STAND:
        assert not moving.any()
        return
    assert moving.any()
    assert np.all(with_pd['rms'][moving] < open_loop['rms'][moving]), (with_pd, open_loop)
    assert np.all(with_pd['peak'][moving] < open_loop['peak'][moving]), (with_pd, open_loop)
