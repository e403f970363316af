"""Declared parameters: each with a type, a description and an allowed range or set of values.

A node lists its parameters as ``ParamSpec`` entries and calls ``declare_all``. Every value (from
the defaults, ``--params-file`` YAML or ``-p name:=value``) is checked before the node does
anything; a bad one raises ``ConfigError`` naming the parameter, the value and what is allowed, and
the node exits at start. A parameter given for this node that it does not declare is an error too
(a typo must not silently fall back to a default) - given for this node: with ``-p`` or in a
parameters-file section that names it (``/walker/sim``, ``/**/sim``). A section for every node
(``/**``, ``/walker/*``) may hold parameters some nodes do not have: those nodes ignore them, as
ROS nodes do.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)

from walker_ros.core.control.dclf import DclfParams
from walker_ros.core.declared import Declaration, declaration
from walker_ros.core.sim.scenario import MAX_SENSOR_NOISE_RAD
from walker_ros.core.sim.sensors import DEFAULT_FOOT_MASS_KG


class ConfigError(ValueError):
    """A node's configuration cannot be used; the message says which parameter and why."""


@dataclass(frozen=True)
class ParamSpec:
    name: str
    default: Any  # float, int, bool, str or list[str]; its type is the parameter's type
    description: str
    range: tuple[float, float] | None = None  # inclusive bounds for numbers
    choices: tuple[str, ...] | None = None  # allowed strings
    dynamic: bool = False  # may be changed while the node runs (ranges still enforced)
    #: when not given, the value comes from the scenario (the node's ``scenario`` parameter)
    from_scenario: Callable[[Any], Any] | None = field(default=None, compare=False)
    unit: str = ""  # "" for a dimensionless number, a string or where the name says it (_s, _hz)
    #: the core field this parameter is (its default, range, unit and description come from it)
    core: Declaration | None = field(default=None, compare=False)

    @classmethod
    def of(
        cls,
        owner: type,
        field_name: str,
        name: str | None = None,
        *,
        dynamic: bool = False,
        from_scenario: Callable[[Any], Any] | None = None,
    ) -> ParamSpec:
        """The parameter that is the core field ``owner.field_name`` (``core.declared``): its
        default, range or values, unit and description are that field's declaration; ``name``
        the node's name for it (default: the field's)."""
        d = declaration(owner, field_name)
        return cls(
            name or field_name,
            d.default,
            d.description,
            d.range,
            d.choices,
            dynamic,
            from_scenario,
            d.unit,
            d,
        )

    @property
    def ros_type(self) -> int:
        d = self.default
        if isinstance(d, bool):
            return ParameterType.PARAMETER_BOOL
        if isinstance(d, int):
            return ParameterType.PARAMETER_INTEGER
        if isinstance(d, float):
            return ParameterType.PARAMETER_DOUBLE
        if isinstance(d, str):
            return ParameterType.PARAMETER_STRING
        if isinstance(d, list | tuple):
            return ParameterType.PARAMETER_STRING_ARRAY
        raise TypeError(f"unsupported default for {self.name}: {d!r}")

    def default_text(self) -> str:
        return "from the scenario" if self.from_scenario is not None else repr(self.default)

    def allowed(self) -> str:
        if self.range is not None:
            lo, hi = self.range
            return f"{_fmt(lo)} .. {_fmt(hi)}"
        if self.choices is not None:
            return " | ".join(self.choices)
        return {
            ParameterType.PARAMETER_BOOL: "true | false",
            ParameterType.PARAMETER_INTEGER: "an integer",
            ParameterType.PARAMETER_DOUBLE: "a finite number",
            ParameterType.PARAMETER_STRING: "a string",
            ParameterType.PARAMETER_STRING_ARRAY: "a list of strings",
        }[self.ros_type]

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(
            name=self.name,
            type=self.ros_type,
            description=self.description,
            read_only=not self.dynamic,
        )
        if self.range is not None:
            lo, hi = self.range
            if self.ros_type == ParameterType.PARAMETER_INTEGER:
                d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
            else:
                d.floating_point_range = [
                    FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)
                ]
        if self.choices is not None:
            d.additional_constraints = "one of: " + ", ".join(self.choices)
        return d

    def check(self, value: Any) -> Any:
        """The value if allowed, else ``ConfigError`` with the name, the value and the range."""
        bad = f"parameter '{self.name}' = {value!r} is not allowed; allowed: {self.allowed()}"
        bad += f" ({self.description})"
        t = self.ros_type
        if t == ParameterType.PARAMETER_DOUBLE:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(bad)
            value = float(value)
            if not math.isfinite(value):
                raise ConfigError(bad)
        elif t == ParameterType.PARAMETER_INTEGER:
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigError(bad)
        elif t == ParameterType.PARAMETER_BOOL:
            if not isinstance(value, bool):
                raise ConfigError(bad)
        elif t == ParameterType.PARAMETER_STRING:
            if not isinstance(value, str):
                raise ConfigError(bad)
        elif t == ParameterType.PARAMETER_STRING_ARRAY:
            if not isinstance(value, list | tuple) or not all(isinstance(v, str) for v in value):
                raise ConfigError(bad)
            value = list(value)
        if self.range is not None and not self.range[0] <= value <= self.range[1]:
            raise ConfigError(bad)
        if self.choices is not None and value not in self.choices:
            raise ConfigError(bad)
        return value


