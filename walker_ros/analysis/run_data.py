"""One run, whatever recorded it: the per-step table of ``walker_sim`` and per-tick samples.

``load_run`` takes a bag directory of the node stack (or its .mcap file) or an output directory of
``walker_sim`` and returns the same ``StepRecord`` rows for both: a stack bag is turned into rows
from its mid-stance, strike, reference, command, estimate, terrain and fall messages, exactly as
``closed_loop.run_scenario`` fills them. A bag that was cut short is read up to where it ends,
with a warning.
"""

from __future__ import annotations

import ast
import csv
import gc
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from walker_ros import cdr
from walker_ros.analysis.sim_output import TICK_COLUMNS
from walker_ros.bag.lock import lock_state
from walker_ros.bag.reader import Decoders, ScanResult, scan
from walker_ros.core.control.dclf import lyapunov
from walker_ros.core.dynamics.energy import push_off_work
from walker_ros.core.dynamics.kinematics import allowed_dip, is_trip, least_valley_dip
from walker_ros.core.gait.step_map import step_length
from walker_ros.core.sim.closed_loop import (
    CSV_COLUMNS,
    LoopConfig,
    StepRecord,
    robot_of,
    summarize,
)
from walker_ros.core.sim.scenario import (
    Scenario,
    ScenarioError,
    load_scenario,
    parse_scenario_bytes,
)
from walker_ros.core.sim.sensors import SiJoints


@dataclass
class Ticks:
    """Per-tick samples (dimensionless time; angles in rad; tau applied over the tick)."""

    tick: np.ndarray
    time: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    phi: np.ndarray
    phi_dot: np.ndarray
    tau: np.ndarray

    def __len__(self) -> int:
        return len(self.tick)


@dataclass(frozen=True)
class DisturbanceRecord:
    """One answer of the simulator to a disturbance request (``/walker/disturbance_outcome``)."""

    request_id: int
    status: str  # scheduled | applied | refused | dropped
    reason: str
    impulse: float
    at_step: bool
    step: int
    time: float  # dimensionless sim time


DISTURBANCE_COLUMNS = [f for f in DisturbanceRecord.__dataclass_fields__]


@dataclass
class RunData:
    source: Path
    kind: str  # "bag" or "walker_sim"
    rows: list[StepRecord]
    ticks: Ticks | None
    scenario: Scenario | None
    summary: dict
    lambda_: float
    control_rate_hz: float = 200.0
    warnings: list[str] = field(default_factory=list)
    disturbances: list[DisturbanceRecord] = field(default_factory=list)
    damaged: bool = False  # the bag failed a CRC or had regions skipped (see the warnings)

    @property
    def name(self) -> str:
        return self.scenario.name if self.scenario is not None else self.source.name


class RunDataError(ValueError):
    """The path is neither a walker bag nor a walker_sim output directory."""


def load_run(path: Path, progress: Callable[[str], None] | None = None) -> RunData:
    path = Path(path)
    if path.is_dir() and (path / "steps.csv").exists():
        return _load_sim_dir(path)
    if path.suffix == ".mcap" or (path.is_dir() and any(path.glob("*.mcap"))):
        with _collector_paused():
            return _load_bag(path, progress)
    raise RunDataError(
        f"{path}: not a bag (directory with an .mcap file) nor a walker_sim output "
        "(directory with steps.csv)"
    )


# -- walker_sim output --------------------------------------------------------------------------
def _parse_cell(text: str, ftype) -> object:
    if ftype in (float, "float"):
        return float(text)
    if ftype in (int, "int"):
        return int(text)
    if ftype in (bool, "bool"):
        return text == "True"
    return text


def read_steps_csv(path: Path) -> list[StepRecord]:
    types = {f.name: f.type for f in fields(StepRecord)}
    rows = []
    with path.open(newline="") as f:
        for d in csv.DictReader(f):
            # a file written before a column existed gets that column's default
            rows.append(
                StepRecord(**{k: _parse_cell(d[k], types[k]) for k in CSV_COLUMNS if k in d})
            )
    return rows


