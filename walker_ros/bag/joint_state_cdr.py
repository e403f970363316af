"""A fast decoder for serialized ``sensor_msgs/JointState`` (the bulk of a walker bag).

The general decoders build an object per message; analysing a long run (a million joint states)
needs only the stamp and the numbers. This reads the XCDR1 layout directly: encapsulation header,
stamp, frame_id, names, then the position, velocity and effort sequences (doubles 8-aligned from
the start of the payload). Little- and big-endian payloads are handled; anything unexpected
returns None so that the caller can fall back to the general decoder.
"""

from __future__ import annotations

import struct


def decode(cdr: bytes) -> tuple[int, list[float], list[float], list[float]] | None:
    """(stamp ns, position, velocity, effort) or None if the bytes are not a JointState."""
    try:
        if len(cdr) < 16 or cdr[0] != 0:
            return None
        e = "<" if cdr[1] == 1 else ">"
        data = memoryview(cdr)[4:]
        sec, nsec = struct.unpack_from(e + "iI", data, 0)
        off = 8
        (n,) = struct.unpack_from(e + "I", data, off)
        off += 4 + n
        off = (off + 3) & ~3
        (count,) = struct.unpack_from(e + "I", data, off)
        off += 4
        for _ in range(count):
            (n,) = struct.unpack_from(e + "I", data, off)
            off = (off + 4 + n + 3) & ~3
        out = []
        for _ in range(3):
            off = (off + 3) & ~3
            (n,) = struct.unpack_from(e + "I", data, off)
            off += 4
            if n:
                off = (off + 7) & ~7
                out.append(list(struct.unpack_from(e + f"{n}d", data, off)))
                off += 8 * n
            else:
                out.append([])
        return sec * 1_000_000_000 + nsec, out[0], out[1], out[2]
    except struct.error:
        return None