def _fmt(x: float) -> str:
    return f"{x:g}"


@dataclass
class GivenParameters:
    """Which parameter names the command line gives a node, and how: ``own`` (``-p``, or a
    parameters-file section naming the node) or only through a wildcard section."""

    own: set[str] = field(default_factory=set)
    wildcard: set[str] = field(default_factory=set)


_COMMAND_LINE: list[str] = []


def set_command_line(args: list[str]) -> None:
    """The process's arguments (``run_node`` sets them), read by ``declare_all``."""
    _COMMAND_LINE[:] = list(args)


def command_line() -> list[str]:
    return list(_COMMAND_LINE)


def _flatten(d: dict, prefix: str = "") -> set[str]:
    out: set[str] = set()
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out |= _flatten(v, name + ".")
        else:
            out.add(name)
    return out


def _sections(data: dict, path: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], set[str]]]:
    """(node-name components, parameter names) of every ``ros__parameters`` block of a file."""
    out = []
    for k, v in data.items():
        if not isinstance(v, dict):
            continue
        if k == "ros__parameters":
            out.append((path, _flatten(v)))
        else:
            out += _sections(v, (*path, *(c for c in str(k).split("/") if c)))
    return out


def node_pattern_matches(components: tuple[str, ...], fqn: str) -> bool:
    """Whether a parameters-file node name (``/**``, ``/**/sim``, ``/walker/*``) matches ``fqn``,
    with rcl's rules: ``*`` is one name, ``**`` any number of them."""
    regex = "".join(
        "(/[^/]+)*" if c == "**" else "/[^/]+" if c == "*" else "/" + re.escape(c)
        for c in components
    )
    return re.fullmatch(regex, fqn) is not None


def given_parameters(args: list[str], fqn: str) -> GivenParameters:
    """What ``args`` (their ``--ros-args`` sections) give the node ``fqn``."""
    import yaml

    name = fqn.rsplit("/", 1)[-1]
    given = GivenParameters()
    in_ros, i = False, 0
    while i < len(args):
        a = args[i]
        if a == "--ros-args":
            in_ros = True
        elif a == "--":
            in_ros = False
        elif in_ros and a in ("-p", "--param") and i + 1 < len(args):
            target = args[i + 1].partition(":=")[0]
            node, sep, pname = target.rpartition(":")
            if not sep or node == name:
                given.own.add(pname)
            i += 1
        elif in_ros and a == "--params-file" and i + 1 < len(args):
            try:
                with open(args[i + 1]) as f:
                    data = yaml.safe_load(f) or {}
            except (OSError, yaml.YAMLError):
                data = {}  # rcl has already said what is wrong with it
            for comps, names in _sections(data if isinstance(data, dict) else {}):
                if not node_pattern_matches(comps, fqn):
                    continue
                if comps and comps[-1] in ("*", "**"):
                    given.wildcard |= names
                else:
                    given.own |= names
            i += 1
        i += 1
    return given


