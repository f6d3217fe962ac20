"""
Bulk decoding of recorded CDR samples into numpy columns (numpy and struct only, no middleware).

Samples are the bytes of a raw subscription: plain CDR (XCDR1) with the 4-byte encapsulation
header, as rmw_cyclonedds and the embedded runtime's codec write them (``00 01`` little endian,
``00 00`` big endian); alignment is relative to the payload after the header.

Hand-written because no library decodes ROS 2 CDR into numpy columns in bulk: rclpy, the
embedded codec, mcap_ros2 and rosbags all decode one message at a time into Python objects.

Technique: samples whose bytes before the float64 values are identical (the "layout prefix":
for Float64MultiArray the header, dims and length; for Odometry and PoseStamped everything but
the stamp, so the frame_id strings match) and whose lengths are equal form a group. The offset
of the values is worked out once from a group's first sample, then the group is joined and read
as one ``(n, sample_len)`` byte array and sliced. A sample that fits no group (big endian, not
plain CDR, malformed) goes through ``decode``, the per-message decoder the caller passes (e.g.
``functools.partial(rov_msgs_py.serialization.deserialize_message, msg_type=Odometry)``), so the
result is always that of per-message decoding. Rows keep the order of ``samples``.
"""

from __future__ import annotations

import struct
from typing import Callable, NamedTuple, Optional, Sequence

import numpy as np

from .orientation import quaternion_yaw

__all__ = [
    'ODOMETRY_COLUMNS',
    'POSE_STAMPED_COLUMNS',
    'leading_stamp',
    'float64_multiarray_data',
    'float64_multiarray_select',
    'Float64MultiArrayLastValue',
    'odometry_columns',
    'pose_stamped_columns',
]

Decoder = Callable[[bytes], object]

ODOMETRY_COLUMNS = ('stamp_s', 'x', 'y', 'yaw', 'vx_body', 'vy_body', 'yaw_rate')
"""Columns of `odometry_columns`: header stamp (s), pose x, y, yaw of the orientation, twist
linear x, y (child frame) and angular z."""

POSE_STAMPED_COLUMNS = ('stamp_s', 'x', 'y', 'yaw')
"""Columns of `pose_stamped_columns`: header stamp (s), position x, y, yaw of the orientation."""

_LITTLE_ENDIAN_CDR = b'\x00\x01'
_BIG_ENDIAN_CDR = b'\x00\x00'
_HEADER_LEN = 4
_U32 = struct.Struct('<I')
_F64 = struct.Struct('<d')
_STAMP = {_LITTLE_ENDIAN_CDR: struct.Struct('<iI'), _BIG_ENDIAN_CDR: struct.Struct('>iI')}
_F64_LE = np.dtype('<f8')
_MAX_PASSES = 16
"""Layouts looked for per call; the samples left after that are decoded one by one."""

# Float64 offsets inside the value block of a stamped message (the block starts at pose.position).
_POSE_X, _POSE_Y, _QUAT_X, _QUAT_Y, _QUAT_Z, _QUAT_W = 0, 1, 3, 4, 5, 6
_POSE_LEN = 7  # geometry_msgs/Pose: Point + Quaternion
_ODOM_TWIST = _POSE_LEN + 36  # after PoseWithCovariance's covariance
_ODOM_VX, _ODOM_VY, _ODOM_WZ = _ODOM_TWIST, _ODOM_TWIST + 1, _ODOM_TWIST + 5
_ODOM_LEN = _ODOM_TWIST + 6 + 36  # TwistWithCovariance ends the message


class _Layout(NamedTuple):
    """Where the values are in every sample of a group."""

    size: int  # length of each sample, bytes
    fixed: tuple  # ((offset, bytes), ...) the samples share
    values_start: int  # offset of the first float64 value
    count: int  # float64 values from values_start

    def fits(self, sample: bytes) -> bool:
        if len(sample) != self.size:
            return False
        for at, part in self.fixed:
            if not sample.startswith(part, at):
                return False
        return True


