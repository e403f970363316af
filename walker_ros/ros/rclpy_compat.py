"""Every use of a private rclpy API in walker_ros, in one place.

rclpy gives no public way to do five things the nodes need; each is done here, by the internal
it relies on, and ``test/ros/test_rclpy_compat.py`` checks each of those reliances against the
installed rclpy (it fails when rclpy changes the behaviour a patch relies on):

1. **A clock on sim time from the node's first stamp** (``SimTimeNode``): ``Node.__init__``
   assigns its clock to ``self._clock`` once, before it declares ``use_sim_time`` (which
   publishes the first parameter event, stamped by that clock), and ``get_clock()`` and every
   parameter event read ``self._clock``. A property on the subclass catches that assignment.
2. **ROS time switched on, and kept on** (``activate_ros_time``, ``keep_ros_time_active``):
   ``Clock._set_ros_time_is_active(enabled)``, which rclpy's ``TimeSource`` calls through the
   clock instance (``attach_clock``, and when ``use_sim_time`` changes) - so an attribute on the
   instance replaces it for that clock only.
3. **The given parameter values before they are declared** (``parameter_overrides``,
   ``set_parameter_override``): ``Node._parameter_overrides``, the name -> ``Parameter`` dict of
   what the command line and the parameter files gave, from which ``declare_parameter`` takes
   the value (so a checked, converted value written there is what gets declared).
4. **rclpy's own /clock reader** (``clock_subscription``): ``Node._time_source._clock_sub``,
   the /clock subscription of a node with ``use_sim_time`` true; its public ``callback`` is what
   the executor calls.
5. **A log call that costs microseconds** (``FastLogger``): rclpy's ``RcutilsLogger.log`` finds
   its caller with ``inspect.getframeinfo`` twice per call, which reads the caller's source file
   (``realpath``, ~28 ``lstat`` calls): 420-460 us a line here, also for a throttled line that
   is then not written. A walker node's mid-stance progress line made the tick after every
   mid-stance late in realtime mode at 1 kHz, and a flood of rejected or accepted messages cost
   that much per message. ``FastLogger`` checks the severity and calls the same C function,
   ``rclpy_logging_rcutils_log(severity, name, message, function, file, line)``, with the
   caller's frame from ``sys._getframe``; it throttles by call site itself. A call with another
   of rclpy's filters (``once``, ``skip_first``) goes to rclpy's logger, which takes as its
   caller the first frame outside the files in ``rclpy.impl.rcutils_logger._internal_callers``
   (a list rclpy keeps open to third parties); this file is added to it, so such a call is
   credited to its own call site, not to ``FastLogger``'s.

Checked against rclpy ``RCLPY_CHECKED`` (ROS 2 Kilted, the PyPI wheel ``ros-rclpy``).
"""

from __future__ import annotations

import sys
import time
from typing import Any

from rclpy.logging import LoggingSeverity
from rclpy.node import Node

#: the rclpy release every patch here was checked against (``rclpy_version()`` is the installed)
RCLPY_CHECKED = "9.1.2"


def rclpy_version() -> str | None:
    """The installed rclpy's version: from the PyPI wheel's metadata (``ros-rclpy``), else from
    the ament index's ``package.xml`` (a ROS 2 install); None if neither says."""
    from importlib import metadata

    try:
        return metadata.version("ros-rclpy")
    except metadata.PackageNotFoundError:
        pass
    try:
        import re
        from pathlib import Path

        from ament_index_python.packages import get_package_share_directory

        xml = (Path(get_package_share_directory("rclpy")) / "package.xml").read_text()
        found = re.search(r"<version>([^<]+)</version>", xml)
        return found.group(1).strip() if found else None
    except Exception:  # no ament index, no rclpy in it, no readable package.xml
        return None


def activate_ros_time(clock) -> None:
    """Switch ``clock`` (a ``ROSClock``) to ROS time: it reads its override (0 until one is set)
    instead of the system time (patch 2)."""
    clock._set_ros_time_is_active(True)


def keep_ros_time_active(clock) -> None:
    """Keep ``clock`` on ROS time whatever rclpy's time source asks (patch 2): for a node that
    sets its own sim time and runs with ``use_sim_time`` false, whose clock the time source would
    otherwise switch back to wall time (measured: the simulator's
    'start_type_description_service' parameter event stamped in wall time, in the bag)."""
    enable = clock._set_ros_time_is_active
    clock._set_ros_time_is_active = lambda _enabled: enable(True)


