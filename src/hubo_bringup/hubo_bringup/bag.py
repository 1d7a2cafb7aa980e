"""
Writing and reading the suite's rosbag2 bags with ``rosbags`` (pure Python, no rclpy).

Bags are in the ROS 2 Jazzy format: metadata version 9, MCAP storage, CDR serialisation, message
definitions from the rosbags type store ``Stores.ROS2_JAZZY`` (plus any custom type registered
from its ``.msg`` file). The recorder receives raw CDR from DDS and writes it unchanged.

Writing is incremental: :meth:`BagWriter.flush` closes the pending MCAP chunk and flushes the
file, so a recorder killed with SIGKILL loses at most the messages since the last flush (the file
then has no summary section and no ``metadata.yaml``; a clean close writes both;
:func:`recover_bag` turns the flushed part of such a bag into a proper bag).

Example (round trip of one message)::

    >>> import tempfile, pathlib
    >>> store = make_typestore()
    >>> JointState = store.types['sensor_msgs/msg/JointState']
    >>> Header = store.types['std_msgs/msg/Header']
    >>> Time = store.types['builtin_interfaces/msg/Time']
    >>> import numpy as np
    >>> msg = JointState(Header(Time(1, 5), ''), ['a'], np.array([0.5]), np.array([]),
    ...                  np.array([]))
    >>> path = pathlib.Path(tempfile.mkdtemp()) / 'bag'
    >>> with BagWriter(path, store) as bag:
    ...     bag.write('/joint_states', 'sensor_msgs/msg/JointState',
    ...               store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'), 10**9)
    >>> [(t, float(m.position[0])) for _, t, m in read_messages(path, store)]
    [(1000000000, 0.5)]
"""

from pathlib import Path
import struct

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, \
    QosReliability, QosTime
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

BAG_VERSION = 9
MCAP_MAGIC = b'\x89MCAP0\r\n'
STORAGE = StoragePlugin.MCAP


def qos(reliable=True, transient_local=False, depth=10, keep_all=False):
    """
    Make a rosbags QoS profile (for ``offered_qos_profiles``); deadlines etc. left at default.

    >>> qos(transient_local=True, depth=1).durability.name
    'TRANSIENT_LOCAL'
    """
    zero = QosTime(0, 0)
    return Qos(
        history=QosHistory.KEEP_ALL if keep_all else QosHistory.KEEP_LAST,
        depth=int(depth),
        reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        durability=QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
        deadline=zero, lifespan=zero, liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=zero, avoid_ros_namespace_conventions=False)


def find_msg_file(msgtype, share_dirs=()):
    """Path of the ``.msg`` file of ``pkg/msg/Name`` in the given or the ament-index share dirs."""
    pkg, _, name = msgtype.split('/')
    candidates = [Path(d) / pkg / 'msg' / f'{name}.msg' for d in share_dirs]
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory(pkg)) / 'msg' / f'{name}.msg')
    except Exception:  # noqa: B902 - ament index missing or package unknown
        pass
    for path in candidates:
        if path.is_file():
            return path
    raise LookupError(f'no .msg file found for {msgtype}')


def register_type(store, msgtype, share_dirs=()):
    """Register ``msgtype`` (and its unknown field types) from its ``.msg`` file in ``store``."""
    if msgtype in store.types:
        return
    text = find_msg_file(msgtype, share_dirs).read_text()
    types = get_types_from_msg(text, msgtype)
    store.register(types)
    for _, fields in types.values():
        for _, desc in fields:
            for sub in _referenced_types(desc):
                register_type(store, sub, share_dirs)


def _referenced_types(desc):
    """Message type names referenced by a rosbags field description (recursively)."""
    kind, detail = desc
    if getattr(kind, 'name', '') == 'NAME':
        return [detail]
    if isinstance(detail, tuple) and detail and isinstance(detail[0], tuple):
        return _referenced_types(detail[0])
    return []