def _align(offset: int, n: int) -> int:
    """Offset rounded up to a multiple of n counted from the payload start."""
    return offset + (-(offset - _HEADER_LEN)) % n


def _skip_string(sample: bytes, offset: int) -> int:
    """Offset after the CDR string at offset (uint32 length with the NUL, then the bytes)."""
    offset = _align(offset, 4)
    return offset + 4 + _U32.unpack_from(sample, offset)[0]


def _float64_multiarray_layout(sample: bytes) -> Optional[_Layout]:
    """Return the layout of a little-endian Float64MultiArray sample; None if it is not one."""
    if not sample.startswith(_LITTLE_ENDIAN_CDR):
        return None
    try:
        (n_dims,) = _U32.unpack_from(sample, _HEADER_LEN)
        offset = _HEADER_LEN + 4
        for _ in range(n_dims):
            offset = _align(_skip_string(sample, offset), 4) + 8  # label, size, stride
        offset = _align(offset, 4) + 4  # data_offset
        (count,) = _U32.unpack_from(sample, offset)  # data: length, then values
    except struct.error:
        return None
    start = _align(offset + 4, 8)
    if start + 8 * count > len(sample):
        return None
    return _Layout(len(sample), ((0, sample[:start]),), start, count)


def _stamped_layout(sample: bytes, n_strings: int, count: int) -> Optional[_Layout]:
    """
    Return the layout of a little-endian message that opens with Header.stamp.

    Layout of a little-endian message that opens with Header.stamp, then n_strings strings
    (Header.frame_id, ...), then count float64; None if it is not one.
    """
    if not sample.startswith(_LITTLE_ENDIAN_CDR):
        return None
    offset = _HEADER_LEN + 8  # after header.stamp
    try:
        for _ in range(n_strings):
            offset = _skip_string(sample, offset)
    except struct.error:
        return None
    start = _align(offset, 8)
    if start + 8 * count > len(sample):
        return None
    return _Layout(
        len(sample),
        ((0, sample[:_HEADER_LEN]), (_HEADER_LEN + 8, sample[_HEADER_LEN + 8:start])),
        start,
        count,
    )


def _groups(samples: Sequence[bytes], layout_of) -> tuple[list, list[int]]:
    """
    ([(layout, index (m,), byte rows (m, layout.size)), ...], [index of each sample read alone]).

    One pass per layout: the first sample not yet grouped gives the layout, and every sample of
    that length is compared with its fixed bytes at once. Not little-endian plain CDR: read alone.
    """
    n = len(samples)
    lengths = np.fromiter(map(len, samples), dtype=np.int64, count=n)
    pending = np.array([s.startswith(_LITTLE_ENDIAN_CDR) for s in samples], dtype=bool).reshape(n)
    rest = np.flatnonzero(~pending).tolist()
    groups: list = []
    for _ in range(_MAX_PASSES):
        left = np.flatnonzero(pending)
        if not len(left):
            break
        first = int(left[0])
        layout = layout_of(samples[first])
        if layout is None:
            rest.append(first)
            pending[first] = False
            continue
        index = left[lengths[left] == layout.size]
        rows = _byte_rows([samples[i] for i in index.tolist()], layout.size)
        fits = np.ones(len(index), dtype=bool)
        for at, part in layout.fixed:
            fits &= np.all(
                rows[:, at:at + len(part)] == np.frombuffer(part, dtype=np.uint8), axis=1
            )
        groups.append((layout, index[fits], rows[fits]))
        pending[index[fits]] = False
    rest.extend(np.flatnonzero(pending).tolist())
    return groups, rest


def _byte_rows(samples: list[bytes], size: int) -> np.ndarray:
    """Return the samples of one length as one (n, size) uint8 array."""
    return np.frombuffer(b''.join(samples), dtype=np.uint8).reshape(len(samples), size)


def _values(rows: np.ndarray, layout: _Layout) -> np.ndarray:
    """(n, layout.count) float64 of a group's byte rows."""
    block = rows[:, layout.values_start:layout.values_start + 8 * layout.count]
    return np.ascontiguousarray(block).view(_F64_LE).astype(np.float64, copy=False)


