"""Reading a file the user names (a scenario, a run's files): only a regular file, of bounded
size, checked before a byte is read.

``open()`` on a FIFO blocks until something writes to it (a FIFO given as the scenario made
``walker_sim`` hang for ever), and a character device such as ``/dev/zero`` never ends. The file
is therefore opened without blocking (``O_NONBLOCK``: a FIFO opens at once, with no writer), its
kind and size are read from the open descriptor (``fstat``, so the path cannot be swapped between
the check and the read), and only a regular file is read.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


class InputFileError(ValueError):
    """A file that cannot be used as input: the message says which and why, in one line."""


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def read_regular_file(path: str | Path, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``max_bytes``; otherwise
    ``InputFileError`` naming ``what`` (e.g. "scenario file"), the path and the reason."""
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise InputFileError(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise InputFileError(f"{what} {p} is {_kind(st.st_mode)}, not a regular file")
        if st.st_size > max_bytes:
            raise InputFileError(
                f"{what} {p}: {st.st_size} bytes is more than it may hold ({max_bytes})"
            )
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as f:
            raw = f.read(max_bytes + 1)
    except OSError as exc:
        raise InputFileError(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    if len(raw) > max_bytes:  # it grew after the check
        raise InputFileError(f"{what} {p}: more than {max_bytes} bytes")
    return raw


def regular_file_problem(path: str | Path, what: str = "file") -> str | None:
    """Why ``path`` is not a regular file to read (missing, a FIFO, a directory, ...), or None;
    for a file a library opens itself (an MCAP file)."""
    p = Path(path)
    try:
        mode = p.stat().st_mode
    except OSError as exc:
        return f"cannot read {what} {p}: {exc.strerror or exc}"
    if not stat.S_ISREG(mode):
        return f"{what} {p} is {_kind(mode)}, not a regular file"
    return None
