"""The recorder node over DDS: every message received is in the bag, plans latched, SIGINT."""

import json
import signal
import subprocess
import sys
import time

from hubo_bringup.bag import make_typestore, read_messages, salvage_messages
from hubo_common.ros import PLAN_QOS, STREAM_QOS
from hubo_common.testing import child_env, client_node, wait_for
from hubo_description import registry
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
import yaml

N_MESSAGES = 300
WARM_UP = 'warm-up'   # header.frame_id of the messages sent until the recorder receives one


def flushed_joint_states(mcap):
    """(frame_id, stamp.sec) of each /joint_states message in the flushed part of ``mcap``."""
    try:
        channels, messages = salvage_messages(mcap)
    except (OSError, ValueError):   # not created yet, or its header not written yet
        return []
    store = make_typestore()
    ids = {cid for cid, (topic, _, _) in channels.items() if topic == registry.JOINT_STATES}
    msgs = (store.deserialize_cdr(data, 'sensor_msgs/msg/JointState')
            for cid, _, data in messages if cid in ids)
    return [(m.header.frame_id, m.header.stamp.sec) for m in msgs]


@pytest.fixture
def ros():
    with client_node('recorder_test') as (node, executor):
        yield node, executor


def test_records_every_message_and_closes_on_sigint(ros, tmp_path):
    node, executor = ros
    bag = tmp_path / 'bag'
    names = [f'j{k}' for k in range(12)]
    plan_pub = node.create_publisher(JointTrajectory, registry.TRAJECTORY, PLAN_QOS)
    plan = JointTrajectory(joint_names=names, points=[JointTrajectoryPoint(
        positions=[0.25] * 12)])
    plan_pub.publish(plan)              # before the recorder exists: latched
    js_pub = node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)
    status = {}
    node.create_subscription(String, registry.RECORDER_STATUS,
                             lambda m: status.update(json.loads(m.data)), 10)
    proc = subprocess.Popen(
        [sys.executable, '-m', 'hubo_bringup.recorder', '--ros-args', '-p',
         f'bag_path:={bag}', '-p', 'flush_period:=0.2'],
        env=child_env('hubo_bringup.recorder'), stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    try:
        spin = lambda: executor.spin_once(timeout_sec=0.05)  # noqa: E731
        recorded = lambda: status.get('counts', {}).get(registry.JOINT_STATES, 0)  # noqa: E731
        assert wait_for(lambda: js_pub.get_subscription_count() > 0, 20.0, spin)
        assert wait_for(lambda: status.get('counts', {}).get(registry.TRAJECTORY) == 1, 20.0,
                        spin), status
        # The count above is this side's view of the match; the recorder's reader may match
        # this writer later (and skip what was sent before). Warm-up messages until the
        # recorder has received one: from then on it gets every message.
        warm = 0
        deadline = time.monotonic() + 20.0
        while recorded() == 0 and time.monotonic() < deadline:
            msg = JointState(name=names, position=[0.0] * 12)
            msg.header.frame_id, msg.header.stamp.sec = WARM_UP, warm
            js_pub.publish(msg)
            warm += 1
            wait_for(lambda: recorded() > 0, 0.2, spin)
        assert recorded() > 0, status
        for k in range(N_MESSAGES):
            msg = JointState(name=names, position=[k * 1e-3] * 12)
            msg.header.stamp.sec = 100 + k
            js_pub.publish(msg)
            if k % 50 == 0:
                spin()
        # Flushed while running: the MCAP file holds the messages before the bag is closed
        # (the last one there means all are: one writer, reliable, in order).
        mcap = bag / 'bag.mcap'
        assert wait_for(lambda: ('', 100 + N_MESSAGES - 1) in flushed_joint_states(mcap), 20.0,
                        spin, period=0.1), status
        n_warm = sum(1 for frame, _ in flushed_joint_states(mcap) if frame == WARM_UP)
        assert wait_for(lambda: recorded() == n_warm + N_MESSAGES, 20.0, spin), status
        assert not (bag / 'metadata.yaml').exists()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=15.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, out
    assert f'bag: {n_warm + N_MESSAGES + 1} messages' in out
    assert any(line.split() == [registry.JOINT_STATES, str(n_warm + N_MESSAGES)]
               for line in out.splitlines())
    msgs = [(topic, m) for topic, _, m in read_messages(bag)]
    js = [m for topic, m in msgs if topic == registry.JOINT_STATES]
    # Every warm-up message from the first one received on, then every message.
    assert [m.header.stamp.sec for m in js if m.header.frame_id == WARM_UP] == \
        list(range(warm - n_warm, warm))
    js = [m for m in js if m.header.frame_id != WARM_UP]
    assert [m.header.stamp.sec for m in js] == [100 + k for k in range(N_MESSAGES)]
    assert js[-1].position[3] == pytest.approx((N_MESSAGES - 1) * 1e-3, abs=0.0)
    plans = [m for topic, m in msgs if topic == registry.TRAJECTORY]
    assert len(plans) == 1 and plans[0].points[0].positions[0] == 0.25
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    topics = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    offered = topics[registry.TRAJECTORY]['topic_metadata']['offered_qos_profiles'][0]
    assert offered['durability'] == 'transient_local' and offered['reliability'] == 'reliable'
    assert topics[registry.JOINT_STATES]['message_count'] == n_warm + N_MESSAGES


def test_an_existing_bag_is_kept_and_the_next_free_path_used(tmp_path):
    # What a recorder restarted after a crash finds: its own unfinished bag.
    (tmp_path / 'bag').mkdir()
    (tmp_path / 'bag_1').mkdir()
    proc = subprocess.Popen(
        [sys.executable, '-m', 'hubo_bringup.recorder', '--ros-args', '-p',
         f'bag_path:={tmp_path / "bag"}'], env=child_env('hubo_bringup.recorder'),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not (tmp_path / 'bag_2').exists():
            time.sleep(0.1)
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30.0)
    assert proc.returncode == 0, out
    assert f'recording to {tmp_path / "bag_2"}' in out
    assert (tmp_path / 'bag_2' / 'metadata.yaml').is_file()
    assert not any((tmp_path / 'bag').iterdir())
