"""The one declaration of each configurable quantity: default, allowed range (or values), unit and
description, on the field of the core dataclass that uses it (``declared`` puts them in the
field's metadata).

Everything else reads them from there: the core checks its own dataclasses with ``check_fields``;
the node parameter tables (``walker_ros.ros.node_params``, through ``ParamSpec.of``), the
launcher overlay (``walker_stack_params --lambda``), the scenario reader and the generated page
``docs/nodes.md`` take the default and range of a node parameter from its core field
(``declaration``). To change, say, lambda's range or default, change ``DclfParams.lambda_``
(``walker_ros/core/control/dclf.py``) and nothing else.

A quantity used by several dataclasses (the flat-slope threshold of the DCLF law, the supervisor
and the simulator's reset) is declared on one and shared with ``declared_as``.

This module imports nothing of the package (the bottom of the core's layers).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

_KEY = "walker_ros.declared"


@dataclass(frozen=True)
class Declaration:
    """What one field declares. ``range`` is inclusive; a number outside it, or a NaN, is not
    allowed. ``owner.field`` names the declaring dataclass field."""

    owner: str
    field: str
    default: Any
    description: str
    unit: str = ""  # "" for a dimensionless number or a string; "rad", "s", "rad^2", ...
    range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None

    def allowed(self) -> str:
        if self.range is not None:
            return f"{self.range[0]:g} .. {self.range[1]:g}"
        if self.choices is not None:
            return " | ".join(self.choices)
        return "any"

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is not allowed (None: it is)."""
        if self.range is not None:
            if isinstance(value, bool) or not isinstance(value, int | float):
                return f"expected a number in {self.allowed()}, got {value!r}"
            if not (math.isfinite(value) and self.range[0] <= value <= self.range[1]):
                return f"expected {self.allowed()}, got {value!r}"
        if self.choices is not None and value not in self.choices:
            return f"expected one of {self.allowed()}, got {value!r}"
        return None


def declared(
    default: Any,
    description: str,
    *,
    unit: str = "",
    range: tuple[float, float] | None = None,
    choices: tuple[str, ...] | None = None,
) -> Any:
    """A dataclass field with its declaration (its owner and name are filled in on first read)."""
    info = {"default": default, "description": description, "unit": unit}
    info |= {"range": range, "choices": choices}
    return dataclasses.field(default=default, metadata={_KEY: info})


def declared_as(owner: type, name: str) -> Any:
    """A field that shares the declaration of ``owner.name`` (the same quantity used by another
    dataclass): the same default, range, unit and description."""
    d = declaration(owner, name)
    info = {"default": d.default, "description": d.description, "unit": d.unit}
    info |= {"range": d.range, "choices": d.choices, "shared_from": d}
    return dataclasses.field(default=d.default, metadata={_KEY: info})


def declarations(cls: type) -> dict[str, Declaration]:
    """The declared fields of a dataclass, by field name."""
    out = {}
    for f in dataclasses.fields(cls):
        info = f.metadata.get(_KEY)
        if info is None:
            continue
        shared = info.get("shared_from")
        if shared is not None:
            out[f.name] = shared
            continue
        out[f.name] = Declaration(
            cls.__name__,
            f.name,
            info["default"],
            info["description"],
            info["unit"],
            info["range"],
            info["choices"],
        )
    return out


def declaration(cls: type, name: str) -> Declaration:
    """The declaration of the field ``name`` of ``cls`` (KeyError if it declares none)."""
    found = declarations(cls)
    if name not in found:
        raise KeyError(f"{cls.__name__}.{name} has no declaration")
    return found[name]


def check_fields(obj: Any) -> None:
    """ValueError naming the first declared field of ``obj`` whose value is not allowed."""
    for name, d in declarations(type(obj)).items():
        why = d.problem(getattr(obj, name))
        if why is not None:
            raise ValueError(f"{name}: {why}")
