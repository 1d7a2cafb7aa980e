"""Serialized-message helpers of hubo_common.ros against an independent CDR codec (rosbags)."""

from hubo_common.cdr import header_stamp, restamped
from hubo_common.ros import joint_trajectory_bytes
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint


def _random_trajectory(rng):
    msg = JointTrajectory(joint_names=['j' * int(rng.integers(0, 9))
                                       for _ in range(int(rng.integers(0, 5)))])
    msg.header.frame_id = 'f' * int(rng.integers(0, 7))
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(rng.integers(0, 2 ** 31)), 7

    def values(most):
        return rng.normal(size=int(rng.integers(0, most))).tolist()
    msg.points = [JointTrajectoryPoint(positions=values(13), velocities=values(13),
                                       accelerations=values(3), effort=values(3))
                  for _ in range(int(rng.integers(0, 7)))]
    return msg


def test_joint_trajectory_bytes_are_the_exact_cdr_of_the_message():
    typesys = pytest.importorskip('rosbags.typesys')
    store = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    rng = np.random.default_rng(4)
    for _ in range(300):
        msg = _random_trajectory(rng)
        raw = joint_trajectory_bytes(msg)
        # rosbags reads it to the last byte and writes the same length back.
        theirs = store.deserialize_cdr(raw, 'trajectory_msgs/msg/JointTrajectory')
        assert len(store.serialize_cdr(theirs, 'trajectory_msgs/msg/JointTrajectory')) == len(raw)
        assert list(theirs.joint_names) == list(msg.joint_names)
        assert [p.positions.tolist() for p in theirs.points] == [
            list(p.positions) for p in msg.points]
        assert deserialize_message(raw, JointTrajectory) == msg


def test_restamped_changes_only_the_stamp():
    msg = _random_trajectory(np.random.default_rng(5))
    raw = joint_trajectory_bytes(msg)
    again = restamped(raw, 12, 345)
    assert header_stamp(again) == (12, 345) and len(again) == len(raw)
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    assert deserialize_message(again, JointTrajectory) == msg
