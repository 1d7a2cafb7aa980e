"""
Serialized messages without rclpy's message objects: header stamps, and JointState in numpy.

Why: at 1 kHz, converting a 12-joint ``sensor_msgs/JointState`` to Python objects (12 name
strings, three arrays) and back costs a stream node more than its math does
(docs/benchmarks.md, the torque node's breakdown). The stream nodes therefore subscribe raw
(``raw=True``: the callback gets the bytes), read the fields they need with
:class:`JointStateReader` (numpy views of the arrays, the name list parsed once and then
recognised by its bytes) and publish bytes written by :class:`JointStateWriter`
(``Publisher.publish`` sends bytes as they are). Pure Python (struct, numpy): no rclpy import,
tested against rosbags' CDR codec and rclpy's.

Format: XCDR1, what rmw_fastrtps sends for ROS 2 messages. A 4-byte encapsulation header (its
second byte: 1 little endian, 0 big endian), then the payload, aligned relative to its own start
(byte 4 of the buffer; "payload offsets" below): 4-byte integers on 4, float64 on 8. A string is
a uint32 length (with its NUL), the bytes and the NUL; a sequence a uint32 count, then the
elements. ``sensor_msgs/JointState`` is a Header (int32 sec, uint32 nanosec, string frame_id),
string[] name, float64[] position, velocity, effort.
"""

import struct
from typing import NamedTuple

import numpy as np

ENCAPSULATION_LE = bytes([0, 1, 0, 0])
PAYLOAD = 4                    # buffer offset of payload offset 0
# header.stamp (int32 sec, uint32 nanosec) of a message that starts with a Header.
STAMP_BYTES = slice(4, 12)


_UINT = {'<': struct.Struct('<I'), '>': struct.Struct('>I')}
_STAMP_AND_SIZE = {'<': struct.Struct('<iII'), '>': struct.Struct('>iII')}


def _order(raw):
    return '<' if raw[1] & 1 else '>'


def header_stamp(raw):
    """
    ``(sec, nanosec)`` of the header stamp of a serialized message (CDR, little or big endian).

    >>> header_stamp(bytes([0, 1, 0, 0]) + struct.pack('<iI', 2, 5) + bytes(4))
    (2, 5)
    """
    return struct.unpack_from(_order(raw) + 'iI', raw, STAMP_BYTES.start)


def restamped(raw, sec, nanosec):
    """
    Return serialized message ``raw`` with its header stamp set to ``sec``, ``nanosec``.

    Republishing a large message restamped costs microseconds; converting and serializing it
    again costs milliseconds (a 600-point JointTrajectory: 15-30 ms here).

    >>> header_stamp(restamped(bytes([0, 1, 0, 0]) + bytes(8) + b'xyz', 7, 9))
    (7, 9)
    """
    return (raw[:STAMP_BYTES.start] + struct.pack(_order(raw) + 'iI', sec, nanosec)
            + raw[STAMP_BYTES.stop:])


def uint_at(raw, pos):
    """
    Return ``(value, offset after it)`` of the uint32 at payload offset ``pos`` (aligned to 4).

    >>> uint_at(bytes([0, 1, 0, 0]) + bytes(4) + struct.pack('<I', 7), 1)
    (7, 8)
    """
    pos += -pos % 4
    (value,) = _UINT[_order(raw)].unpack_from(raw, PAYLOAD + pos)
    return value, pos + 4


def skip_string(raw, pos):
    """Payload offset after the CDR string at payload offset ``pos`` of ``raw``."""
    length, pos = uint_at(raw, pos)
    return pos + length


def skip_doubles(raw, pos):
    """Payload offset after the CDR sequence<float64> at payload offset ``pos`` of ``raw``."""
    count, pos = uint_at(raw, pos)
    if count:
        pos += -pos % 8
    return pos + 8 * count


def string_sequence_bytes(strings):
    r"""
    CDR (little endian) of a string[] that starts at a payload offset divisible by 4.

    >>> string_sequence_bytes(['ab', 'c'])
    b'\x02\x00\x00\x00\x03\x00\x00\x00ab\x00\x00\x02\x00\x00\x00c\x00'
    """
    out = bytearray(struct.pack('<I', len(strings)))
    for text in strings:
        out += bytes(-len(out) % 4)
        data = text.encode() + b'\0'
        out += struct.pack('<I', len(data)) + data
    return bytes(out)


class JointStateFields(NamedTuple):
    """
    A serialized JointState read by :class:`JointStateReader`.

    ``header``: the payload bytes of its Header (stamp and frame_id), to be written back as they
    are (:class:`JointStateWriter`); ``names``: tuple of str; ``position``, ``velocity``,
    ``effort``: read-only float64 arrays (views of the message bytes, possibly empty).
    """

    sec: int
    nanosec: int
    header: bytes
    names: tuple
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray

    @property
    def stamp(self):
        """Return the header stamp [s]."""
        return self.sec + self.nanosec * 1e-9


