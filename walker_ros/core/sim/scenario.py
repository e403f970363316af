"""Scenario files (YAML): what a run walks on, how it starts, what disturbs it.

Keys (all optional except ``steps``)::

    name: text
    steps: 60                      # mid-stances to walk after step 0
    lambda: 0.3                    # DCLF convergence rate (default and range: DclfParams)
    slope: 0.009                   # constant slope (rad, > 0 downhill), or instead:
    slope_profile: [{from_step: 0, slope: 0.001}, {from_step: 5, slope: 0.005}]
    initial: {theta_dot_mid: -0.1} # start at mid-stance with that velocity (step 0)
    disturbances: [{step: 1, impulse: 0.02}]   # hip impulse at that mid-stance (push > 0)
    reference: robust              # robust | eq21 | exact | fixed (see below)
    theta_dot_ref: -0.06           # with reference: fixed
    control: dclf                  # dclf | passive
    push_off: contact              # contact | mid_stance (default: contact with robust,
                                   # mid_stance with the paper's references)
    sensor_noise_std_rad: 0.001    # joint-angle noise std (rad; rate noise 10x), 0 .. 0.1
    sensor_noise_seed: 7           # seed of that noise, 0 .. 2^31 - 1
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
expands a kilobyte into gigabytes), nesting deeper than ``MAX_DEPTH``, a key given twice in one
mapping and an integer too long to convert; a FIFO or other non-regular file is refused before it
is read (``input_files``). A malformed file raises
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

from walker_ros.core.control.dclf import LAMBDA
from walker_ros.core.control.gait_supervisor import REFERENCE_MODES, SupervisorParams
from walker_ros.core.control.swing_constraint import DEFAULT_PLANNER, PLANNERS
from walker_ros.core.declared import declaration
from walker_ros.core.dynamics.terrain import SlopeProfile
from walker_ros.core.sim.input_files import InputFileError, read_regular_file

CONTROL_MODES = ("dclf", "passive")
PUSH_OFF_TIMINGS = ("contact", "mid_stance")
DEFAULT_REFERENCE = declaration(SupervisorParams, "reference_mode").default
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
    "sensor_noise_std_rad",
    "sensor_noise_seed",
    "swing_planner",
}
MAX_SENSOR_NOISE_RAD = 0.1  # also the nodes' sensor_noise_std_rad range (ros/params.py)
MAX_SEED = 2**31 - 1  # also the sim node's seed range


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
    sensor_noise_std_rad: float | None = None  # None: the run's configuration decides
    sensor_noise_seed: int | None = None
    swing_planner: str = DEFAULT_PLANNER  # ``swing_control.PLANNERS``

    def with_overrides(
        self,
        lambda_: float | None = None,
        steps: int | None = None,
        passive: bool = False,
        sensor_noise_std_rad: float | None = None,
        sensor_noise_seed: int | None = None,
    ) -> Scenario:
        from dataclasses import replace

        out = self
        if lambda_ is not None:
            out = replace(out, lambda_=_lambda(lambda_, "--lambda"))
        if steps is not None:
            out = replace(out, steps=_positive_int(steps, "--steps"))
        if passive:
            out = replace(out, control="passive")
        if sensor_noise_std_rad is not None:
            noise = _noise(sensor_noise_std_rad, "--sensor-noise")
            out = replace(out, sensor_noise_std_rad=noise)
        if sensor_noise_seed is not None:
            out = replace(out, sensor_noise_seed=_seed(sensor_noise_seed, "--seed"))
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
    if LAMBDA.problem(v) is not None:
        raise ScenarioError(f"scenario key '{key}': expected lambda {LAMBDA.allowed()}, got {v}")
    return v


def _slope(value: Any, key: str) -> float:
    v = _number(value, key)
    if not -MAX_SLOPE_RAD <= v <= MAX_SLOPE_RAD:
        raise ScenarioError(
            f"scenario key '{key}': expected a slope in [-{MAX_SLOPE_RAD}, {MAX_SLOPE_RAD}] rad "
            f"(steeper, the start gait has no solution), got {v}"
        )
    return v


def _noise(value: Any, key: str) -> float:
    v = _number(value, key)
    if not 0.0 <= v <= MAX_SENSOR_NOISE_RAD:
        raise ScenarioError(
            f"scenario key '{key}': expected 0 <= noise <= {MAX_SENSOR_NOISE_RAD} rad, got {v}"
        )
    return v


def _seed(value: Any, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise ScenarioError(
            f"scenario key '{key}': expected an integer 0 .. {MAX_SEED}, got {_short(value)}"
        )
    return value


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
    lam = _lambda(data.get("lambda", LAMBDA.default), "lambda")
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
        sensor_noise_std_rad=_noise(data["sensor_noise_std_rad"], "sensor_noise_std_rad")
        if "sensor_noise_std_rad" in data
        else None,
        sensor_noise_seed=_seed(data["sensor_noise_seed"], "sensor_noise_seed")
        if "sensor_noise_seed" in data
        else None,
        swing_planner=planner,
    )


def _line(node: yaml.Node) -> int | str:
    return node.start_mark.line + 1 if node.start_mark is not None else "?"


class _CheckedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` (no object construction) that refuses a key given twice in one mapping
    (PyYAML keeps the last silently: ``steps: 5`` then ``steps: 20`` walked 20 steps) and an
    integer too long for Python to convert (more than 4,300 digits: a ``ValueError`` deep in the
    loader otherwise), each with a ``ScenarioError`` naming the line."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            first: dict[Any, yaml.Node] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    earlier = first.setdefault(key, key_node)
                except TypeError:
                    continue  # an unhashable key: the base class says so
                if earlier is not key_node:
                    raise ScenarioError(
                        f"key {_short(key)} at line {_line(key_node)} is given twice (first at "
                        f"line {_line(earlier)}); give each key once"
                    )
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):
        try:
            return super().construct_yaml_int(node)
        except ValueError:
            digits = sum(c.isdigit() for c in str(node.value))
            raise ScenarioError(
                f"line {_line(node)}: an integer of {digits} digits is too long to read"
            ) from None


_CheckedLoader.add_constructor("tag:yaml.org,2002:int", _CheckedLoader.construct_yaml_int)


class _StrictLoader(_CheckedLoader):
    """``_CheckedLoader`` that also refuses anchors, aliases and deep nesting (so the parsed data
    is never larger than the text): the loader of every YAML text a user gives (scenario files,
    parameter values)."""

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
    bomb), that nests deeper than Python can follow, gives a key twice or holds an integer too
    long to convert; raises ``ScenarioError``. For YAML written by other tools that may use
    aliases (rosbag2's ``metadata.yaml``, QoS in a bag's channels)."""
    try:  # the reader checks the text as it is built (NUL bytes raise here)
        loader = _CheckedLoader(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"not valid YAML: {_one_line(exc)}") from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        size = _expanded_size(node, {}, max_nodes)
        if size > max_nodes:
            raise ScenarioError(f"the YAML expands to more than {max_nodes} nodes (aliases)")
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"not valid YAML: {_one_line(exc)}") from None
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
    return user_yaml(text, source)


