"""An end of the process that needs no Python: a POSIX timer whose expiry calls ``_exit(status)``.

A node's stop watch (``process._StopSignals``) is a Python thread, and so is everything else in
the process: while one thread is stuck in a C call that keeps the GIL, none of them runs. Such a
hang was seen in rclpy's ``destroy_node`` after a node's work was done (the CI at 6488af3: the
gait supervisor, its bag entries sent and its status known, stuck in
``Node.destroy_when_not_in_use``). ``faulthandler`` can print the stacks then, but it ends the
process only with status 1.

``timer_create`` with ``SIGEV_THREAD`` makes the C library start a thread of its own when the
timer expires and call the notify function with the timer's value: with ``_exit`` as the function
and the status as the value, the process ends with that status whatever its Python threads are
doing. Linux/glibc (x86-64, aarch64: a ``union sigval`` is passed like an ``int``); ``arm``
returns False elsewhere, and the caller falls back to faulthandler's status 1.
"""

from __future__ import annotations

import ctypes
import sys

_SIGEV_THREAD = 2
_CLOCK_MONOTONIC = 1


class _Sigval(ctypes.Union):
    _fields_ = [("sival_int", ctypes.c_int), ("sival_ptr", ctypes.c_void_p)]


class _Sigevent(ctypes.Structure):  # glibc's struct sigevent (64 bytes)
    _fields_ = [
        ("sigev_value", _Sigval),
        ("sigev_signo", ctypes.c_int),
        ("sigev_notify", ctypes.c_int),
        ("sigev_notify_function", ctypes.c_void_p),
        ("sigev_notify_attributes", ctypes.c_void_p),
        ("_pad", ctypes.c_int * 8),
    ]


class _Timespec(ctypes.Structure):
    _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]


class _Itimerspec(ctypes.Structure):
    _fields_ = [("it_interval", _Timespec), ("it_value", _Timespec)]


class ExitTimer:
    """``arm(status, after_s)``: end the process with ``status`` ``after_s`` seconds from now
    unless ``disarm()`` comes first (a new ``arm`` replaces the previous one). Build it early
    (it loads the C library's functions), arm it where a hang may follow."""

    def __init__(self) -> None:
        self._timer: ctypes.c_void_p | None = None
        self._libc = None
        if not sys.platform.startswith("linux") or ctypes.sizeof(_Sigevent) != 64:
            return
        try:
            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            libc.timer_create.argtypes = [
                ctypes.c_int,
                ctypes.POINTER(_Sigevent),
                ctypes.POINTER(ctypes.c_void_p),
            ]
            libc.timer_settime.argtypes = [
                ctypes.c_void_p,
                ctypes.c_int,
                ctypes.POINTER(_Itimerspec),
                ctypes.c_void_p,
            ]
            libc.timer_delete.argtypes = [ctypes.c_void_p]
            self._exit_addr = ctypes.cast(libc._exit, ctypes.c_void_p).value
        except (OSError, AttributeError):
            return
        self._libc = libc

    @property
    def available(self) -> bool:
        return self._libc is not None

    def arm(self, status: int, after_s: float) -> bool:
        """True if armed (False: not available here, or the C library refused)."""
        if self._libc is None:
            return False
        self.disarm()
        sev = _Sigevent()
        sev.sigev_notify = _SIGEV_THREAD
        sev.sigev_value.sival_ptr = int(status) & 0xFF
        sev.sigev_notify_function = self._exit_addr
        timer = ctypes.c_void_p()
        if self._libc.timer_create(_CLOCK_MONOTONIC, ctypes.byref(sev), ctypes.byref(timer)):
            return False
        spec = _Itimerspec()
        spec.it_value.tv_sec = int(after_s)
        spec.it_value.tv_nsec = int((after_s - int(after_s)) * 1e9)
        if spec.it_value.tv_sec == 0 and spec.it_value.tv_nsec == 0:
            spec.it_value.tv_nsec = 1
        if self._libc.timer_settime(timer, 0, ctypes.byref(spec), None):
            self._libc.timer_delete(timer)
            return False
        self._timer = timer
        return True

    def disarm(self) -> None:
        if self._libc is not None and self._timer is not None:
            self._libc.timer_delete(self._timer)
            self._timer = None