def _load_sim_dir(path: Path) -> RunData:
    import json

    from walker_ros.core.sim.input_files import regular_file_problem

    for name in ("steps.csv", "summary.json", "ticks.csv", "scenario.yaml"):
        f = path / name
        if name in ("ticks.csv", "scenario.yaml") and not f.exists():
            continue  # optional
        problem = regular_file_problem(f, "run file")  # a FIFO would block the read for ever
        if problem is not None:
            raise RunDataError(problem)
    rows = read_steps_csv(path / "steps.csv")
    summary = json.loads((path / "summary.json").read_text())
    ticks = None
    if (path / "ticks.csv").exists():
        data = np.loadtxt(path / "ticks.csv", delimiter=",", skiprows=1, ndmin=2)
        ticks = Ticks(*(data[:, i] for i in range(len(TICK_COLUMNS))))
    scn = None
    if (path / "scenario.yaml").exists():
        try:
            scn = load_scenario(path / "scenario.yaml")
        except ScenarioError:
            scn = None
    return RunData(
        path,
        "walker_sim",
        rows,
        ticks,
        scn,
        summary,
        float(summary.get("lambda", math.nan)),
        float(summary.get("control_rate_hz", 200.0)),
    )


# -- bags ---------------------------------------------------------------------------------------
def _params(meta: dict[str, dict[str, str]], node: str) -> dict[str, object]:
    out: dict[str, object] = {}
    for k, v in meta.get(f"parameters:/walker/{node}", {}).items():
        try:
            out[k] = ast.literal_eval(v)
        except (ValueError, SyntaxError):
            out[k] = v
    return out


WANTED = {
    "/walker/mid_stance",
    "/walker/foot_strike",
    "/walker/fall",
    "/walker/terrain",
    "/walker/gait_reference",
    "/walker/step_command",
    "/walker/slope_estimate",
    "/walker/joint_states",
    "/walker/disturbance_outcome",
    "/parameter_events",
}
DCLF_NODE = "/walker/dclf_controller"