def _stamps(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sec, nanosec) int64 of a group's byte rows (little endian Header.stamp)."""
    sec = rows[:, _HEADER_LEN:_HEADER_LEN + 4].copy().view('<i4')[:, 0]
    nanosec = rows[:, _HEADER_LEN + 4:_HEADER_LEN + 8].copy().view('<u4')[:, 0]
    return sec.astype(np.int64), nanosec.astype(np.int64)


def _in_order(
    parts: list[tuple[np.ndarray, np.ndarray]], width: int
) -> tuple[np.ndarray, np.ndarray]:
    """Row blocks [(index (m,), values (m, width)), ...] merged into sample order."""
    if not parts:
        return np.zeros((0, width)), np.zeros(0, dtype=np.intp)
    index = np.concatenate([p[0] for p in parts])
    values = np.concatenate([p[1] for p in parts]) if len(parts) > 1 else parts[0][1]
    if len(parts) > 1 and np.any(np.diff(index) < 0):
        order = np.argsort(index, kind='stable')
        index, values = index[order], values[order]
    return values, index


def _float64_multiarray_parts(
    samples: Sequence[bytes], decode: Decoder
) -> list[tuple[np.ndarray, np.ndarray]]:
    """[(index, values (m, k)), ...]: one entry per group and one per sample decoded alone."""
    groups, rest = _groups(samples, _float64_multiarray_layout)
    parts = [(index, _values(rows, layout)) for layout, index, rows in groups]
    for i in rest:
        data = [float(v) for v in decode(samples[i]).data]
        parts.append(
            (
                np.array([i], dtype=np.intp),
                np.array([data], dtype=np.float64).reshape(1, len(data)),
            )
        )
    return parts


def float64_multiarray_data(samples: Sequence[bytes], decode: Decoder) -> np.ndarray:
    """
    Return the data of std_msgs/Float64MultiArray samples as an (n, k) float64 array.

    Return the data of std_msgs/Float64MultiArray samples as an (n, k) float64 array ((0, 0) for
    none); ValueError if the samples do not all have k values.
    """
    parts = _float64_multiarray_parts(samples, decode)
    widths = {p[1].shape[1] for p in parts}
    if len(widths) > 1:
        raise ValueError(f'Float64MultiArray samples of different lengths {sorted(widths)}')
    return _in_order(parts, widths.pop() if widths else 0)[0]


def float64_multiarray_select(
    samples: Sequence[bytes], decode: Decoder, length: int
) -> tuple[np.ndarray, np.ndarray]:
    """
    (values (m, length), index (m,)).

    The data of the Float64MultiArray samples that have `length` values, and the position of
    each in `samples`.
    """
    parts = [p for p in _float64_multiarray_parts(samples, decode) if p[1].shape[1] == length]
    return _in_order(parts, length)


class Float64MultiArrayLastValue:
    """
    The last value of a Float64MultiArray sample, read in place.

    The last value of a Float64MultiArray sample with `length` values (None for another length),
    read in place; the layout is parsed again only when a sample does not fit the previous one.
    """

    def __init__(self, length: int, decode: Decoder):
        self.length = length
        self._decode = decode
        self._layout: Optional[_Layout] = None

    def __call__(self, sample: bytes) -> Optional[float]:
        layout = self._layout
        if layout is None or not layout.fits(sample):
            layout = _float64_multiarray_layout(sample)
            if layout is None:
                data = self._decode(sample).data
                return float(data[-1]) if len(data) == self.length else None
            self._layout = layout
        if layout.count != self.length or layout.count == 0:
            return None
        return _F64.unpack_from(sample, layout.values_start + 8 * (layout.count - 1))[0]


def leading_stamp(sample: bytes) -> Optional[float]:
    """
    Return the builtin_interfaces/Time that opens the payload, in seconds.

    Return the builtin_interfaces/Time that opens the payload (Clock.clock, Header.stamp) in
    seconds, as convert.stamp_to_sec computes it; None if the sample is not plain CDR.
    """
    layout = _STAMP.get(sample[:2])
    if layout is None or len(sample) < _HEADER_LEN + 8:
        return None
    sec, nanosec = layout.unpack_from(sample, _HEADER_LEN)
    return float(sec) + float(nanosec) * 1e-9


