"""
The balance node's messages as CDR bytes: ``hubo_interfaces/Balance`` and ``BalancePlan``.

No rclpy: the bytes are what rclpy would send for the same message (little-endian CDR; rclpy
reads them back as the message objects built field by field, tested, and its own bytes are as
long: only its padding bytes differ, which it leaves unset), and ``Publisher.publish`` sends
bytes as they are. Building the messages as rclpy objects took about 0.17 ms a sample
(the per-sample stream's largest cost after the balance itself) and 0.4 s for a 1500-point plan.
Layout: the fields of ``hubo_interfaces/msg/Balance.msg`` and ``BalancePlan.msg`` in order.
"""

import struct

from hubo_common.timing import duration_parts
from hubo_description import registry
import numpy as np

ENCAPSULATION_LE = b'\x00\x01\x00\x00'
POLYGON_TOL = 1e-12        # [m^2] relative: a smaller cross product is a straight corner


class _Cdr:
    """Append CDR fields to a buffer; alignment counts from the end of the encapsulation."""

    def __init__(self):
        self.buf = bytearray(ENCAPSULATION_LE)

    def _align(self, size):
        self.buf += bytes(-(len(self.buf) - len(ENCAPSULATION_LE)) % size)

    def u32(self, value):
        self._align(4)
        self.buf += struct.pack('<I', value)

    def time(self, sec, nanosec):
        self._align(4)
        self.buf += struct.pack('<iI', sec, nanosec)

    def string(self, text):
        data = text.encode() + b'\x00'
        self.u32(len(data))
        self.buf += data

    def doubles(self, values):
        self._align(8)
        self.buf += struct.pack(f'<{len(values)}d', *values)

    def booleans(self, *values):
        self.buf += bytes(1 if v else 0 for v in values)


def polygon_vertices(support, ground):
    """
    Return the support polygon as [(x, y, z)]: ``support`` (K, 2) CCW without repeated corners.

    ``support``: one sample's ``Balance.support`` (vertices repeated in single support);
    straight corners (feet side by side) are dropped too, as by
    :func:`hubo_dynamics.balance.support_polygon`, in Python floats (a tenth of its time).

    >>> polygon_vertices([[0, 0], [1, 0], [1, 0], [1, 1], [0, 1], [0, 1]], -1.0)
    [(0.0, 0.0, -1.0), (1.0, 0.0, -1.0), (1.0, 1.0, -1.0), (0.0, 1.0, -1.0)]
    """
    v = [(float(x), float(y)) for x, y in support]
    keep = []
    for k, point in enumerate(v):
        prev, nxt = (keep[-1] if keep else v[k - 1]), v[(k + 1) % len(v)]
        if point == prev:
            continue
        e1 = (point[0] - prev[0], point[1] - prev[1])
        e2 = (nxt[0] - point[0], nxt[1] - point[1])
        scale = max(e1[0] * e1[0] + e1[1] * e1[1], e2[0] * e2[0] + e2[1] * e2[1])
        if abs(e1[0] * e2[1] - e1[1] * e2[0]) > POLYGON_TOL * scale:
            keep.append(point)
    return [(x, y, float(ground)) for x, y in keep]


def _balance_body(cdr, balance, k, sec, nanosec):
    cdr.time(sec, nanosec)
    cdr.string(registry.FRAME_BASE_LINK)
    cdr.doubles([*balance.com[k].tolist(), *balance.wrench[k].tolist(),
                 *balance.zmp[k].tolist(), float(balance.ground[k]), float(balance.margin[k])])
    cdr.booleans(*balance.contact[k].tolist())
    cdr.doubles([*balance.soles[k, 0].tolist(), *balance.soles[k, 1].tolist()])
    polygon = polygon_vertices(balance.support[k], balance.ground[k])
    cdr.u32(len(polygon))
    cdr.doubles([c for point in polygon for c in point])
    cdr.doubles([*balance.base_velocity[k].tolist(), *balance.base_acceleration[k].tolist()])


def balance_bytes(balance, k, sec, nanosec):
    """
    Return the CDR bytes of the ``hubo_interfaces/Balance`` of sample ``k``.

    ``balance``: a :class:`hubo_dynamics.balance.Balance`; the header: stamp (``sec``,
    ``nanosec``), frame_id ``base_link``.
    """
    cdr = _Cdr()
    _balance_body(cdr, balance, k, sec, nanosec)
    return bytes(cdr.buf)


def smallest_margin(balance):
    """
    Return the index of the smallest ZMP margin (0 when every margin is NaN).

    NaN margins are samples in free fall (no ground force): not a smallest margin.
    """
    margin = balance.margin
    return int(np.nanargmin(margin)) if np.any(np.isfinite(margin)) else 0


def balance_plan_bytes(times, balance, base_world, sec, nanosec):
    """
    Return the CDR bytes of the ``hubo_interfaces/BalancePlan`` of a plan's points.

    ``times`` (N,) [s] from the plan's start, ``balance`` its Balance, ``base_world`` (N, 3) [m]
    (:func:`hubo_dynamics.balance.world_path`), (``sec``, ``nanosec``) the plan's stamp: every
    sample's header carries it too.
    """
    cdr = _Cdr()
    cdr.time(sec, nanosec)
    cdr.string(registry.FRAME_BASE_LINK)
    cdr.u32(len(times))
    for t in times:
        cdr.time(*duration_parts(float(t)))
    cdr.u32(len(times))
    for k in range(len(times)):
        _balance_body(cdr, balance, k, sec, nanosec)
    cdr.u32(len(base_world))
    cdr.doubles(np.asarray(base_world, dtype=float).ravel().tolist())
    k_min = smallest_margin(balance)
    cdr.doubles([float(balance.margin[k_min]), float(times[k_min])])
    return bytes(cdr.buf)