class SimTimeNode(Node):
    """A node whose clock is ROS (sim) time from its very first stamp (patch 1).

    rclpy's ``Node.__init__`` creates the node's clock and then declares ``use_sim_time``, which
    publishes a parameter event stamped by that clock - in wall time, before the time source has
    switched the clock to /clock. Here the clock is switched on (at sim time 0) the moment it is
    created, so every stamp a walker node makes is sim time; the time source then keeps it so
    (or turns it off if the node was started with ``use_sim_time: false``). A subclass with
    ``USE_SIM_TIME = None`` sets its clock itself and keeps it on ROS time for good.
    """

    @property
    def _clock(self):
        return self.__dict__["_walker_clock"]

    @_clock.setter
    def _clock(self, clock) -> None:
        activate_ros_time(clock)
        if getattr(type(self), "USE_SIM_TIME", True) is None:
            keep_ros_time_active(clock)
        self.__dict__["_walker_clock"] = clock


def parameter_overrides(node: Node) -> dict[str, Any]:
    """The parameter values given to ``node`` (command line, parameter files, the constructor's
    ``parameter_overrides``) by name, as ``rclpy.parameter.Parameter``: a copy (patch 3)."""
    return dict(getattr(node, "_parameter_overrides", {}))


def set_parameter_override(node: Node, parameter) -> None:
    """Make ``parameter`` (an ``rclpy.parameter.Parameter``) the given value that
    ``declare_parameter`` of its name takes (patch 3)."""
    node._parameter_overrides[parameter.name] = parameter


def clock_subscription(node: Node):
    """rclpy's own /clock subscription of ``node`` (``use_sim_time`` true), or None (patch 4)."""
    return getattr(getattr(node, "_time_source", None), "_clock_sub", None)


class FastLogger:
    """A node's rclpy logger with rclpy's per-call cost taken out (patch 5).

    ``debug`` .. ``fatal`` and ``log`` write what rclpy's would (the logger's name, severity,
    message and the calling function, file and line, through rcutils: the console, the log file
    and /rosout), with ``throttle_duration_sec`` kept per call site (the first call writes;
    later ones only once that many seconds of steady time have passed since the last written).
    rclpy's other filters (``once``, ``skip_first``) and everything else go to rclpy's logger."""

    def __init__(self, inner) -> None:
        import os

        from rclpy.impl import rcutils_logger
        from rclpy.impl.implementation_singleton import rclpy_implementation

        here = os.path.realpath(__file__)
        if here not in rcutils_logger._internal_callers:
            rcutils_logger._internal_callers.append(here)
        self._inner = inner
        self._write = rclpy_implementation.rclpy_logging_rcutils_log
        self._last_written: dict[tuple, float] = {}

    def __getattr__(self, name: str):
        return getattr(self._inner, name)

    def _log(self, message: str, severity, kwargs: dict) -> bool:
        throttle = kwargs.pop("throttle_duration_sec", None)
        if kwargs:  # another rclpy filter: rclpy's logger (slow, correct)
            if throttle is not None:
                kwargs["throttle_duration_sec"] = throttle
            return self._inner.log(message, severity, **kwargs)
        if not self._inner.is_enabled_for(severity):
            return False
        frame = sys._getframe(2)  # the caller of debug/info/...
        if throttle is not None:
            site = (frame.f_code, frame.f_lasti)
            now = time.monotonic()
            last = self._last_written.get(site)
            if last is not None and now - last < throttle:
                return False
            self._last_written[site] = now
        code = frame.f_code
        self._write(
            int(severity), self._inner.name, message, code.co_name, code.co_filename, frame.f_lineno
        )
        return True

    def log(self, message: str, severity, **kwargs) -> bool:
        if "name" in kwargs:  # under another logger's name: rclpy's logger
            return self._inner.log(message, severity, **kwargs)
        return self._log(message, severity, kwargs)

    def debug(self, message: str, **kwargs) -> bool:
        return self._log(message, LoggingSeverity.DEBUG, kwargs)

    def info(self, message: str, **kwargs) -> bool:
        return self._log(message, LoggingSeverity.INFO, kwargs)

    def warning(self, message: str, **kwargs) -> bool:
        return self._log(message, LoggingSeverity.WARN, kwargs)

    warn = warning

    def error(self, message: str, **kwargs) -> bool:
        return self._log(message, LoggingSeverity.ERROR, kwargs)

    def fatal(self, message: str, **kwargs) -> bool:
        return self._log(message, LoggingSeverity.FATAL, kwargs)
