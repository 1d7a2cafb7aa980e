"""
System test: the suite as a user runs it, recorded, read back, checked, turned into a report.

``hubo-bringup --motion walk --duration 6 --record BAG`` (real nodes, separate processes), then:
every topic of the suite has messages of the right type; the recorded torques equal the dynamics
core (``hubo_dynamics.robot``) for the recorded joint states (accelerations from the recorded
plan, matched by ``hubo_dynamics.plan``); the plan torque profiles equal it exactly;
``hubo-report`` writes non-empty figures.
"""

import subprocess
import sys

from hubo_bringup.testing import EntryScriptRun as Run
from hubo_description import registry
import numpy as np
import pytest
from suite_run import domain, missing_nodes

MISSING = missing_nodes()
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f'node modules missing: {MISSING}')

EXPECTED_TYPES = {
    registry.JOINT_STATES: 'sensor_msgs/msg/JointState',
    registry.TRAJECTORY: 'trajectory_msgs/msg/JointTrajectory',
    registry.TRAJECTORY_TORQUES: 'trajectory_msgs/msg/JointTrajectory',
    registry.JOINT_TORQUES: 'sensor_msgs/msg/JointState',
    registry.VIBRATION_STATE: 'sensor_msgs/msg/JointState',
    registry.VIBRATION_OPEN_LOOP: 'sensor_msgs/msg/JointState',
    registry.BRINGUP_MOTION: 'std_msgs/msg/String',
}
TORQUE_TOL = 1e-9         # [N m] recorded torque vs the core for the same sample
PLAN_TORQUE_TOL = 1e-9    # [N m] plan torque profile vs the core (same inputs, exact)
MATCH_TIME_TOL = 1e-6     # [s] plan time of a sample: the node's match vs this test's


def stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


@pytest.fixture(scope='module')
def walk_run(tmp_path_factory):
    """One 6 s walk, recorded; returns (bag path, output text, exit code)."""
    bag = tmp_path_factory.mktemp('system') / 'bag'
    run = Run('--motion', 'walk', '--duration', '6', '--record', str(bag), '--domain-id',
              str(domain(17)))
    try:
        code = run.wait(timeout=120.0)
    finally:
        run.stop()
    return bag, run.text, code


@pytest.fixture(scope='module')
def messages(walk_run):
    from hubo_bringup.bag import read_messages
    bag, _, _ = walk_run
    out = {}
    for topic, t, msg in read_messages(bag):
        out.setdefault(topic, []).append((t, msg))
    return out


def test_entry_script_runs_and_stops_by_itself(walk_run):
    bag, text, code = walk_run
    assert code == 0, text
    status = [line for line in text.splitlines() if 'ready in' in line]
    assert len(status) == 1, text
    for part in ('hubo_kinematics (pid', 'hubo_trajectory (pid', 'hubo_dynamics (pid',
                 'hubo_vibration (pid', 'hubo_recorder (pid', f'recording to {bag}',
                 'playing walk (looping) for 6 s'):
        assert part in status[0]
    assert 'done playing' in text and 'failed' not in text
    assert (bag / 'metadata.yaml').is_file()


def test_every_topic_recorded_with_its_type(walk_run):
    from hubo_bringup.bag import bag_summary
    topics, storage, version = bag_summary(walk_run[0])
    assert (storage, version) == ('mcap', 9)
    for topic, msgtype in EXPECTED_TYPES.items():
        assert topic in topics, topics
        assert topics[topic][0] == msgtype
        assert topics[topic][1] > 0, topic
    assert topics[registry.JOINT_STATES][1] > 6 * 200 * 0.5     # 200 Hz for the 6 s (loaded VM)


def test_joint_states_carry_the_suite_joints(messages):
    from hubo_description.model import load_model
    names = list(load_model().joint_names)
    for _, msg in messages[registry.JOINT_STATES][::50]:
        assert list(msg.name) == names and len(msg.position) == 12
    motions = [m.data for _, m in messages[registry.BRINGUP_MOTION]]
    assert motions == ['walk']