def user_yaml(text: str, source: str) -> Any:
    """YAML text a user gave (a scenario, a parameter value) parsed with ``_StrictLoader``: no
    objects, anchors, aliases, deep nesting, repeated keys or unreadable integers; a
    ``ScenarioError`` naming ``source`` otherwise."""
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source} is not valid YAML: {_one_line(exc)}") from None
    except RecursionError:
        raise ScenarioError(f"{source}: the YAML is nested too deeply") from None


def _one_line(exc: Exception) -> str:
    """A YAML error on one line (PyYAML's span several, with the marks)."""
    return " ".join(str(exc).split())


def parse_scenario_bytes(raw: bytes, source: str, name: str = "scenario") -> Scenario:
    """A scenario from a file's bytes (e.g. the copy attached to a bag)."""
    return parse_scenario(scenario_data(raw, source), name)


def read_scenario_bytes(path: str | Path) -> bytes:
    """A scenario file's bytes: a regular file (a FIFO would block for ever) of at most
    ``MAX_FILE_BYTES``, both checked before it is read (``input_files.read_regular_file``)."""
    try:
        return read_regular_file(path, MAX_FILE_BYTES, "scenario file")
    except InputFileError as exc:
        raise ScenarioError(str(exc)) from None


def load_scenario(path: str | Path) -> Scenario:
    p = Path(path)
    return parse_scenario_bytes(read_scenario_bytes(p), f"scenario file {p}", p.stem)