def declare_all(
    node, specs: list[ParamSpec], defaults: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Declare ``specs`` on ``node`` and return the checked values by name; ``defaults`` replace
    the specs' own defaults (the values a node takes from its scenario).

    Values are validated here (not only by rclpy's descriptor checks) so that a type mismatch, a
    NaN or an out-of-range value all give the same clear message.
    """
    defaults = defaults or {}
    from rclpy.parameter import Parameter

    from walker_ros.ros.rclpy_compat import parameter_overrides, set_parameter_override

    overrides = parameter_overrides(node)
    known = {s.name for s in specs} | {"use_sim_time", "start_type_description_service"}
    unknown = sorted(n for n in overrides if n not in known and not n.startswith("qos_overrides."))
    args = getattr(node, "node_args", None)
    given = given_parameters(
        _COMMAND_LINE if args is None else args, node.get_fully_qualified_name()
    )
    ignored = [u for u in unknown if u in given.wildcard and u not in given.own]
    unknown = [u for u in unknown if u not in ignored]
    if ignored:  # meant for other nodes (a "/**" section): ignored, as ROS nodes do
        node.get_logger().debug(f"not a parameter of this node, ignored: {', '.join(ignored)}")
    if unknown:
        raise ConfigError(
            f"unknown parameter(s) {', '.join(repr(u) for u in unknown)} for node "
            f"'{node.get_name()}'; known: {', '.join(sorted(s.name for s in specs))}"
        )
    values: dict[str, Any] = {}
    for s in specs:
        given = overrides.get(s.name)
        default = defaults.get(s.name, s.default)
        raw = given.value if given is not None else default
        if given is not None and given.type_ == Parameter.Type.NOT_SET:
            raw = default
        value = s.check(raw)
        # Declare with the checked value (ints given for doubles are converted here).
        if given is not None:
            set_parameter_override(node, Parameter(s.name, Parameter.Type(s.ros_type), value))
        node.declare_parameter(s.name, value, s.descriptor())
        values[s.name] = value
    return values


def given_value(node, name: str) -> Any | None:
    """The value the command line or a parameters file gives ``name`` (None: not given)."""
    from rclpy.parameter import Parameter

    from walker_ros.ros.rclpy_compat import parameter_overrides

    given = parameter_overrides(node).get(name)
    if given is None or given.type_ == Parameter.Type.NOT_SET:
        return None
    return given.value


# Parameters every node of the stack shares (config/walker.yaml, section "/**").
CONTROL_RATE = ParamSpec(
    "control_rate_hz", 200.0, "control ticks per second of sim time", (1.0, 10000.0)
)
LEG_LENGTH = ParamSpec(
    "leg_length_m", 1.0, "leg length l: sets the time scale sqrt(l/g)", (0.01, 100.0)
)
GRAVITY = ParamSpec(
    "gravity_m_s2", 9.81, "gravity g: sets the time scale sqrt(l/g)", (0.01, 1000.0)
)
FOOT_MASS = ParamSpec(
    "foot_mass_kg",
    DEFAULT_FOOT_MASS_KG,
    "swing-foot mass m: hip torques in N m (walker_msgs/HipTorque, the joint state's effort) "
    "are the model's torque tau x m g l (the same value for sim_node and swing_controller)",
    (1e-6, 1e6),
)
SENSOR_NOISE = ParamSpec(
    "sensor_noise_std_rad",
    0.0,
    "std of joint-angle noise (velocity noise is 10x)",
    (0.0, MAX_SENSOR_NOISE_RAD),  # the scenario's limit
)
PHI_MIN = ParamSpec.of(DclfParams, "phi_min_rad", "phi_strike_min_rad")
PHI_MAX = ParamSpec.of(DclfParams, "phi_max_rad", "phi_strike_max_rad")
PUSH_OFF_MAX = ParamSpec.of(DclfParams, "push_off_max")
SCENARIO = ParamSpec(
    "scenario",
    "paper_2_changing_slope",
    "scenario file, or the name of a shipped one (config/scenarios/); the values a node takes "
    "from it are read from this file unless given (the launcher gives them)",
)
EXIT_ON_RUN_END = ParamSpec(
    "exit_on_run_end",
    True,
    "end this node (status 0) when the simulator ends its run (walker_msgs/RunEnd on "
    "/walker/run_end); false: keep running until stopped",
)
TIME_SCALE = [CONTROL_RATE, LEG_LENGTH, GRAVITY]
SHARED = [*TIME_SCALE, SENSOR_NOISE]  # declared by every node (config/walker.yaml "/**")
STEP_LIMITS = [PHI_MIN, PHI_MAX, PUSH_OFF_MAX]


def check_step_limits(values: dict[str, Any]) -> None:
    if not values["phi_strike_min_rad"] < values["phi_strike_max_rad"]:
        raise ConfigError(
            f"parameters 'phi_strike_min_rad' = {values['phi_strike_min_rad']} and "
            f"'phi_strike_max_rad' = {values['phi_strike_max_rad']}: the minimum must be below "
            "the maximum"
        )