@contextmanager
def _collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off while a bag is read, on again afterwards (as it was):
    the reader makes millions of small objects (records, bytes, decoded messages) that form no
    cycle, yet every full collection walks all of them - about a third of the load of a
    10,000-step bag."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _load_bag(path: Path, progress: Callable[[str], None] | None) -> RunData:
    res = ScanResult()
    dec: Decoders | None = None
    by_topic: dict[str, list] = {t: [] for t in WANTED}
    js_rows: list[np.ndarray] = []  # (n, 6) blocks: stamp ns, theta, phi, theta', phi', effort
    js_batch: list[tuple] = []  # (channel, bytes) of joint states not yet decoded
    undecodable: dict[str, int] = {}
    # the DCLF node's lambda changes and its step commands, in the order they were recorded
    # (for a bag whose step commands do not carry their lambda)
    lambda_log: list[tuple[str, float]] = []
    n = 0
    for ch, msg in scan(path, res, WANTED):
        n += 1
        if progress is not None and n % 50000 == 0:
            progress(f"read {n} messages")
        if ch.topic not in WANTED:
            continue
        if ch.topic == "/walker/joint_states":
            js_batch.append((ch, msg.data))
            if len(js_batch) == _JS_BATCH:
                dec = _joint_state_rows(js_batch, js_rows, dec, res, undecodable)
                js_batch = []
            continue
        if dec is None:
            dec = Decoders(res)
        try:
            m = dec.decode(ch, msg.data)
        except Exception:  # bytes someone published that are not this type: skip, count
            undecodable[ch.topic] = undecodable.get(ch.topic, 0) + 1
            continue
        if ch.topic == "/parameter_events":
            if m.node == DCLF_NODE:
                for prm in [*m.new_parameters, *m.changed_parameters]:
                    if prm.name == "lambda":
                        lambda_log.append(("lambda", float(prm.value.double_value)))
            continue
        if ch.topic == "/walker/step_command":
            lambda_log.append(("command", float(m.step)))
            carried = getattr(m, "dclf_lambda", None)  # absent from a bag recorded before it
            if carried is not None:
                lambda_log.append(("carried", float(carried)))
        by_topic[ch.topic].append(m)
    if js_batch:
        dec = _joint_state_rows(js_batch, js_rows, dec, res, undecodable)
    if not res.is_mcap:
        raise RunDataError(f"{path}: {res.problem}")
    if not by_topic["/walker/mid_stance"]:
        what = f"the bag is damaged ({res.problem}) and " if res.problem else ""
        raise RunDataError(
            f"{path}: {what}holds no /walker/mid_stance message ({res.message_count} messages "
            "read): not a walker run, nothing to analyse"
        )
    warnings = [
        f"skipped {c} message(s) on {t} that are not valid {t} messages"
        for t, c in sorted(undecodable.items())
    ]
    if res.damaged:
        lost = res.lost_by_topic()
        detail = ", ".join(f"{t} {s.count}" for t, s in sorted(lost.items()))
        warnings.append(
            f"the bag is DAMAGED: {res.problem}; analysed the {res.message_count} messages whose "
            f"CRC checks" + (f"; lost: {detail}" if detail else "")
        )
    elif not res.complete:
        warnings.append(
            f"the bag is incomplete ({res.problem}); analysed the {res.message_count} messages "
            "before the cut"
        )
    from walker_ros.bag.gaps import gaps_in
    from walker_ros.bag.gaps import summary as gap_summary

    recording_gaps = gaps_in(res.metadata)
    for gap in recording_gaps:  # ticks the recorder never received (its gap records)
        warnings.append(f"the run LOST DATA while recording: {gap.describe()}")
    state = lock_state(Path(path))
    if state.held:
        warnings.append(f"the bag is being recorded: {state.describe()}; analysed what is on disk")
    sim_p = _params(res.metadata, "sim")
    dclf_p = _params(res.metadata, "dclf_controller")
    scn = None
    if "scenario.yaml" in res.attachments:
        try:
            scn = parse_scenario_bytes(res.attachments["scenario.yaml"], "the bag's scenario.yaml")
            if sim_p.get("steps"):
                scn = scn.with_overrides(steps=int(sim_p["steps"]))  # type: ignore[arg-type]
        except ScenarioError as exc:
            warnings.append(f"the bag's scenario cannot be parsed: {exc}")
    rate = float(sim_p.get("control_rate_hz", 200.0))  # type: ignore[arg-type]
    lam = float(dclf_p.get("lambda", scn.lambda_ if scn else math.nan))  # type: ignore[arg-type]
    rows = rows_from_messages(by_topic)
    # the robot of the run: the sim's parameters (the node's defaults where the bag has none)
    default = LoopConfig()
    cfg = LoopConfig(
        control_rate_hz=rate,
        leg_length_m=float(sim_p.get("leg_length_m", default.leg_length_m)),  # type: ignore[arg-type]
        gravity_m_s2=float(sim_p.get("gravity_m_s2", default.gravity_m_s2)),  # type: ignore[arg-type]
        foot_mass_kg=float(sim_p.get("foot_mass_kg", default.foot_mass_kg)),  # type: ignore[arg-type]
    )
    si = SiJoints.of_robot(cfg.leg_length_m, cfg.gravity_m_s2, cfg.foot_mass_kg)
    ticks = _ticks_from_joint_states(js_rows, rate, si)
    hip_work_parts_unknown(rows)
    changes = _lambda_per_step(rows, lambda_log, lam, warnings)
    fell = any(r.fell for r in rows)
    reason = next((r.fall_reason for r in rows if r.fell), "")
    if scn is not None:
        summary = summarize(scn, rows, fell, reason, cfg)
        summary["lambda"] = lam
        if changes:
            summary["lambda_changes"] = changes
    else:
        summary = {
            "steps_walked": sum(1 for r in rows if not math.isnan(r.step_length)),
            "foot_mass_ratio": cfg.foot_mass_ratio,
            **robot_of(cfg),
        }
    if recording_gaps:
        summary["ticks_lost_in_recording"] = gap_summary(recording_gaps)
    if any(r.late_ticks for r in rows):
        summary["late_ticks"] = sum(r.late_ticks for r in rows)
        summary["late_ticks_per_step"] = {r.step: r.late_ticks for r in rows if r.late_ticks}
    disturbances = [
        DisturbanceRecord(
            int(m.request_id), m.status, m.reason, m.impulse, bool(m.at_step), m.step, _time(m)
        )
        for m in by_topic["/walker/disturbance_outcome"]
    ]
    return RunData(
        Path(path),
        "bag",
        rows,
        ticks,
        scn,
        summary,
        lam,
        rate,
        warnings,
        disturbances,
        damaged=res.damaged,
    )


