"""hubo_common.cdr's JointState reader and writer against rosbags' CDR codec and rclpy's."""

from hubo_common.cdr import header, JointStateReader, JointStateWriter
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

TYPE = 'sensor_msgs/msg/JointState'


@pytest.fixture(scope='module')
def store():
    typesys = pytest.importorskip('rosbags.typesys')
    return typesys.get_typestore(typesys.Stores.ROS2_JAZZY)


def random_joint_state(rng, n_names=None):
    """Return a JointState with random names, frame id, stamp and arrays (lengths may differ)."""
    n = int(rng.integers(0, 14)) if n_names is None else n_names
    msg = JointState(name=['j' * int(rng.integers(0, 9)) + str(k) for k in range(n)])
    msg.header.frame_id = 'f' * int(rng.integers(0, 10))
    msg.header.stamp.sec = int(rng.integers(-2 ** 31, 2 ** 31))
    msg.header.stamp.nanosec = int(rng.integers(0, 10 ** 9))
    msg.position, msg.velocity, msg.effort = (rng.normal(size=int(rng.choice([0, n, 3]))).tolist()
                                              for _ in range(3))
    return msg


def rosbags_message(store, msg):
    JointStateType = store.types[TYPE]
    Header, Time = store.types['std_msgs/msg/Header'], store.types['builtin_interfaces/msg/Time']
    return JointStateType(
        header=Header(stamp=Time(sec=msg.header.stamp.sec, nanosec=msg.header.stamp.nanosec),
                      frame_id=msg.header.frame_id),
        name=list(msg.name), position=np.array(msg.position, dtype=float),
        velocity=np.array(msg.velocity, dtype=float), effort=np.array(msg.effort, dtype=float))


def written(msg):
    stamp = msg.header.stamp
    return JointStateWriter(msg.name)(header(stamp.sec, stamp.nanosec, msg.header.frame_id),
                                      msg.position, msg.velocity, msg.effort)


def assert_fields_equal(fields, msg):
    assert (fields.sec, fields.nanosec) == (msg.header.stamp.sec, msg.header.stamp.nanosec)
    assert fields.names == tuple(msg.name)
    for ours, theirs in ((fields.position, msg.position), (fields.velocity, msg.velocity),
                         (fields.effort, msg.effort)):
        assert ours.tolist() == list(theirs)


def test_written_bytes_are_exactly_the_cdr_of_the_message(store):
    rng = np.random.default_rng(1)
    for _ in range(500):
        msg = random_joint_state(rng)
        raw = written(msg)
        assert raw == store.serialize_cdr(rosbags_message(store, msg), TYPE)
        assert deserialize_message(raw, JointState) == msg


def test_what_rclpy_serializes_reads_back_field_for_field():
    rng = np.random.default_rng(2)
    read = JointStateReader()
    for _ in range(500):
        msg = random_joint_state(rng)
        fields = read(serialize_message(msg))   # with rmw's trailing estimate bytes
        assert_fields_equal(fields, msg)
        # The header bytes written back give the same message.
        again = JointStateWriter(fields.names)(fields.header, fields.position,
                                               fields.velocity, fields.effort)
        assert deserialize_message(again, JointState) == msg


def test_big_endian_messages_read_and_write_back_little_endian(store):
    rng = np.random.default_rng(3)
    read = JointStateReader()
    for _ in range(200):
        msg = random_joint_state(rng)
        raw = store.serialize_cdr(rosbags_message(store, msg), TYPE, little_endian=False)
        assert raw[1] == 0
        fields = read(raw)
        assert_fields_equal(fields, msg)
        assert JointStateWriter(fields.names)(fields.header, fields.position, fields.velocity,
                                              fields.effort) == written(msg)


def test_the_name_list_is_decoded_once_per_stream():
    rng = np.random.default_rng(4)
    read = JointStateReader()
    first = random_joint_state(rng, n_names=12)
    second = JointState(header=first.header, name=first.name, position=[1.0] * 12)
    a, b = read(serialize_message(first)), read(serialize_message(second))
    assert b.names is a.names and b.position.tolist() == [1.0] * 12
    other = JointState(name=first.name[:-1] + ['other'], position=[2.0] * 12)
    c = read(serialize_message(other))
    assert c.names == tuple(other.name) and c.position.tolist() == [2.0] * 12


def test_padding_bytes_do_not_defeat_the_name_cache():
    # Fast CDR leaves padding uncleared: rclpy's bytes for the same names differ there.
    read = JointStateReader()
    clean = written(JointState(name=['a', 'b'], position=[1.0, 2.0]))
    run = b'a\0\0\0\x02\0\0\0b\0'
    assert clean.count(run) == 1
    dirty = clean.replace(run, b'a\0\xab\xcd\x02\0\0\0b\0')
    first, second = read(clean), read(dirty)
    assert second.names is first.names == ('a', 'b')
    assert second.position.tolist() == [1.0, 2.0]


def test_a_truncated_or_malformed_message_raises_value_error():
    rng = np.random.default_rng(5)
    read = JointStateReader()
    for _ in range(30):
        raw = written(random_joint_state(rng))
        read(raw)                           # the names known: the cached path is tried too
        for cut in range(len(raw)):
            with pytest.raises(ValueError):
                read(raw[:cut])
    bad_text = written(JointState(name=['ab'])).replace(b'ab\0', b'\xff\xfe\0')
    with pytest.raises(ValueError):
        read(bad_text)
