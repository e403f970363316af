"""Scenario files (YAML): what a run walks on, how it starts, what disturbs it.

Keys (all optional except ``steps``)::

    name: text
    steps: 60                      # mid-stances to walk after step 0
    lambda: 0.5                    # DCLF convergence rate, 0 < lambda < 1
    slope: 0.009                   # constant slope (rad, > 0 downhill), or instead:
    slope_profile: [{from_step: 0, slope: 0.001}, {from_step: 5, slope: 0.005}]
    initial: {theta_dot_mid: -0.1} # start at mid-stance with that velocity (step 0)
    disturbances: [{step: 1, impulse: 0.02}]   # hip impulse at that mid-stance (push > 0)
    reference: robust              # robust | eq21 | exact | fixed (see below)
    theta_dot_ref: -0.06           # with reference: fixed
    control: dclf                  # dclf | passive
    push_off: contact              # contact | mid_stance (default: contact with robust,
                                   # mid_stance with the paper's references)
    swing_planner: clearance       # clearance | cubic (see below)

``reference: robust`` (the default) is the walker that keeps walking when the ground changes in
either direction (README "Robust walking"): the push-off of each step is chosen at its contact,
with the ground just measured (``dclf.contact_push_off``). ``eq21``, ``exact`` and ``fixed`` are
the paper's walker (sec. 3.5) with the push-off chosen at mid-stance, unchanged; the paper
scenario files name theirs.

``swing_planner: clearance`` (the default) is the swing-leg constraint that keeps the swing foot
above the ground from strike to strike (``swing_constraint``); the walk then starts at mid-stance
with the legs passing on that constraint (phi = 0). ``cubic`` is the paper's swing plan (sec. 3.3,
passive from the strike to mid-stance), whose foot may dip below the ground (its Fig. 13): the
paper scenario files select it.

Files are read as UTF-8 text of at most ``MAX_FILE_BYTES`` with a YAML loader that constructs no
objects (``yaml.SafeLoader``) and refuses anchors and aliases (a "billion laughs" alias bomb
expands a kilobyte into gigabytes) and nesting deeper than ``MAX_DEPTH``. A malformed file raises
``ScenarioError`` naming the key and what was expected.

Limits, and why:

- ``|slope| <= MAX_SLOPE_RAD`` (0.25 rad): the start state on flat and uphill ground, and downhill
  where no passive gait exists, is the nominal gait (sec. 3.4), which ``nominal_gait`` solves only
  for |slope| < 0.2569 rad; with a wider bracket its root exists further, but the run does not:
  downhill from 0.26 rad the walker leaves the ground at step 0, uphill at 0.3 rad the swing
  planner cannot reach the commanded strike angle (measured; README "Scenario limits").
- ``steps <= MAX_STEPS`` (20,000): ``walker_sim`` keeps every control tick in memory (about
  0.09 MB per step, 1.9 GB at the cap) and a stack bag grows by about 0.1 MB per step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from walker_ros.core.control.gait_supervisor import REFERENCE_MODES
from walker_ros.core.control.swing_constraint import DEFAULT_PLANNER, PLANNERS
from walker_ros.core.dynamics.terrain import SlopeProfile

CONTROL_MODES = ("dclf", "passive")
PUSH_OFF_TIMINGS = ("contact", "mid_stance")
DEFAULT_REFERENCE = "robust"
MAX_FILE_BYTES = 1024 * 1024  # the shipped scenarios are under 1 kB
MAX_DEPTH = 16  # nesting of YAML collections (a scenario needs 3)
MAX_STEPS = 20_000
MAX_SLOPE_RAD = 0.25
MAX_NAME_CHARS = 200
_KEYS = {
    "name",
    "description",
    "steps",
    "lambda",
    "slope",
    "slope_profile",
    "initial",
    "disturbances",
    "reference",
    "theta_dot_ref",
    "control",
    "push_off",
    "swing_planner",
}


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the key."""


@dataclass(frozen=True)
class Disturbance:
    step: int
    impulse: float


