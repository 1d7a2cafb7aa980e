"""Bag writing/reading with rosbags (Jazzy format) and the report on a synthetic bag."""

import doctest
import importlib

from hubo_bringup import bag as bagmod
from hubo_bringup.bag import (bag_summary, BagWriter, make_typestore, qos, read_messages,
                              register_type)
from hubo_bringup.recording import Recording
from hubo_bringup.report import write_report
from hubo_bringup.segments import gait_plan, pose_boundaries, pose_transitions
from hubo_description import registry
from hubo_trajectory.motions import plan_motion
import numpy as np
import pytest
from synthetic import joint_state, names, write_bag
import yaml


@pytest.mark.parametrize('module', ['hubo_bringup.bag', 'hubo_bringup.supervisor',
                                    'hubo_bringup.suite', 'hubo_bringup.schedule',
                                    'hubo_bringup.segments', 'hubo_bringup.index',
                                    'hubo_bringup.main'])
def test_docstring_examples(module):
    result = doctest.testmod(importlib.import_module(module))
    assert result.failed == 0 and result.attempted > 0


def test_round_trip_values_types_and_metadata(tmp_path):
    path = tmp_path / 'bag'
    counts = write_bag(path, duration=1.0)
    topics, storage, version = bag_summary(path)
    assert storage == 'mcap' and version == 9
    assert {t: n for t, (_, n) in topics.items()} == counts
    assert topics[registry.JOINT_STATES][0] == 'sensor_msgs/msg/JointState'
    assert topics[registry.TRAJECTORY][0] == 'trajectory_msgs/msg/JointTrajectory'
    msgs = [(t, m) for topic, t, m in read_messages(path, topics={registry.JOINT_STATES})]
    assert len(msgs) == 100
    assert list(msgs[7][1].name) == names()
    assert msgs[7][1].header.stamp.nanosec == 70_000_000
    assert [t for t, _ in msgs] == sorted(t for t, _ in msgs)
    meta = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    assert meta['relative_file_paths'] == ['bag.mcap']
    by_topic = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    plan_qos = by_topic[registry.TRAJECTORY]['topic_metadata']['offered_qos_profiles']
    assert plan_qos[0]['durability'] == 'transient_local' and plan_qos[0]['depth'] == 1
    js = by_topic[registry.JOINT_STATES]['topic_metadata']
    assert js['offered_qos_profiles'][0]['durability'] == 'volatile'
    assert js['type_description_hash'].startswith('RIHS01_')
    assert meta['message_count'] == sum(counts.values())


def test_flush_puts_the_messages_on_disk_before_close(tmp_path):
    store = make_typestore()
    bag = BagWriter(tmp_path / 'b', store).create()
    mcap = tmp_path / 'b' / 'b.mcap'
    size0 = mcap.stat().st_size
    msg = joint_state(store, 1.0, names(), np.arange(12) * 0.01)
    raw = store.serialize_cdr(msg, 'sensor_msgs/msg/JointState')
    for k in range(50):
        bag.write(registry.JOINT_STATES, 'sensor_msgs/msg/JointState', raw, 10**9 + k)
    assert mcap.stat().st_size == size0          # rosbags keeps a chunk in memory ...
    bag.flush()
    assert mcap.stat().st_size > size0 + 50 * len(raw)  # ... flush writes it out
    assert bag.close() == {registry.JOINT_STATES: 50}
    assert len(list(read_messages(tmp_path / 'b'))) == 50


def test_custom_type_registered_from_msg_file(tmp_path):
    share = tmp_path / 'share'
    (share / 'my_pkg' / 'msg').mkdir(parents=True)
    (share / 'my_pkg' / 'msg' / 'Sample.msg').write_text(
        'std_msgs/Header header\nfloat64[] values\nmy_pkg/Tag tag\n')
    (share / 'my_pkg' / 'msg' / 'Tag.msg').write_text('string label\n')
    store = make_typestore()
    register_type(store, 'my_pkg/msg/Sample', [share])
    assert 'my_pkg/msg/Tag' in store.types
    Sample, Tag = store.types['my_pkg/msg/Sample'], store.types['my_pkg/msg/Tag']
    Header, Time = store.types['std_msgs/msg/Header'], store.types['builtin_interfaces/msg/Time']
    msg = Sample(Header(Time(2, 0), 'x'), np.array([1.5, 2.5]), Tag('walk'))
    with BagWriter(tmp_path / 'c', store) as bag:
        bag.write('/custom', 'my_pkg/msg/Sample', store.serialize_cdr(msg, 'my_pkg/msg/Sample'),
                  5)
    # A reader without the type learns it from the definition stored in the bag.
    (_, t, back), = read_messages(tmp_path / 'c', make_typestore())
    assert t == 5 and back.tag.label == 'walk' and back.values.tolist() == [1.5, 2.5]


def test_existing_bag_is_not_overwritten(tmp_path):
    write_bag(tmp_path / 'bag', duration=0.1)
    with pytest.raises(Exception, match='exists'):
        BagWriter(tmp_path / 'bag').create()


def test_qos_helper_depth_and_reliability():
    q = qos(reliable=False, depth=7, keep_all=True)
    assert (q.depth, q.reliability.name, q.history.name) == (7, 'BEST_EFFORT', 'KEEP_ALL')
    assert bagmod.BAG_VERSION == 9


