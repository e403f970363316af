"""The one codec of fixed-layout CDR messages: the per-tick messages written and read as bytes,
without building message objects (used by the nodes, the recorder, the bag reader and replay).

The lockstep loop sends a ``sensor_msgs/JointState``, a ``rosgraph_msgs/Clock`` and a
``walker_msgs/HipTorque`` every control tick. Building the Python message, converting it to C and
serializing it costs more than the control law; these messages always have the same shape (the
same joint names, frame and sequence lengths), so their CDR bytes (XCDR1, little endian: a 4-byte
encapsulation header, then each field aligned to its size from the start of the payload) are a
fixed template in which only the numbers change. ``FixedLayout`` builds that template once,
writes a message with ``struct.pack_into`` and reads one back only if every fixed byte matches
(anything else - other names, another frame, a different length - returns None, and the caller
uses the general deserializer; alignment padding is not compared, rclpy leaves junk there). The
bytes deserialize to the same message as rclpy's ``serialize_message`` (tested), and
``Publisher.publish`` sends bytes as they are.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

_HEADER = b"\x00\x01\x00\x00"  # CDR, little endian


class FixedLayout:
    """A message layout: fixed parts given at construction, numeric slots filled per message.

    Build it with the ``add_*`` methods in field order; slot fields are named, and ``pack`` /
    ``unpack`` take and return their values in the order they were added.
    """

    def __init__(self) -> None:
        self._buf = bytearray(_HEADER)
        self._slots: list[tuple[int, str]] = []  # (offset, struct format) per slot value
        self._pads: list[tuple[int, int]] = []  # alignment padding: any bytes (rclpy leaves junk)

    @classmethod
    def from_template(cls, blob: bytes, slots: Sequence[tuple[int, str]]) -> FixedLayout:
        """A layout from serialized bytes of the message and the (offset, struct format) of each
        slot in them, in ``pack`` order; for types too large to build field by field (the marker
        array: its slots are found by serializing it once with sentinel values)."""
        layout = cls()
        layout._buf = bytearray(blob)
        layout._slots = [(off, "<" + fmt) for off, fmt in slots]
        return layout.done()

    # -- building -----------------------------------------------------------------------------
    def _align(self, n: int) -> None:
        pad = -(len(self._buf) - 4) % n
        if pad:
            self._pads.append((len(self._buf), len(self._buf) + pad))
            self._buf += b"\x00" * pad

    def _fixed(self, fmt: str, *values) -> None:
        self._align(struct.calcsize(fmt[-1]))
        self._buf += struct.pack("<" + fmt, *values)

    def _slot(self, fmt: str) -> None:
        self._align(struct.calcsize(fmt[-1]))
        self._slots.append((len(self._buf), "<" + fmt))
        self._buf += b"\x00" * struct.calcsize(fmt)

    def stamp(self) -> FixedLayout:
        """builtin_interfaces/Time: two slots, sec (int32) and nanosec (uint32)."""
        self._slot("i")
        self._slot("I")
        return self

    def string(self, text: str) -> FixedLayout:
        data = text.encode() + b"\x00"
        self._fixed("I", len(data))
        self._buf += data
        return self

    def strings(self, texts: Sequence[str]) -> FixedLayout:
        self._fixed("I", len(texts))
        for t in texts:
            self.string(t)
        return self

    def doubles(self, n: int) -> FixedLayout:
        """A float64[] of length n: n slots."""
        self._fixed("I", n)
        for _ in range(n):
            self._slot("d")
        return self

    def scalar(self, fmt: str) -> FixedLayout:
        """One slot: 'Q' uint64, 'i' int32, '?' bool, 'd' float64, ..."""
        self._slot(fmt)
        return self

    def done(self) -> FixedLayout:
        self.template = bytes(self._buf)
        self.size = len(self.template)
        free = sorted([(o, o + struct.calcsize(f)) for o, f in self._slots] + self._pads)
        fixed, pos = [], 0
        for a, b in free:
            if a > pos:
                fixed.append((pos, a))
            pos = b
        if pos < self.size:
            fixed.append((pos, self.size))
        self._fixed_ranges = [(a, b, self.template[a:b]) for a, b in fixed]
        # one struct per run of adjacent slots, so packing is a handful of calls
        self._runs: list[tuple[int, struct.Struct, int]] = []
        i = 0
        while i < len(self._slots):
            off, fmt = self._slots[i]
            j, end, f = i + 1, off + struct.calcsize(fmt), fmt[1:]
            while j < len(self._slots) and self._slots[j][0] == end:
                end += struct.calcsize(self._slots[j][1])
                f += self._slots[j][1][1:]
                j += 1
            self._runs.append((off, struct.Struct("<" + f), j - i))
            i = j
        return self

    # -- use ----------------------------------------------------------------------------------
    def pack(self, *values) -> bytes:
        buf = bytearray(self.template)
        k = 0
        for off, st, n in self._runs:
            st.pack_into(buf, off, *values[k : k + n])
            k += n
        return bytes(buf)

    def unpack(self, data: bytes) -> tuple | None:
        """The slot values, or None if ``data`` is not this layout (any fixed byte differs)."""
        if len(data) != self.size:
            return None
        for a, b, ref in self._fixed_ranges:
            if data[a:b] != ref:
                return None
        out: tuple = ()
        for off, st, _n in self._runs:
            out += st.unpack_from(data, off)
        return out

    def unpack_many(self, blobs: Sequence[bytes]) -> tuple[np.ndarray, np.ndarray]:
        """``unpack`` of many messages at once: (values, ok). ``ok[i]`` is whether ``blobs[i]``
        is this layout (``unpack`` would not return None); ``values`` is a structured array with
        one record per blob that is (fields ``s0``, ``s1``, ... in slot order), in the order of
        the blobs. The same checks as ``unpack``: length, then every fixed byte."""
        n = len(blobs)
        sizes = np.fromiter(map(len, blobs), dtype=np.int64, count=n)
        ok = sizes == self.size
        kept = blobs if ok.all() else [b for b, g in zip(blobs, ok, strict=True) if g]
        joined = b"".join(kept)
        raw = np.frombuffer(joined, dtype=np.uint8).reshape(-1, self.size)
        good = np.ones(len(raw), dtype=bool)
        for a, b, ref in self._fixed_ranges:
            good &= (raw[:, a:b] == np.frombuffer(ref, dtype=np.uint8)).all(axis=1)
        values = np.frombuffer(joined, dtype=self._record_dtype())[good]
        ok[np.flatnonzero(ok)[~good]] = False
        return values, ok

    def _record_dtype(self) -> np.dtype:
        """The numpy record of one message: each slot at its offset, little endian."""
        return np.dtype(
            {
                "names": [f"s{i}" for i in range(len(self._slots))],
                "formats": [np.dtype(fmt) for _, fmt in self._slots],
                "offsets": [off for off, _ in self._slots],
                "itemsize": self.size,
            }
        )


def joint_state_layout(names: Sequence[str], frame_id: str) -> FixedLayout:
    """sensor_msgs/JointState with these joint names and one position, velocity and effort per
    joint: slots (sec, nanosec, *position, *velocity, *effort)."""
    n = len(names)
    return (
        FixedLayout()
        .stamp()
        .string(frame_id)
        .strings(names)
        .doubles(n)
        .doubles(n)
        .doubles(n)
        .done()
    )


#: The walker's joints in ``sensor_msgs/JointState``: theta (stance leg from the slope normal) and
#: phi (inter-leg angle), in the slope frame.
JOINT_NAMES = ("stance_leg", "hip")
JOINT_FRAME = "slope"

#: The walker's joint states: slots (sec, nanosec, theta, phi, theta', phi', stance effort, hip
#: effort).
JOINT_STATE = joint_state_layout(JOINT_NAMES, JOINT_FRAME)

#: rosgraph_msgs/Clock: slots (sec, nanosec).
CLOCK = FixedLayout().stamp().done()

#: walker_msgs/HipTorque with an empty frame_id: slots (sec, nanosec, tick, step, swing_active,
#: effort).
HIP_TORQUE = FixedLayout().stamp().string("").scalar("Q").scalar("i").scalar("?").scalar("d").done()


def clock_ns(data: bytes) -> int | None:
    """The time in serialized ``rosgraph_msgs/Clock`` bytes, in nanoseconds (None: not a Clock of
    this layout)."""
    v = CLOCK.unpack(data)
    return None if v is None else v[0] * 1_000_000_000 + v[1]


_STAMP = struct.Struct("<iI")


def leading_stamp_ns(data: bytes) -> int | None:
    """The time at the start of serialized bytes whose first field is a ``builtin_interfaces/Time``
    (``rosgraph_msgs/Clock``) or a ``std_msgs/Header`` (``sensor_msgs/JointState``), in
    nanoseconds; None if the bytes are not little-endian CDR or too short."""
    if len(data) < 12 or bytes(data[:4]) != _HEADER:
        return None
    sec, nanosec = _STAMP.unpack_from(data, 4)
    return sec * 1_000_000_000 + nanosec