def _lambda_per_step(
    rows: list[StepRecord], log: list[tuple[str, float]], lam0: float, warnings: list[str]
) -> list[dict]:
    """Fill each stepped row's ``dclf_lambda``: the lambda its step command was computed with -
    the one the command carries (``walker_msgs/StepCommand.dclf_lambda``), or for a bag recorded
    before the message had it, the DCLF node's lambda when it published the command (its last
    recorded change on /parameter_events before the command, else ``lam0``, the value at the
    start). Returns the changes as [{step, lambda}] (empty if lambda never changed). A command
    whose own prediction V_(k+1) = (1 - lambda) V_k disagrees is reported in ``warnings``."""
    current = lam0
    at_command: dict[int, float] = {}
    carried: dict[int, float] = {}
    step = -1
    for kind, value in log:
        if kind == "lambda":
            current = value
        elif kind == "command":
            step = int(value)
            at_command.setdefault(step, current)
        elif math.isfinite(value):  # "carried": the lambda of the command just logged
            carried.setdefault(step, value)
    at_command.update(carried)
    changes, last = [], lam0
    for r in rows:
        if math.isnan(r.phi_command):
            continue
        r.dclf_lambda = at_command.get(r.step, current)
        if r.dclf_lambda != last:
            changes.append({"step": r.step, "lambda": r.dclf_lambda})
            last = r.dclf_lambda
        if not r.saturated and r.v_k > 1e-12 and not math.isnan(r.v_next_predicted):
            implied = 1.0 - r.v_next_predicted / r.v_k
            if abs(implied - r.dclf_lambda) > 1e-6:
                warnings.append(
                    f"step {r.step}: the command's prediction implies lambda {implied:.6f}, the "
                    f"recorded parameter is {r.dclf_lambda:g}"
                )
    return changes


def hip_work_parts_unknown(rows: list[StepRecord]) -> None:
    """A bag's rows: the MidStance message carries only the absolute hip work of each step
    (``hip_work``), not its positive and negative parts, so those are nan (and so is the
    summary's positive-work cost of transport); ``cot_abs`` is known. The recorded ticks could
    give the split only at tick resolution, which differs from the simulator's sub-step split
    at every tick that holds a strike or a mid-stance."""
    for r in rows:
        r.hip_work_abs = r.hip_work
        r.hip_work_positive = r.hip_work_negative = math.nan


def _time(m) -> float:
    """An event's dimensionless sim time: ``time_dimensionless`` (``time`` in bags recorded
    before the field was named with its unit)."""
    t = getattr(m, "time_dimensionless", None)
    return float(m.time if t is None else t)


_JS_BATCH = 65536  # joint states decoded at once (bounds the bytes held: about 8 MB)


def _joint_state_rows(
    batch: list[tuple], out: list[np.ndarray], dec: Decoders | None, res: ScanResult, bad: dict
) -> Decoders | None:
    """Append to ``out`` the (stamp ns, theta, phi, theta', phi', hip effort) rows of a batch of
    (channel, joint-state bytes), in their order: the sim's layout decoded all at once, any other
    by the general decoder (which is returned, made if needed); a message that is neither is
    counted in ``bad``."""
    values, ok = cdr.JOINT_STATE.unpack_many([data for _, data in batch])
    rows = np.full((len(batch), 6), np.nan)
    if len(values):  # slots: sec, nanosec, theta, phi, theta', phi', stance effort, hip effort
        rows[ok, 0] = values["s0"].astype(np.int64) * 1_000_000_000 + values["s1"]
        for col, slot in enumerate(("s2", "s3", "s4", "s5", "s7"), start=1):
            rows[ok, col] = values[slot]
    keep = ok.copy()
    for i in np.flatnonzero(~ok):  # not the sim's layout: the general decoder
        if dec is None:
            dec = Decoders(res)
        ch, data = batch[i]
        row = _joint_state_row_general(dec, ch, data)
        if row is None:
            bad[ch.topic] = bad.get(ch.topic, 0) + 1
        else:
            rows[i] = row
            keep[i] = True
    out.append(rows[keep])
    return dec


def _joint_state_row_general(dec: Decoders, ch, data: bytes) -> tuple | None:
    """The same from any ``sensor_msgs/JointState`` with two joints (another byte order or frame,
    a republished bag); None if it is not one."""
    try:
        m = dec.decode(ch, data)
    except Exception:
        return None
    if len(m.position) != 2 or len(m.velocity) != 2:
        return None
    st = m.header.stamp
    eff = m.effort[1] if len(m.effort) > 1 else 0.0
    return st.sec * 1_000_000_000 + st.nanosec, *m.position, *m.velocity, eff