def test_pose_boundaries_of_a_hold_and_two_segments():
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 2.5])
    v = np.array([[0.0], [0.2], [0.0], [0.0], [0.3], [0.0]])
    assert pose_boundaries(t, v) == [0.0, 1.0, 1.5, 2.5]


@pytest.mark.parametrize('loop', [False, True])
def test_pose_transitions_are_the_walk_body_without_its_entry_and_exit(loop):
    plan = plan_motion('walk', loop=loop)
    table = plan.tabulate(0.005)                             # as published on /hubo/trajectory
    recorded = [{'time': table.t, 'position': table.q, 'velocity': table.qd}]
    if loop:
        body = plan.body().tabulate(0.005)                   # the later passes' plans
        recorded.append({'time': body.t, 'position': body.q, 'velocity': body.qd})
    body_start = plan.starts[plan.loop_from] if not loop else 0.0
    bounds = plan.boundaries[plan.loop_from:plan.loop_from + 7] - plan.starts[plan.loop_from]
    expected = [(body_start + a, body_start + b) for a, b in zip(bounds[:-1], bounds[1:])]
    assert np.allclose(pose_transitions(gait_plan(recorded)), expected, atol=1e-9)
    assert np.allclose(pose_transitions(recorded[0])[-1][1], plan.boundaries[plan.loop_from + 6])


@pytest.mark.parametrize('events', [False, True])
def test_motion_windows_from_plans_or_events(tmp_path, events):
    path = tmp_path / 'bag'
    write_bag(path, duration=4.0, events=events)
    windows = Recording(path).motion_windows()
    assert [(w[0], round(w[1], 6), round(w[2], 2), len(w[3])) for w in windows] == \
        [('walk', 0.0, 2.0, 1), ('stand', 2.0, 3.99, 1)]


def test_report_on_a_synthetic_bag(tmp_path):
    path = tmp_path / 'bag'
    write_bag(path, duration=4.0)
    out = tmp_path / 'report'
    index = write_report(path, out)
    expected = ['joint_angles.png', 'foot_positions.png', 'torques_0_walk.png',
                'torques_1_stand.png', 'walk_poses.png', 'vibration.png', 'workspace.png',
                'ik_demo.png', 'zmp_footprints.png', 'loaded_torques_walk.png']
    text = index.read_text()
    for name in expected:
        png = out / name
        assert png.is_file() and png.stat().st_size > 10_000, name
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
        assert f'[{name}]({name})' in text
    assert 'Notes' not in text, text
    assert (out / 'index.html').read_text().count('<img') == len(expected)
    assert '| /joint_states | sensor_msgs/msg/JointState | 400 |' in text


def test_report_without_vibration_notes_it(tmp_path):
    store = make_typestore()
    with BagWriter(tmp_path / 'b', store) as bag:
        for k in range(20):
            msg = joint_state(store, 0.01 * k, names(), np.zeros(12), np.zeros(12))
            bag.write(registry.JOINT_STATES, 'sensor_msgs/msg/JointState',
                      store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'), 10**9 + k)
    index = write_report(tmp_path / 'b', tmp_path / 'r', direct=False)
    text = index.read_text()
    assert 'vibration: no data in the bag' in text
    assert (tmp_path / 'r' / 'joint_angles.png').stat().st_size > 10_000


def test_report_ik_start_option_is_checked_against_the_limits(tmp_path, capsys):
    from hubo_bringup.report import main
    path = tmp_path / 'bag'
    write_bag(path, duration=1.0)
    assert main([str(path), '--ik-start-deg', '0', '0', '0', '30', '-95', '0']) == 2
    assert capsys.readouterr().err.strip() == (
        'hubo-report: --ik-start-deg outside the joint limits: '
        'r_ankle_pitch -95 deg not in [-90.0, 90.0]')
    assert not (path / 'report').exists()                  # nothing written


def test_recover_the_flushed_part_of_an_unclosed_bag(tmp_path):
    import shutil

    from hubo_bringup.bag import recover_bag
    store = make_typestore()
    bag = BagWriter(tmp_path / 'live', store).create()
    raws = [store.serialize_cdr(joint_state(store, 0.01 * k, names(), np.full(12, k * 1e-3)),
                                'sensor_msgs/msg/JointState') for k in range(40)]
    for k, raw in enumerate(raws[:30]):
        bag.write(registry.JOINT_STATES, 'sensor_msgs/msg/JointState', raw, 10**9 + k)
    bag.flush()
    for k, raw in enumerate(raws[30:]):
        bag.write(registry.JOINT_STATES, 'sensor_msgs/msg/JointState', raw, 2 * 10**9 + k)
    # What a SIGKILL leaves: the files as they are on disk now (no summary, no metadata.yaml).
    shutil.copytree(tmp_path / 'live', tmp_path / 'killed')
    bag.close()
    assert not (tmp_path / 'killed' / 'metadata.yaml').exists()
    counts = recover_bag(tmp_path / 'killed', tmp_path / 'recovered')
    assert counts == {registry.JOINT_STATES: 30}
    back = [m for _, _, m in read_messages(tmp_path / 'recovered')]
    assert [float(m.position[0]) for m in back] == [k * 1e-3 for k in range(30)]