def _stamped_columns(
    samples: Sequence[bytes],
    decode: Decoder,
    layout_of,
    block_columns: Sequence[int],
    message_values,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    (sec (n,), nanosec (n,), values (n, len(block_columns))) of stamped samples in order.

    block_columns: float64 positions in a group's value block; message_values(msg): the same
    values of a decoded message, for the samples that fit no group.
    """
    n = len(samples)
    sec = np.zeros(n, dtype=np.int64)
    nanosec = np.zeros(n, dtype=np.int64)
    values = np.zeros((n, len(block_columns)))
    groups, rest = _groups(samples, layout_of)
    for layout, index, rows in groups:
        sec[index], nanosec[index] = _stamps(rows)
        values[index] = _values(rows, layout)[:, list(block_columns)]
    for i in rest:
        msg = decode(samples[i])
        sec[i], nanosec[i] = msg.header.stamp.sec, msg.header.stamp.nanosec
        values[i] = message_values(msg)
    return sec, nanosec, values


def _stamp_seconds(sec: np.ndarray, nanosec: np.ndarray) -> np.ndarray:
    """convert.stamp_to_sec over columns (the same float operations)."""
    return sec.astype(np.float64) + nanosec.astype(np.float64) * 1e-9


def _yaw(qx: np.ndarray, qy: np.ndarray, qz: np.ndarray, qw: np.ndarray) -> np.ndarray:
    """
    Return orientation.quaternion_yaw per element, bit-equal to it.

    orientation.quaternion_yaw (what convert.quaternion_to_yaw computes) per element, so bit-equal
    to it: np.arctan2 (SIMD) differs from math.atan2 in the last bit on some inputs.
    """
    yaw = map(quaternion_yaw, qx.tolist(), qy.tolist(), qz.tolist(), qw.tolist())
    return np.fromiter(yaw, dtype=np.float64, count=len(qx))


def _pose_values(pose) -> list[float]:
    return [
        pose.position.x,
        pose.position.y,
        pose.orientation.x,
        pose.orientation.y,
        pose.orientation.z,
        pose.orientation.w,
    ]


def odometry_columns(samples: Sequence[bytes], decode: Decoder) -> np.ndarray:
    """
    nav_msgs/Odometry samples as an (n, 7) float64 array of ODOMETRY_COLUMNS.

    The yaw is convert.quaternion_to_yaw of the pose's orientation.
    """
    sec, nanosec, v = _stamped_columns(
        samples,
        decode,
        lambda s: _stamped_layout(s, 2, _ODOM_LEN),
        (_POSE_X, _POSE_Y, _QUAT_X, _QUAT_Y, _QUAT_Z, _QUAT_W, _ODOM_VX, _ODOM_VY, _ODOM_WZ),
        lambda m: (
            _pose_values(m.pose.pose)
            + [m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z]
        ),
    )
    yaw = _yaw(v[:, 2], v[:, 3], v[:, 4], v[:, 5])
    return np.column_stack(
        [_stamp_seconds(sec, nanosec), v[:, 0], v[:, 1], yaw, v[:, 6], v[:, 7], v[:, 8]]
    )


def pose_stamped_columns(samples: Sequence[bytes], decode: Decoder) -> np.ndarray:
    """geometry_msgs/PoseStamped samples as an (n, 4) float64 array of POSE_STAMPED_COLUMNS."""
    sec, nanosec, v = _stamped_columns(
        samples,
        decode,
        lambda s: _stamped_layout(s, 1, _POSE_LEN),
        (_POSE_X, _POSE_Y, _QUAT_X, _QUAT_Y, _QUAT_Z, _QUAT_W),
        lambda m: _pose_values(m.pose),
    )
    yaw = _yaw(v[:, 2], v[:, 3], v[:, 4], v[:, 5])
    return np.column_stack([_stamp_seconds(sec, nanosec), v[:, 0], v[:, 1], yaw])