@dataclass(frozen=True)
class Scenario:
    name: str
    steps: int
    lambda_: float
    terrain: SlopeProfile
    theta_dot_mid_0: float | None  # None: the passive (or nominal) gait of the start slope
    disturbances: tuple[Disturbance, ...]
    reference: str
    theta_dot_ref: float | None
    control: str
    push_off_at_contact: bool = False  # choose each push-off at its contact (``push_off``)
    swing_planner: str = DEFAULT_PLANNER  # ``swing_control.PLANNERS``

    def with_overrides(
        self, lambda_: float | None = None, steps: int | None = None, passive: bool = False
    ) -> Scenario:
        from dataclasses import replace

        out = self
        if lambda_ is not None:
            out = replace(out, lambda_=_lambda(lambda_, "--lambda"))
        if steps is not None:
            out = replace(out, steps=_positive_int(steps, "--steps"))
        if passive:
            out = replace(out, control="passive")
        return out


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(f"scenario key '{key}': expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ScenarioError(f"scenario key '{key}': expected a finite number, got {value!r}")
    return v


def _positive_int(value: Any, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_STEPS:
        raise ScenarioError(
            f"scenario key '{key}': expected an integer in [1, {MAX_STEPS}] (a longer run does "
            f"not fit in memory: walker_sim keeps every tick), got {_short(value)}"
        )
    return value


def _step_index(value: Any, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_STEPS:
        raise ScenarioError(
            f"scenario key '{key}': expected a step index in [0, {MAX_STEPS}], got {_short(value)}"
        )
    return value


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _text(value: Any, key: str) -> str:
    if not isinstance(value, str) or len(value) > MAX_NAME_CHARS:
        raise ScenarioError(
            f"scenario key '{key}': expected text of at most {MAX_NAME_CHARS} characters, "
            f"got {_short(value)}"
        )
    return value


def _lambda(value: Any, key: str) -> float:
    v = _number(value, key)
    if not 0.0 < v < 1.0:
        raise ScenarioError(f"scenario key '{key}': expected 0 < lambda < 1, got {v}")
    return v


def _slope(value: Any, key: str) -> float:
    v = _number(value, key)
    if not -MAX_SLOPE_RAD <= v <= MAX_SLOPE_RAD:
        raise ScenarioError(
            f"scenario key '{key}': expected a slope in [-{MAX_SLOPE_RAD}, {MAX_SLOPE_RAD}] rad "
            f"(steeper, the start gait has no solution), got {v}"
        )
    return v


def parse_scenario(data: Any, name: str = "scenario") -> Scenario:
    """Validate a scenario mapping (as loaded from YAML)."""
    if not isinstance(data, dict):
        raise ScenarioError(
            f"{name}: expected a mapping of scenario keys, got {type(data).__name__}"
        )
    unknown = sorted(_short(k) if not isinstance(k, str) else k for k in set(data) - _KEYS)
    if unknown:
        raise ScenarioError(
            f"scenario key '{unknown[0]}' is not known; expected one of {sorted(_KEYS)}"
        )
    if "steps" not in data:
        raise ScenarioError("scenario key 'steps' is missing: expected an integer >= 1")
    steps = _positive_int(data["steps"], "steps")
    lam = _lambda(data.get("lambda", 0.5), "lambda")
    if "slope" in data and "slope_profile" in data:
        raise ScenarioError("scenario keys 'slope' and 'slope_profile': give one, not both")
    if "slope_profile" in data:
        prof = data["slope_profile"]
        if not isinstance(prof, list) or not prof:
            raise ScenarioError("scenario key 'slope_profile': expected a non-empty list")
        changes = []
        for i, item in enumerate(prof):
            key = f"slope_profile[{i}]"
            if not isinstance(item, dict) or set(item) != {"from_step", "slope"}:
                raise ScenarioError(f"scenario key '{key}': expected {{from_step, slope}}")
            changes.append(
                (
                    _step_index(item["from_step"], key + ".from_step"),
                    _slope(item["slope"], key + ".slope"),
                )
            )
        try:
            terrain = SlopeProfile(tuple(changes))
        except ValueError as exc:
            raise ScenarioError(f"scenario key 'slope_profile': {exc}") from exc
    else:
        terrain = SlopeProfile.constant(_slope(data.get("slope", 0.009), "slope"))
    theta_dot_0: float | None = None
    if "initial" in data:
        init = data["initial"]
        if not isinstance(init, dict) or set(init) - {"theta_dot_mid"}:
            raise ScenarioError("scenario key 'initial': expected {theta_dot_mid: number}")
        if "theta_dot_mid" in init:
            theta_dot_0 = _number(init["theta_dot_mid"], "initial.theta_dot_mid")
            if not -1.0 < theta_dot_0 < 0.0:
                raise ScenarioError(
                    "scenario key 'initial.theta_dot_mid': expected -1 < value < 0 "
                    f"(walking forward, feet on the ground), got {theta_dot_0}"
                )
    dist = []
    raw = data.get("disturbances", []) or []
    if not isinstance(raw, list):
        raise ScenarioError("scenario key 'disturbances': expected a list of {step, impulse}")
    for i, item in enumerate(raw):
        key = f"disturbances[{i}]"
        if not isinstance(item, dict) or set(item) != {"step", "impulse"}:
            raise ScenarioError(f"scenario key '{key}': expected {{step, impulse}}")
        imp = _number(item["impulse"], key + ".impulse")
        if abs(imp) > 1.0:
            raise ScenarioError(f"scenario key '{key}.impulse': expected |impulse| <= 1, got {imp}")
        dist.append(Disturbance(_step_index(item["step"], key + ".step"), imp))
    reference = data.get("reference", DEFAULT_REFERENCE)
    if reference not in REFERENCE_MODES:
        raise ScenarioError(
            f"scenario key 'reference': expected one of {REFERENCE_MODES}, got {reference!r}"
        )
    tdr = None
    if "theta_dot_ref" in data:
        tdr = _number(data["theta_dot_ref"], "theta_dot_ref")
        if not -1.0 < tdr < 0.0:
            raise ScenarioError(f"scenario key 'theta_dot_ref': expected -1 < value < 0, got {tdr}")
    control = data.get("control", "dclf")
    if control not in CONTROL_MODES:
        raise ScenarioError(
            f"scenario key 'control': expected one of {CONTROL_MODES}, got {control!r}"
        )
    if "description" in data and not isinstance(data["description"], str):
        raise ScenarioError(
            f"scenario key 'description': expected text, got {_short(data['description'])}"
        )
    timing = data.get("push_off", "contact" if reference == "robust" else "mid_stance")
    if timing not in PUSH_OFF_TIMINGS:
        raise ScenarioError(
            f"scenario key 'push_off': expected one of {PUSH_OFF_TIMINGS}, got {timing!r}"
        )
    planner = data.get("swing_planner", DEFAULT_PLANNER)
    if planner not in PLANNERS:
        raise ScenarioError(
            f"scenario key 'swing_planner': expected one of {PLANNERS}, got {_short(planner)}"
        )
    return Scenario(
        name=_text(data["name"], "name") if "name" in data else name,
        steps=steps,
        lambda_=lam,
        terrain=terrain,
        theta_dot_mid_0=theta_dot_0,
        disturbances=tuple(dist),
        reference=reference,
        theta_dot_ref=tdr,
        control=control,
        push_off_at_contact=timing == "contact",
        swing_planner=planner,
    )


class _StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses anchors, aliases and deep nesting (so the parsed data is
    never larger than the text)."""

    def __init__(self, stream) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        event = self.peek_event()
        line = event.start_mark.line + 1 if event.start_mark is not None else "?"
        if isinstance(event, yaml.AliasEvent):
            raise ScenarioError(
                f"alias '*{event.anchor}' at line {line}: anchors and aliases are not allowed in "
                "scenario files"
            )
        if getattr(event, "anchor", None) is not None:
            raise ScenarioError(
                f"anchor '&{event.anchor}' at line {line}: anchors and aliases are not allowed in "
                "scenario files"
            )
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise ScenarioError(f"line {line}: nested deeper than {MAX_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def bounded_yaml(text: str, max_nodes: int = 100_000) -> Any:
    """YAML text parsed without object construction (``yaml.SafeLoader``), allowing anchors and
    aliases but refusing a document that would expand to more than ``max_nodes`` nodes (an alias
    bomb) or that nests deeper than Python can follow; raises ``ScenarioError``. For YAML written
    by other tools that may use aliases (rosbag2's ``metadata.yaml``, QoS in a bag's channels)."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        size = _expanded_size(node, {}, max_nodes)
        if size > max_nodes:
            raise ScenarioError(f"the YAML expands to more than {max_nodes} nodes (aliases)")
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"not valid YAML: {exc}") from None
    except RecursionError:
        raise ScenarioError("the YAML is nested too deeply") from None
    finally:
        loader.dispose()


def _expanded_size(node: yaml.Node, memo: dict[int, int], limit: int) -> int:
    """Nodes in ``node`` with every alias expanded (shared nodes are counted once per use)."""
    known = memo.get(id(node))
    if known is not None:
        return known
    total = 1
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            total += _expanded_size(k, memo, limit) + _expanded_size(v, memo, limit)
            if total > limit:
                break
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            total += _expanded_size(item, memo, limit)
            if total > limit:
                break
    memo[id(node)] = total
    return total


def scenario_data(raw: bytes, source: str) -> Any:
    """The YAML mapping of a scenario file's bytes (``source`` names it in errors): at most
    ``MAX_FILE_BYTES``, UTF-8, no anchors or aliases, no object construction."""
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError(
            f"{source}: {len(raw)} bytes is more than a scenario may hold ({MAX_FILE_BYTES})"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"{source} is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})"
        ) from None
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source} is not valid YAML: {exc}") from None


def parse_scenario_bytes(raw: bytes, source: str, name: str = "scenario") -> Scenario:
    """A scenario from a file's bytes (e.g. the copy attached to a bag)."""
    return parse_scenario(scenario_data(raw, source), name)


def read_scenario_bytes(path: str | Path) -> bytes:
    """A scenario file's bytes, refusing a file larger than ``MAX_FILE_BYTES`` before reading."""
    p = Path(path)
    try:
        with p.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario file {p}: {exc.strerror}") from exc
    if len(raw) > MAX_FILE_BYTES:
        size = p.stat().st_size
        raise ScenarioError(
            f"scenario file {p}: {size} bytes is more than a scenario may hold ({MAX_FILE_BYTES})"
        )
    return raw


def load_scenario(path: str | Path) -> Scenario:
    p = Path(path)
    return parse_scenario_bytes(read_scenario_bytes(p), f"scenario file {p}", p.stem)
