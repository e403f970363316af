"""Every use of a private rclpy API in walker_ros, in one place.

rclpy gives no public way to do four things the nodes need; each is done here, by the internal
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

Checked against rclpy ``RCLPY_CHECKED`` (ROS 2 Kilted, the PyPI wheel ``ros-rclpy``).
"""

from __future__ import annotations

from typing import Any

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