class JointStateReader:
    """
    Read serialized ``sensor_msgs/JointState`` messages (either byte order).

    The name list of a stream is the same in every message: the last one is kept with its bytes,
    and a message whose name sequence has the same bytes gets the same tuple, without decoding
    (equal bytes parse to equal names, CDR having no choice in its encoding). Padding bytes are
    left out of that comparison: Fast CDR does not clear them, so rclpy sends whatever the
    buffer held. A truncated or malformed message raises ``ValueError`` (``struct.error``
    included, undecodable text too).
    """

    def __init__(self):
        # (start, stop, bytes) of the name sequence's non-padding runs, payload offsets from
        # the sequence's start; the payload length of the whole sequence; the names.
        self._name_runs = ()
        self._names_raw = None
        self._names_size = 0
        self._names = None

    def __call__(self, raw):
        """Return the :class:`JointStateFields` of ``raw`` (bytes of one JointState)."""
        if len(raw) < STAMP_BYTES.stop:
            raise ValueError(f'malformed JointState: {len(raw)} bytes')
        try:
            return self._read(raw)
        except struct.error as exc:
            raise ValueError(f'malformed JointState: {exc}') from None

    def _read(self, raw):
        order = _order(raw)
        uint = _UINT[order].unpack_from
        sec, nanosec, frame_size = _STAMP_AND_SIZE[order].unpack_from(raw, PAYLOAD)
        header_end = 12 + frame_size
        pos = header_end + (-header_end % 4)
        start = PAYLOAD + pos
        # The same bytes as last time (a writer that clears its padding, as JointStateWriter
        # does), or the same bytes outside the padding.
        if self._names is not None and (
                raw[start:start + self._names_size] == self._names_raw
                or all(raw[start + a:start + b] == run for a, b, run in self._name_runs)):
            names = self._names
            pos += self._names_size
        else:
            (count,) = uint(raw, start)
            runs = [[0, 4]]
            pos += 4
            names = []
            for _ in range(count):
                pos += -pos % 4
                (length,) = uint(raw, PAYLOAD + pos)
                text = raw[PAYLOAD + pos + 4:PAYLOAD + pos + 3 + length]
                if length < 1 or len(text) != length - 1 or (
                        raw[PAYLOAD + pos + 3 + length:PAYLOAD + pos + 4 + length] != b'\0'):
                    raise ValueError('malformed JointState: bad string')
                names.append(bytes(text).decode())
                a = pos - (start - PAYLOAD)
                if runs[-1][1] == a:
                    runs[-1][1] = a + 4 + length
                else:
                    runs.append([a, a + 4 + length])
                pos += 4 + length
            self._names = tuple(names)
            self._name_runs = tuple((a, b, bytes(raw[start + a:start + b])) for a, b in runs)
            self._names_size = pos - (start - PAYLOAD)
            self._names_raw = bytes(raw[start:start + self._names_size])
            names = self._names
        arrays = []
        double, size = order + 'f8', len(raw)
        for _ in range(3):
            pos += -pos % 4
            (count,) = uint(raw, PAYLOAD + pos)
            pos += 4
            if count:
                pos += -pos % 8
            if PAYLOAD + pos + 8 * count > size:
                raise ValueError('malformed JointState: array past the end')
            arrays.append(np.frombuffer(raw, double, count, PAYLOAD + pos))
            pos += 8 * count
        if order == '<':
            head = bytes(raw[PAYLOAD:PAYLOAD + header_end])
        else:          # written back little endian
            head = header(sec, nanosec, bytes(raw[PAYLOAD + 12:PAYLOAD + header_end - 1]).decode())
        return JointStateFields(sec, nanosec, head, names, *arrays)


class JointStateWriter:
    """
    Write ``sensor_msgs/JointState`` messages of fixed joint ``names`` (CDR, little endian).

    The bytes are exactly what rclpy would send for the same message (tested against rosbags'
    CDR codec and ``rclpy.serialization``); ``Publisher.publish(bytes)`` sends them as they are.
    """

    def __init__(self, names):
        """Write messages naming ``names`` (sequence of str)."""
        self.names = tuple(names)
        self._names_raw = string_sequence_bytes(self.names)

    def __call__(self, header, position=(), velocity=(), effort=()):
        """
        Return the bytes of one message.

        ``header``: as :attr:`JointStateFields.header` (or from :func:`header`); the arrays:
        anything numpy turns into float64 vectors, in the order of the names.
        """
        parts = [ENCAPSULATION_LE, header]
        pos = len(header)
        pad = -pos % 4
        parts += (bytes(pad), self._names_raw)
        pos += pad + len(self._names_raw)
        for values in (position, velocity, effort):
            data = np.ascontiguousarray(values, '<f8')
            pad = -pos % 4
            parts += (bytes(pad), struct.pack('<I', data.size))
            pos += pad + 4
            if data.size:
                pad = -pos % 8
                parts += (bytes(pad), data.tobytes())
                pos += pad + 8 * data.size
        return b''.join(parts)


def header(sec, nanosec, frame_id=''):
    r"""
    Return the payload bytes of a std_msgs/Header (little endian), for :class:`JointStateWriter`.

    >>> header(1, 2, 'ab')
    b'\x01\x00\x00\x00\x02\x00\x00\x00\x03\x00\x00\x00ab\x00'
    """
    data = frame_id.encode() + b'\0'
    return struct.pack('<iII', sec, nanosec, len(data)) + data
