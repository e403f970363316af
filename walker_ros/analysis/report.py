"""Everything ``walker_analyze`` writes for one run: steps.csv, summary.json, figures, report.md."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from walker_ros.analysis import plots
from walker_ros.analysis.run_data import DISTURBANCE_COLUMNS, RunData
from walker_ros.analysis.sim_output import write_run
from walker_ros.core.sim.closed_loop import LoopConfig, RunResult, robot_of


def robot(run: RunData) -> dict:
    """The robot the report's physical numbers are for: the run's own (``robot_of``, from the
    bag's sim parameters or walker_sim's configuration), the defaults for a summary without them.
    The model's torque is in m g l (eq. 4, m the foot mass), time in sqrt(l / g), push-off work
    in M g l with the hip mass M = m / foot_mass_ratio."""
    default = LoopConfig()
    r = {**robot_of(default), "foot_mass_ratio": default.foot_mass_ratio}
    for key in r:
        v = run.summary.get(key)
        if isinstance(v, (int, float)) and math.isfinite(v) and v > 0:
            r[key] = float(v)
    r["hip_mass_kg"] = r["foot_mass_kg"] / r["foot_mass_ratio"]
    return r


def actuator_table(run: RunData) -> tuple[dict, list[dict]]:
    """Hip torque and power in physical units for the run's robot (``robot``; the torque in N m
    is the joint state's hip effort): the units, and per step its peak |torque| and peak |power|
    over the control ticks from its mid-stance to the next (power -tau phi' at each tick start)
    and its hip work."""
    rb = robot(run)
    m, leg, g = rb["foot_mass_kg"], rb["leg_length_m"], rb["gravity_m_s2"]
    units = {
        **rb,
        "torque_N_m": m * g * leg,  # one unit of tau
        "power_W": m * g * leg * math.sqrt(g / leg),  # one unit of tau phi'
        "work_J": m * g * leg,
        "push_off_work_J": rb["hip_mass_kg"] * g * leg,
    }
    rows: list[dict] = []
    ticks = run.ticks
    if ticks is None or not len(ticks):
        return units, rows
    # the ticks in time order, so each step's ticks [t_mid_k, t_mid_k+1) are one slice
    order = np.argsort(ticks.time, kind="stable")
    time = ticks.time[order]
    torque = np.abs(ticks.tau[order])
    power = np.abs(ticks.tau[order] * ticks.phi_dot[order])
    for a, b in zip(run.rows, run.rows[1:], strict=False):
        if not (math.isfinite(a.time) and math.isfinite(b.time)):
            continue
        i, j = np.searchsorted(time, [a.time, b.time], side="left")
        if j <= i:
            continue
        rows.append(
            {
                "step": a.step,
                "peak_torque_N_m": float(torque[i:j].max()) * units["torque_N_m"],
                "peak_power_W": float(power[i:j].max()) * units["power_W"],
                "hip_work_J": a.hip_work * units["work_J"],  # absolute
                "hip_work_positive_J": a.hip_work_positive * units["work_J"],
            }
        )
    return units, rows


def steps_to_converge_text(steps: int | float | None) -> str:
    """A run's steps to converge as the tables print it (report.md, ``make demo``): the count,
    or "never" for a run whose error did not stay within the tolerance (its ``convergence``
    sentence says from when and within how many steps)."""
    if steps is None or (isinstance(steps, float) and math.isnan(steps)):
        return "never"
    return str(steps)


def _cell(text: str) -> str:
    """Text for a markdown table cell: its pipes escaped (|error| would split the cell)."""
    return text.replace("|", "\\|")


def _fmt(v) -> str:
    if isinstance(v, float):
        return "n/a" if math.isnan(v) else f"{v:.6g}"
    return "n/a" if v is None else str(v)


def analyze(
    run: RunData, out: Path, gif: bool = True, progress: Callable[[str], None] | None = None
) -> dict[str, Path]:
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _m: None)
    result = RunResult(
        run.scenario,
        run.rows,
        any(r.fell for r in run.rows),  # type: ignore[arg-type]
        next((r.fall_reason for r in run.rows if r.fell), ""),
        run.summary,
    )
    write_run(result, out)
    summary = dict(run.summary)
    summary["source"] = str(run.source)
    summary["source_kind"] = run.kind
    summary["warnings"] = run.warnings
    (out / "summary.json").write_text(
        json.dumps(
            {
                k: (None if isinstance(v, float) and math.isnan(v) else v)
                for k, v in summary.items()
            },
            indent=2,
        )
        + "\n"
    )
    files: dict[str, Path] = {"steps": out / "steps.csv", "summary": out / "summary.json"}
    if run.disturbances:
        files["disturbances"] = write_disturbances(run, out)
    say("plotting velocity and V_k")
    files["velocity"] = plots.velocity_figure(run, out)
    say("plotting step angles and slope estimate")
    files["steps_plot"] = plots.steps_figure(run, out)
    say("plotting foot clearance")
    files["clearance"] = plots.clearance_figure(run, out)
    say("plotting energy")
    files["energy"], segments = plots.energy_figure(run, out)
    say("drawing the walk")
    files["walk"] = plots.walk_figure(run, out)
    if gif:
        anim = plots.walk_animation(run, out, progress=say)
        if anim is not None:
            files["walk_gif"] = anim
    files["report"] = write_report(run, out, files, segments)
    return files


def write_disturbances(run: RunData, out: Path) -> Path:
    """disturbances.csv: every answer of the simulator to a disturbance request, in order."""
    path = out / "disturbances.csv"
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=DISTURBANCE_COLUMNS)
        w.writeheader()
        for d in run.disturbances:
            w.writerow({c: getattr(d, c) for c in DISTURBANCE_COLUMNS})
    return path


def v_ratios(run: RunData) -> dict[float, list[float]]:
    """V_(k+1)/V_k while rejecting a disturbance, grouped by the lambda of step k's command."""
    out: dict[float, list[float]] = {}
    for a, b in zip(run.rows, run.rows[1:], strict=False):
        pushed_during_a = a.impulse and a.impulse_time != a.time  # applied during step a
        if (
            a.v_k > 1e-14
            and not b.impulse
            and not pushed_during_a
            and a.mode == b.mode == "rejecting_disturbance"
        ):
            lam = a.dclf_lambda if not math.isnan(a.dclf_lambda) else run.lambda_
            out.setdefault(lam, []).append(b.v_k / a.v_k)
    return out


def write_report(run: RunData, out: Path, files: dict[str, Path], segments: list[dict]) -> Path:
    s = run.summary
    lines = [f"# Run report: {run.name}", ""]
    lines.append(f"Source: `{run.source}` ({run.kind}).")
    for w in run.warnings:
        lines.append(f"\n**Warning:** {w}")
    fell = [r for r in run.rows if r.fell]
    if fell:
        lines.append(f"\n**The walker fell** at step {fell[0].step}: {fell[0].fall_reason}.")
    lines += ["", "| quantity | value |", "| --- | --- |"]
    keys = [
        ("steps walked", "steps_walked"),
        ("lambda", "lambda"),
        ("fell", "fell"),
        (
            "steps to converge (|error| < tol, from the last disturbance or the start)",
            "steps_to_converge",
        ),
        ("counted from step", "converged_from_step"),
        ("convergence", "convergence"),
        ("tolerance", "converge_tolerance"),
        ("distance [leg lengths]", "distance"),
        ("push-off work [M g l] (never negative)", "push_off_work"),
        ("hip work, positive W+ [m g l]", "hip_work_positive"),
        ("hip work, negative W- [m g l]", "hip_work_negative"),
        ("hip work, absolute |W| [m g l]", "hip_work_abs"),
        ("cost of transport (positive work: W+ / (M g d))", "cot_positive"),
        ("cost of transport with the absolute hip work", "cot_abs"),
        ("saturated steps", "saturated_steps"),
        ("least swing-foot clearance ahead [leg lengths]", "min_foot_clearance"),
        (
            "steps whose swing foot passes below the ground line (ignored by the model)",
            "steps_with_foot_dip",
        ),
        ("deepest of those dips [leg lengths]", "max_foot_dip"),
        ("control rate [Hz]", "control_rate_hz"),
    ]
    for label, key in keys:
        if key in s:
            value = steps_to_converge_text(s[key]) if key == "steps_to_converge" else _fmt(s[key])
            lines.append(f"| {_cell(label)} | {_cell(value)} |")
    late = [(r.step, r.late_ticks) for r in run.rows if r.late_ticks]
    if late:  # realtime: ticks whose torque answer was late (the plan's torque was applied)
        worst = max(late, key=lambda x: x[1])
        lines.append(
            f"| late ticks (realtime; the plan's torque applied) | {sum(n for _, n in late)} in "
            f"{len(late)} step(s), most {worst[1]} at step {worst[0]} |"
        )
    for change in s.get("lambda_changes", []):
        lines.append(
            f"| lambda from step {change['step']} (changed while running) | "
            f"{_fmt(change['lambda'])} |"
        )
    for lam, ratios in sorted(v_ratios(run).items()):
        lines.append(
            f"| V_(k+1)/V_k while rejecting, steps with lambda {lam:g} (expected "
            f"1 - lambda = {1 - lam:.6f}) | {min(ratios):.6f} .. {max(ratios):.6f} |"
        )
    if run.disturbances:
        lines += [
            "",
            "Disturbance requests and what the simulator did with them (`disturbances.csv`):",
            "",
            "| request | impulse | asked | status | step | sim time | reason |",
            "| --- | --- | --- | --- | --- | --- | --- |",
        ]
        for d in run.disturbances:
            asked = "at mid-stance" if d.at_step else "on arrival"
            lines.append(
                f"| {d.request_id} | {d.impulse:+g} | {asked} | {d.status} | {d.step} | "
                f"{d.time:.4f} | {d.reason} |"
            )
    if segments:
        lines += [
            "",
            "Cost of transport per stretch of constant slope:",
            "",
            "| slope [rad] | from step | steps | distance | CoT (positive work) | "
            "CoT (absolute work) |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        for g in segments:
            lines.append(
                f"| {g['slope']:.4f} | {g['first_step']} | {g['steps']} | "
                f"{g['distance']:.3f} | {_fmt(g['cot_positive'])} | {_fmt(g['cot_abs'])} |"
            )
    units, per_step = actuator_table(run)
    if per_step:
        peak = max(per_step, key=lambda r: r["peak_torque_N_m"])
        lines += [
            "",
            f"Hip actuator in physical units, for a robot with leg length "
            f"{units['leg_length_m']:g} m, hip mass {units['hip_mass_kg']:g} kg, foot mass "
            f"{units['foot_mass_kg']:g} kg (m/M = {units['foot_mass_ratio']:g}), "
            f"g = {units['gravity_m_s2']:g} m/s^2 (the run's foot_mass_kg, leg_length_m and "
            "gravity_m_s2): one unit of the model's torque (eq. 4, m g l) is "
            f"{units['torque_N_m']:.4g} N m, of hip power {units['power_W']:.4g} W, of hip work "
            f"{units['work_J']:.4g} J (push-off work: M g l = {units['push_off_work_J']:.4g} J). "
            f"Peak hip torque of the run: {peak['peak_torque_N_m']:.3g} N m (step "
            f"{peak['step']}); total hip work {s.get('hip_work', math.nan) * units['work_J']:.4g}"
            f" J absolute, {s.get('hip_work_positive', math.nan) * units['work_J']:.4g} J "
            "positive.",
            "",
            "| step | peak hip torque [N m] | peak hip power [W] | hip work, absolute [J] | "
            "hip work, positive [J] |",
            "| --- | --- | --- | --- | --- |",
        ]
        for r in per_step:
            lines.append(
                f"| {r['step']} | {r['peak_torque_N_m']:.6g} | {r['peak_power_W']:.6g} | "
                f"{r['hip_work_J']:.6g} | {r['hip_work_positive_J']:.6g} |"
            )
    lines.append("")
    for key, title in [
        ("velocity", "Mid-stance velocity and V_k (Fig. 9-11)"),
        ("steps_plot", "Step angle, step length, slope estimate (Fig. 12)"),
        ("clearance", "Swing-foot clearance (Fig. 13)"),
        ("walk", "Stick figure (Fig. 14-15)"),
        ("walk_gif", "Animation"),
        ("energy", "Work and hip torque"),
    ]:
        if key in files:
            lines += [f"## {title}", "", f"![{title}]({files[key].name})", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