def _ticks_from_joint_states(js_rows: list[np.ndarray], rate: float, si: SiJoints) -> Ticks:
    """The per-tick samples of the joint states (SI: rad/s, N m) in the core's units."""
    a = np.concatenate(js_rows) if js_rows else np.zeros((0, 6))
    if not len(a):
        z = np.zeros(0)
        return Ticks(z, z, z, z, z, z, z)
    # A joint state sim_node re-sent while it waited for a restarted controller is a duplicate.
    _, first = np.unique(a[:, 0], return_index=True)
    a = a[np.sort(first)]
    tick = np.rint(a[:, 0] * rate / 1e9)
    dt = si.rate_per_unit / rate
    # each joint state carries the torque of the tick before it
    tau = np.append(a[1:, 5], 0.0) / si.torque_per_unit
    thd, phd = si.rates_from_si(a[:, 3], a[:, 4])
    return Ticks(tick, tick * dt, a[:, 1], thd, a[:, 2], phd, tau)


def rows_from_messages(t: dict[str, list]) -> list[StepRecord]:
    """The steps.csv rows of a stack run, filled as ``closed_loop.run_scenario`` fills them."""
    mids = {m.step: m for m in t["/walker/mid_stance"]}
    strikes = {m.step: m for m in t["/walker/foot_strike"]}
    refs = {m.step: m for m in t["/walker/gait_reference"]}
    cmds = {m.step: m for m in t["/walker/step_command"]}
    ests = {m.step: m for m in t["/walker/slope_estimate"]}
    terrain = {m.step: m.slope for m in t["/walker/terrain"]}
    falls = {f.step: f for f in t["/walker/fall"]}
    on_arrival: dict[int, list] = {}  # pushes applied between mid-stance k and k + 1
    for o in t.get("/walker/disturbance_outcome", []):
        if o.status == "applied" and not o.at_step:
            on_arrival.setdefault(o.step, []).append(o)
    rows: list[StepRecord] = []
    steps = sorted(mids)
    last = steps[-1] if steps else -1
    for k in steps:
        mid = mids[k]
        ref = refs.get(k)
        est = ests.get(k - 1)
        td_ref = ref.theta_dot_ref if ref is not None else math.nan
        row = StepRecord(
            step=k,
            time=_time(mid),
            slope_true=terrain.get(k, math.nan),
            slope_est=est.slope if est is not None else math.nan,
            theta_dot_mid=mid.theta_dot_true,
            theta_dot_ref=td_ref,
            v_k=lyapunov(mid.theta_dot_true, td_ref),
            mode=ref.mode if ref is not None else "",
            regime=ref.regime if ref is not None else "",
            impulse=mid.impulse_applied,
            impulse_time=_time(mid) if mid.impulse_applied else math.nan,
        )
        for o in on_arrival.get(k, []):
            row.impulse += o.impulse
            row.impulse_time = _time(o)
        if rows:
            rows[-1].hip_work = mid.hip_work_last_step
            rows[-1].late_ticks = int(getattr(mid, "late_ticks", 0))  # absent in older bags
        cmd = cmds.get(k)
        stepped = k < last or k in falls  # the run's last mid-stance gets no step
        if cmd is not None and stepped:
            row.phi_command = cmd.phi_strike
            row.v_next_predicted = cmd.v_next_predicted
            row.saturated = bool(cmd.saturated)
            row.push_off_planned = cmd.push_off
        s = strikes.get(k)
        if s is not None:
            row.phi_strike = s.phi_before_true
            row.push_off = s.push_off
            row.push_off_work = push_off_work(s.push_off)
            row.step_length = step_length(s.phi_before_true)
            row.min_foot_clearance = s.min_foot_clearance
            row.max_foot_dip = getattr(s, "max_foot_dip", math.nan)  # absent in older bags
            row.min_foot_height = getattr(s, "min_foot_height", math.nan)  # (these two too)
            row.vertex_rad = getattr(s, "vertex_rad", 0.0)
            row.unavoidable_dip = least_valley_dip(row.vertex_rad)
            row.allowed_dip = allowed_dip(row.vertex_rad)
            row.trip = is_trip(row.min_foot_height, row.vertex_rad)
            row.strike_time = _time(s)
        if k in falls:
            row.fell, row.fall_reason = True, falls[k].reason
        rows.append(row)
    for k, f in falls.items():  # a fall before its mid-stance was reported (a push at it)
        if k not in mids:
            before = [r for r in rows if r.step < k]
            if before:
                before[-1].fell, before[-1].fall_reason = True, f.reason
    return rows