def test_recorded_torques_match_the_dynamics_core(walk_run):
    """Replay the bag in receive order through the core: Plan.match for qdd, then rnea."""
    from hubo_bringup.bag import read_messages
    from hubo_description.model import load_model
    from hubo_dynamics.plan import Plan
    from hubo_dynamics.robot import rnea_robot
    model = load_model()
    plan, errors, unmatched = None, [], 0
    for topic, _, msg in read_messages(walk_run[0], topics={registry.TRAJECTORY,
                                                            registry.JOINT_TORQUES}):
        if topic == registry.TRAJECTORY:
            plan = Plan([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9
                         for p in msg.points], [p.positions for p in msg.points],
                        [p.velocities for p in msg.points], [p.accelerations for p in msg.points])
            continue
        assert list(msg.name) == list(model.joint_names)
        if plan is None:
            continue
        q, qd = np.asarray(msg.position), np.asarray(msg.velocity)
        t, qdd = plan.match(q, qd, stamp(msg))
        if t is None:
            unmatched += 1
            continue
        # The node finds the plan time by Gauss-Newton too; its result may differ from this
        # replay's by a fraction of a microsecond. Accept the torque of any plan time within
        # MATCH_TIME_TOL of ours: between the torques at t -/+ MATCH_TIME_TOL (tau is linear in
        # t over such a short interval), to TORQUE_TOL.
        _, _, qdd_around = plan.state([t - MATCH_TIME_TOL, t + MATCH_TIME_TOL])
        tau = rnea_robot(model, np.vstack([q, q]), np.vstack([qd, qd]), qdd_around)
        lo, hi = tau.min(axis=0) - TORQUE_TOL, tau.max(axis=0) + TORQUE_TOL
        effort = np.asarray(msg.effort)
        errors.append(float(np.max(np.maximum(lo - effort, effort - hi).clip(min=0.0))))
    errors = np.array(errors)
    assert len(errors) > 500, (len(errors), unmatched)
    # A few samples at a plan switch (the node and this replay may see the new plan one sample
    # apart) differ; every other torque equals the core's to TORQUE_TOL.
    assert np.mean(errors == 0.0) >= 0.98, np.sort(errors)[-20:]
    assert unmatched <= 0.02 * len(errors)


def test_plan_torque_profiles_match_the_core_exactly(messages):
    from hubo_description.model import load_model
    from hubo_dynamics.robot import rnea_robot
    model = load_model()
    assert messages[registry.TRAJECTORY_TORQUES]
    for _, msg in messages[registry.TRAJECTORY_TORQUES]:
        q, qd, qdd, eff = (np.array([getattr(p, f) for p in msg.points]) for f in
                           ('positions', 'velocities', 'accelerations', 'effort'))
        tau = rnea_robot(model, q, qd, qdd)
        assert np.max(np.abs(tau - eff)) <= PLAN_TORQUE_TOL


def test_vibration_streams_name_the_swing_hip(messages):
    for topic in (registry.VIBRATION_STATE, registry.VIBRATION_OPEN_LOOP):
        names = {n for _, m in messages[topic] for n in m.name}
        assert names and all(n.endswith(('hip_roll', 'hip_pitch')) for n in names), names


def test_report_figures_exist_and_are_not_empty(walk_run, tmp_path):
    bag = walk_run[0]
    out = tmp_path / 'report'
    proc = subprocess.run([sys.executable, '-m', 'hubo_bringup.report', str(bag), '-o',
                           str(out)], capture_output=True, text=True, timeout=180.0)
    assert proc.returncode == 0, proc.stderr
    index = (out / 'index.md').read_text()
    expected = ['joint_angles.png', 'foot_positions.png', 'walk_poses.png', 'vibration.png',
                'workspace.png', 'ik_demo.png']
    torques = sorted(p.name for p in out.glob('torques_*_walk.png'))
    assert torques, index
    for name in expected + torques:
        png = out / name
        assert png.is_file() and png.stat().st_size > 10_000, name
        assert png.read_bytes()[:4] == b'\x89PNG'
        assert f'({name})' in index
    assert 'not drawn' not in index, index
    assert (out / 'index.html').is_file()
