"""Declared parameters: each with a type, a description and an allowed range or set of values.

A node lists its parameters as ``ParamSpec`` entries and calls ``declare_all``. Every value (from
the defaults, ``--params-file`` YAML or ``-p name:=value``) is checked before the node does
anything; a bad one raises ``ConfigError`` naming the parameter, the value and what is allowed, and
the node exits at start. A parameter given for this node that it does not declare is an error too
(a typo must not silently fall back to a default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)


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


def declare_all(node, specs: list[ParamSpec]) -> dict[str, Any]:
    """Declare ``specs`` on ``node`` and return the checked values by name.

    Values are validated here (not only by rclpy's descriptor checks) so that a type mismatch, a
    NaN or an out-of-range value all give the same clear message.
    """
    from rclpy.parameter import Parameter

    overrides = dict(getattr(node, "_parameter_overrides", {}))
    known = {s.name for s in specs} | {"use_sim_time", "start_type_description_service"}
    unknown = sorted(n for n in overrides if n not in known and not n.startswith("qos_overrides."))
    if unknown:
        raise ConfigError(
            f"unknown parameter(s) {', '.join(repr(u) for u in unknown)} for node "
            f"'{node.get_name()}'; known: {', '.join(sorted(s.name for s in specs))}"
        )
    values: dict[str, Any] = {}
    for s in specs:
        given = overrides.get(s.name)
        raw = given.value if given is not None else s.default
        if given is not None and given.type_ == Parameter.Type.NOT_SET:
            raw = s.default
        value = s.check(raw)
        # Declare with the checked value (ints given for doubles are converted here).
        if given is not None:
            overrides_dict = node._parameter_overrides
            overrides_dict[s.name] = Parameter(s.name, Parameter.Type(s.ros_type), value)
        node.declare_parameter(s.name, value, s.descriptor())
        values[s.name] = value
    return values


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
SENSOR_NOISE = ParamSpec(
    "sensor_noise_std_rad", 0.0, "std of joint-angle noise (velocity noise is 10x)", (0.0, 0.1)
)
PHI_MIN = ParamSpec(
    "phi_strike_min_rad",
    -1.0,
    "longest step: most negative hip angle at strike",
    (-1.5, -0.01),
)
PHI_MAX = ParamSpec(
    "phi_strike_max_rad",
    -0.05,
    "shortest step: least negative hip angle at strike",
    (-1.5, -0.01),
)
PUSH_OFF_MAX = ParamSpec("push_off_max", 0.6, "largest push-off impulse (M sqrt(g l))", (0.0, 2.0))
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