def make_typestore(custom_types=(), share_dirs=()):
    """Return the Jazzy type store with the given custom message types registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for msgtype in custom_types:
        register_type(store, msgtype, share_dirs)
    return store


class BagWriter:
    """Incremental rosbag2 writer (MCAP, version 9); connections are added on first use."""

    def __init__(self, path, typestore=None):
        self.path = Path(path)
        self.typestore = typestore or make_typestore()
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=STORAGE)
        self._connections = {}
        self.counts = {}
        self.is_open = False

    def create(self):
        """Create the bag directory and the MCAP file."""
        self._writer.open()
        self.is_open = True
        return self

    def __enter__(self):
        """Open the bag."""
        return self.create()

    def __exit__(self, *exc):
        """Close the bag (metadata and MCAP summary written)."""
        self.close()

    def has_topic(self, topic):
        """Tell whether ``topic`` has a connection in the bag already."""
        return topic in self._connections

    def add_topic(self, topic, msgtype, offered_qos=()):
        """Add the connection of ``topic`` (type from the type store, QoS for the metadata)."""
        if topic in self._connections:
            return self._connections[topic]
        if msgtype not in self.typestore.types:
            register_type(self.typestore, msgtype)
        conn = self._writer.add_connection(topic, msgtype, typestore=self.typestore,
                                           offered_qos_profiles=list(offered_qos))
        self._connections[topic] = conn
        self.counts[topic] = 0
        return conn

    def write(self, topic, msgtype, data, timestamp_ns, offered_qos=()):
        """Append one serialised (CDR) message received at ``timestamp_ns`` [ns since epoch]."""
        conn = self._connections.get(topic) or self.add_topic(topic, msgtype, offered_qos)
        self._writer.write(conn, int(timestamp_ns), bytes(data))
        self.counts[topic] += 1

    def flush(self):
        """Write the pending MCAP chunk to disk and flush the file."""
        storage = getattr(self._writer, 'storage', None)
        if storage is None:
            return
        chunk = getattr(storage, 'chunk', None)
        if chunk is not None and hasattr(storage, 'close_chunk') and chunk.msgs:
            storage.close_chunk()
        bio = getattr(storage, 'bio', None)
        if bio is not None:
            bio.flush()

    def close(self):
        """Close the bag: MCAP summary and ``metadata.yaml``. Return the counts per topic."""
        if self.is_open:
            self._writer.close()
            self.is_open = False
        return dict(self.counts)


def read_messages(path, typestore=None, topics=None):
    """Yield ``(topic, timestamp_ns, message)`` from a bag, in time order, deserialised."""
    store = typestore or make_typestore()
    with Reader(path) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn in conns:
            if conn.msgtype not in store.types:
                store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        for conn, timestamp, raw in reader.messages(connections=conns):
            yield conn.topic, timestamp, store.deserialize_cdr(raw, conn.msgtype)


def _u(fmt, buf, pos):
    size = struct.calcsize(fmt)
    if pos + size > len(buf):
        raise ValueError('truncated')
    return struct.unpack_from(fmt, buf, pos)[0], pos + size


def _string(buf, pos):
    n, pos = _u('<I', buf, pos)
    if pos + n > len(buf):
        raise ValueError('truncated')
    return bytes(buf[pos:pos + n]), pos + n


def _mcap_records(buf, pos=0):
    """Yield ``(opcode, body)`` of the MCAP records in ``buf`` from ``pos``; stop where cut."""
    while pos + 9 <= len(buf):
        opcode = buf[pos]
        length = struct.unpack_from('<Q', buf, pos + 1)[0]
        if pos + 9 + length > len(buf):
            return
        yield opcode, buf[pos + 9:pos + 9 + length]
        pos += 9 + length


def salvage_messages(mcap_file):
    """
    Read the messages of an MCAP file that was never closed (recorder killed with SIGKILL).

    Only whole chunks that reached the disk are read (a chunk is written at every flush), so
    what was received after the last flush is lost. Returns ``(channels, messages)``:
    ``{channel id: (topic, msgtype, msgdef)}`` and a list of ``(channel id, log time [ns],
    data)``. Uncompressed chunks only (what :class:`BagWriter` writes).
    """
    buf = memoryview(Path(mcap_file).read_bytes())
    if bytes(buf[:8]) != MCAP_MAGIC:
        raise ValueError(f'{mcap_file} is not an MCAP file')
    schemas, channels, messages = {}, {}, []
    for opcode, body in _mcap_records(buf, 8):
        if opcode != 0x06:
            continue
        try:
            pos = 8 * 3 + 4
            compression, pos = _string(body, pos)
            size, pos = _u('<Q', body, pos)
        except ValueError:
            break
        if compression:
            raise ValueError(f'compressed chunk ({compression.decode()}) not supported')
        for inner, rec in _mcap_records(body[pos:pos + size]):
            try:
                if inner == 0x03:
                    sid, p = _u('<H', rec, 0)
                    name, p = _string(rec, p)
                    _, p = _string(rec, p)
                    data, p = _string(rec, p)
                    schemas[sid] = (name.decode(), data.decode())
                elif inner == 0x04:
                    cid, p = _u('<H', rec, 0)
                    sid, p = _u('<H', rec, p)
                    topic, p = _string(rec, p)
                    channels[cid] = (topic.decode(), *schemas[sid])
                elif inner == 0x05:
                    cid, p = _u('<H', rec, 0)
                    log_time = struct.unpack_from('<Q', rec, p + 4)[0]
                    messages.append((cid, log_time, bytes(rec[p + 20:])))
            except (ValueError, KeyError, struct.error):
                continue
    return channels, messages


def flushed_log_times(bag, topic):
    """
    Log times [s] of ``topic`` in the part of a bag being recorded that reached the disk so far.

    ``bag``: the bag directory; its first MCAP file is read as :func:`salvage_messages` reads
    an unclosed one. Empty while the file or its header does not exist yet. Lets a test wait
    for recorded data (an event) instead of for a fixed time.
    """
    files = sorted(Path(bag).glob('*.mcap'))
    try:
        channels, messages = salvage_messages(files[0]) if files else ({}, [])
    except (OSError, ValueError):   # not created yet, or its header not written yet
        return []
    ids = {cid for cid, (name, _, _) in channels.items() if name == topic}
    return [t * 1e-9 for cid, t, _ in messages if cid in ids]


def recover_bag(src, dst):
    """
    Write a proper bag ``dst`` from the flushed part of an unclosed bag directory ``src``.

    Returns the message counts per topic. The type definitions come from the MCAP schemas.
    """
    src = Path(src)
    files = sorted(src.glob('*.mcap'))
    if not files:
        raise ValueError(f'no .mcap file in {src}')
    store = make_typestore()
    channels, messages = salvage_messages(files[0])
    for topic, msgtype, msgdef in channels.values():
        if msgtype not in store.types:
            store.register(get_types_from_msg(msgdef, msgtype))
    with BagWriter(dst, store) as bag:
        for cid, stamp, data in sorted(messages, key=lambda m: m[1]):
            topic, msgtype, _ = channels[cid]
            bag.write(topic, msgtype, data, stamp)
        return dict(bag.counts)


def bag_summary(path):
    """Per-topic ``{topic: (msgtype, count)}``, storage id and metadata version of a bag."""
    import yaml
    with Reader(path) as reader:
        topics = {name: (info.msgtype, info.msgcount) for name, info in reader.topics.items()}
    meta = yaml.safe_load((Path(path) / 'metadata.yaml').read_text())
    meta = meta['rosbag2_bagfile_information']
    return topics, meta['storage_identifier'], meta['version']
