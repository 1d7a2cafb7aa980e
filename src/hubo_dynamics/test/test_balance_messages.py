"""The balance messages' CDR bytes: rclpy reads them back as the same message objects."""

import doctest

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, Vector3
from hubo_common.ros import seconds_to_duration
from hubo_description import registry
from hubo_description.model import load_model
from hubo_dynamics import balance_messages
from hubo_dynamics.balance import balance_samples, support_polygon, world_path
from hubo_interfaces.msg import Balance, BalancePlan
from hubo_trajectory.motions import plan_motion
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header

MODEL = load_model()
SEC, NANOSEC = 1_797_000_000, 123_456_789


def _point(xyz):
    return Point(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def _vector(xyz):
    return Vector3(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def message(balance, k, header):
    """Build the reference: the message field by field as rclpy objects."""
    msg = Balance(header=header, com=_point(balance.com[k]), zmp=_point(balance.zmp[k]),
                  ground_height=float(balance.ground[k]), zmp_margin=float(balance.margin[k]),
                  left_contact=bool(balance.contact[k, 0]),
                  right_contact=bool(balance.contact[k, 1]),
                  left_sole=_point(balance.soles[k, 0]), right_sole=_point(balance.soles[k, 1]),
                  base_velocity=_vector(balance.base_velocity[k]),
                  base_acceleration=_vector(balance.base_acceleration[k]))
    msg.contact_wrench.force = _vector(balance.wrench[k, :3])
    msg.contact_wrench.torque = _vector(balance.wrench[k, 3:])
    msg.support_polygon = [Point(x=float(x), y=float(y), z=float(balance.ground[k]))
                           for x, y in support_polygon(MODEL, balance.soles[k],
                                                       balance.contact[k])]
    return msg


@pytest.fixture(scope='module')
def walk():
    sample = plan_motion(registry.MOTION_WALK, model=MODEL).tabulate(0.05)
    return sample.t, balance_samples(MODEL, sample.q, sample.qd, sample.qdd)


def test_docstring_examples():
    assert doctest.testmod(balance_messages).failed == 0


def _same(ours, reference):
    # rclpy leaves its padding bytes as they were in memory: compare what they say, and the size.
    back = deserialize_message(ours, type(reference))
    return back == reference and len(ours) == len(serialize_message(reference))


def test_balance_bytes_read_back_in_single_and_double_support(walk):
    _, balance = walk
    header = Header(stamp=Time(sec=SEC, nanosec=NANOSEC), frame_id=registry.FRAME_BASE_LINK)
    kinds = set()
    for k in range(len(balance.margin)):
        kinds.add(tuple(balance.contact[k].tolist()))
        assert _same(balance_messages.balance_bytes(balance, k, SEC, NANOSEC),
                     message(balance, k, header)), k
    assert kinds == {(True, True), (True, False), (False, True)}


def test_balance_plan_bytes_read_back(walk):
    times, balance = walk
    base_world = world_path(times, balance)[0]
    header = Header(stamp=Time(sec=SEC, nanosec=NANOSEC), frame_id=registry.FRAME_BASE_LINK)
    k = int(np.argmin(balance.margin))
    reference = BalancePlan(
        header=header, time_from_start=[seconds_to_duration(t, Duration) for t in times],
        samples=[message(balance, j, header) for j in range(len(times))],
        base_position=[_point(p) for p in base_world],
        min_zmp_margin=float(balance.margin[k]), min_zmp_margin_time=float(times[k]))
    assert _same(balance_messages.balance_plan_bytes(times, balance, base_world, SEC, NANOSEC),
                 reference)


def test_smallest_margin_skips_free_fall():
    class Margins:
        margin = np.array([np.nan, 0.2, -0.1, np.nan])

    assert balance_messages.smallest_margin(Margins) == 2
    Margins.margin = np.array([np.nan, np.nan])
    assert balance_messages.smallest_margin(Margins) == 0
