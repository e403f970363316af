"""Robustness of three walkers to ground they have not measured yet (issue 13): survival maps of
single slope changes, steps to fall on random terrain, and the energy price of robustness.

The walkers:

- ``passive``: no control (``control: passive``);
- ``eq21``: the paper's DCLF walker (reference eq. 21, push-off chosen at mid-stance);
- ``robust``: the default walker (push-off chosen at contact, ``dclf.contact_push_off``).

A swing foot deeper below the ground than the terrain corner under the stance foot forces
(``kinematics.is_trip``: ``min_foot_height`` < -(``allowed_dip`` + ``DIP_TOLERANCE``) l on a step, a
trip; the allowance is 0 except at a valley) ends a run as a fall does, in every statistic here
(``walked``): reason ``trip``, at that step.

Every run is the integrated closed loop (``closed_loop.run_scenario``, the numbers walker_sim
gives), in chunks that the local process pool or a Dask cluster run (``sweep.run_chunks``); the
chunk functions are pure, so both give the same tables.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from walker_ros.core.control.dclf import LAMBDA
from walker_ros.core.dynamics.kinematics import is_trip
from walker_ros.core.sim.closed_loop import LoopConfig, RunResult, run_scenario
from walker_ros.core.sim.random_terrain import TerrainSpec, random_terrain
from walker_ros.core.sim.scenario import parse_scenario

WALKERS = ("passive", "eq21", "robust")
# the survival map's start: the paper's slow start (its scenario 2 starts at -0.5 and -0.1), away
# from every gait, so a slope change at step 1 or 3 meets the start transient and one at step 12
# its end (from the gait itself a change at any step gives the same run, shifted)
SURVIVAL_START = -0.1
LABELS = {
    "passive": "passive walker",
    "eq21": "DCLF, eq. 21 (paper)",
    "robust": "DCLF, push-off at contact (default)",
}
COLORS = {"passive": "tab:gray", "eq21": "tab:orange", "robust": "tab:blue"}


def as_walker(data: dict, walker: str) -> dict:
    """The scenario mapping ``data`` walked by ``walker``."""
    out = {k: v for k, v in data.items() if k not in ("reference", "control", "push_off")}
    if walker == "passive":
        out["control"] = "passive"
    elif walker == "eq21":
        out["reference"] = "eq21"
    elif walker != "robust":
        raise ValueError(f"walker must be one of {WALKERS}, got {walker!r}")
    return out


def walked(res: RunResult) -> tuple[bool, int, str, int]:
    """(failed, mid-stance before the failure or -1, reason, steps walked) of a run, where a
    step whose swing foot went deeper below the ground than its corner forces (a trip,
    ``kinematics.is_trip``) is a failure like a fall."""
    for r in res.rows:
        if is_trip(r.min_foot_height, r.vertex_rad):
            return True, r.step, "trip", r.step
    if res.fell:
        return True, res.rows[-1].step, res.fall_reason, res.summary["steps_walked"]
    return False, -1, "", res.summary["steps_walked"]


# -- single slope changes ----------------------------------------------------------------------
@dataclass(frozen=True)
class SurvivalChunk:
    walker: str
    lambda_: float
    change_step: int  # the stance of this mid-stance is the first on the new slope
    before: float
    afters: tuple[float, ...]
    steps_after: int = 8  # steps walked past the change
    # start (mid-stance 0): this velocity, away from the gait, so that a change at an early step
    # meets the start transient (None: the gait of the first slope, the same at every step)
    theta_dot_mid_0: float | None = None


SURVIVAL_COLUMNS = [
    "walker",
    "lambda",
    "change_step",
    "slope_before",
    "slope_after",
    "survived",
    "fell_at_step",
    "fall_reason",
    "max_push_off",
    "theta_dot_mid_0",  # the start (nan: the gait of the first slope)
]


def survival_chunk(c: SurvivalChunk) -> list[tuple]:
    """One row (``SURVIVAL_COLUMNS``) per slope after the change."""
    rows = []
    for after in c.afters:
        data = {
            "name": "change",
            "steps": c.change_step + c.steps_after,
            "lambda": c.lambda_,
            "slope_profile": [
                {"from_step": 0, "slope": c.before},
                {"from_step": c.change_step, "slope": after},
            ],
        }
        if c.theta_dot_mid_0 is not None:
            data["initial"] = {"theta_dot_mid": c.theta_dot_mid_0}
        res = run_scenario(parse_scenario(as_walker(data, c.walker)))
        failed, fell_at, reason, _ = walked(res)  # the mid-stance before the fall (or trip)
        push = max((r.push_off for r in res.rows), default=0.0)
        start = math.nan if c.theta_dot_mid_0 is None else c.theta_dot_mid_0
        rows.append(
            (c.walker, c.lambda_, c.change_step, c.before, after, not failed, fell_at, reason,
             push, start)
        )  # fmt: skip
    return rows


def survival_chunks(
    slopes: tuple[float, ...],
    lambdas: tuple[float, ...],
    change_steps: tuple[int, ...],
    walkers: tuple[str, ...] = WALKERS,
    steps_after: int = 8,
    theta_dot_mid_0: float | None = None,
) -> list[SurvivalChunk]:
    """The chunks of a survival map over slopes x slopes (the passive walker once: it has no
    lambda), every run from ``theta_dot_mid_0`` (None: the gait of its first slope)."""
    out = []
    for w in walkers:
        for lam in lambdas[:1] if w == "passive" else lambdas:
            for s in change_steps:
                for b in slopes:
                    out.append(SurvivalChunk(w, lam, s, b, slopes, steps_after, theta_dot_mid_0))
    return out


# -- random terrain ----------------------------------------------------------------------------
@dataclass(frozen=True)
class TerrainChunk:
    seed: int
    steps: int
    noise_std_rad: float
    lambda_: float = LAMBDA.default


TERRAIN_COLUMNS = [
    "seed",
    "noise_std_rad",
    "steps",
    *[f"{w}_{f}" for w in WALKERS for f in ("steps_walked", "fell", "fall_reason", "cot")],
    "common_steps",
    "eq21_cot_common",
    "robust_cot_common",
    "robust_push_offs_changed_at_contact",
    "robust_max_push_off",
    "robust_distance",
    "robust_push_off_work",
    "robust_push_off_work_planned",
    "robust_hip_work",  # absolute
    "robust_hip_work_positive",
    "robust_cot_abs",  # the default walker's CoT with the absolute hip work
]


def _cot_over(res: RunResult, steps: int, foot_mass_ratio: float) -> float:
    """Cost of transport over the first ``steps`` steps of a run (as ``summarize`` computes
    ``cost_of_transport``: positive work)."""
    done = [r for r in res.rows if r.step < steps and math.isfinite(r.step_length)]
    dist = sum(r.step_length for r in done)
    hip = sum(r.hip_work_positive for r in done)  # positive work: the literature's CoT
    work = sum(r.push_off_work for r in done) + foot_mass_ratio * hip
    return work / dist if dist > 0 else math.nan


def terrain_chunk(c: TerrainChunk) -> tuple:
    """One random terrain (seed) walked by the three walkers; a row of ``TERRAIN_COLUMNS``.
    Steps to fall are capped at the run's length (``steps``: no fall)."""
    data = random_terrain(c.seed, TerrainSpec(steps=c.steps), lambda_=c.lambda_)
    cfg = LoopConfig(sensor_noise_std_rad=c.noise_std_rad, seed=c.seed)
    res = {w: run_scenario(parse_scenario(as_walker(data, w)), cfg) for w in WALKERS}
    out: list = [c.seed, c.noise_std_rad, c.steps]
    for w in WALKERS:
        r = res[w]
        failed, _, reason, n = walked(r)
        out += [n, failed, reason, r.summary["cost_of_transport"]]
    common = min(walked(res["eq21"])[3], walked(res["robust"])[3])
    rob = res["robust"]
    out += [
        common,
        _cot_over(res["eq21"], common, cfg.foot_mass_ratio),
        _cot_over(rob, common, cfg.foot_mass_ratio),
        sum(1 for r in rob.rows if r.push_off != r.push_off_planned),
        max((r.push_off for r in rob.rows), default=0.0),
        rob.summary["distance"],
        rob.summary["push_off_work"],
        # what the mid-stance commands would have spent: P^2/2 of the planned push-offs
        sum(0.5 * r.push_off_planned**2 for r in rob.rows if math.isfinite(r.step_length)),
        rob.summary["hip_work"],
        rob.summary["hip_work_positive"],
        rob.summary["cot_abs"],
    ]
    return tuple(out)


# -- sensor noise ------------------------------------------------------------------------------
@dataclass(frozen=True)
class NoiseChunk:
    """The default walker on one random terrain (``TerrainSpec``'s defaults: the terrain of
    ``terrain_chunk``) at one sensor noise level, the noise drawn from the same seed."""

    seed: int
    steps: int
    noise_std_rad: float
    lambda_: float = LAMBDA.default


NOISE_COLUMNS = [
    "seed",
    "noise_std_rad",
    "steps",
    "steps_walked",  # to the first failure (a fall or a trip, ``walked``) or ``steps``
    "failed",
    "failure_reason",  # "trip" or the fall's reason ("" if none)
    "fell",  # the walker itself fell (the run goes on after a trip)
    "steps_until_fall",  # steps walked by the whole run (to the fall, or ``steps``)
    "trips",  # steps of the whole run whose swing foot went below the allowed dip
    "max_avoidable_dip",  # deepest dip past the allowance (l)
    "seconds",  # wall time of the run
]


def noise_chunk(c: NoiseChunk) -> tuple:
    """A row of ``NOISE_COLUMNS``."""
    import time

    data = random_terrain(c.seed, TerrainSpec(steps=c.steps), lambda_=c.lambda_)
    data["sensor_noise_std_rad"], data["sensor_noise_seed"] = c.noise_std_rad, c.seed
    t0 = time.perf_counter()
    res = run_scenario(parse_scenario(data))
    seconds = time.perf_counter() - t0
    failed, _, reason, n = walked(res)
    return (
        c.seed, c.noise_std_rad, c.steps, n, failed, reason, res.fell,
        res.summary["steps_walked"], res.summary["trips"], res.summary["max_avoidable_dip"],
        seconds,
    )  # fmt: skip


def noise_summary(rows: list[tuple]) -> list[dict]:
    """Per noise level: seeds, steps each, failures (fall or trip), falls, runs with a trip,
    trips, steps walked to the first failure (total, least) and seconds per step."""
    col = {c: i for i, c in enumerate(NOISE_COLUMNS)}
    out = []
    for noise in sorted({r[col["noise_std_rad"]] for r in rows}):
        sub = [r for r in rows if r[col["noise_std_rad"]] == noise]
        walked_steps = [r[col["steps_walked"]] for r in sub]
        run_steps = sum(r[col["steps_until_fall"]] for r in sub)
        out.append(
            {
                "noise_std_rad": noise,
                "seeds": len(sub),
                "steps_per_seed": sorted({r[col["steps"]] for r in sub}),
                "failed": sum(1 for r in sub if r[col["failed"]]),
                "fell": sum(1 for r in sub if r[col["fell"]]),
                "runs_with_trips": sum(1 for r in sub if r[col["trips"]] > 0),
                "trips": sum(r[col["trips"]] for r in sub),
                "steps_walked_to_failure": sum(walked_steps),
                "least_steps_walked": min(walked_steps),
                "seconds_per_step": sum(r[col["seconds"]] for r in sub) / max(run_steps, 1),
            }
        )
    return out


# -- trips and the control rate -------------------------------------------------------------------
#: the control rates ``rate_section`` compares: the default and five times it
RATES_HZ = (200.0, 1000.0)


@dataclass(frozen=True)
class RateChunk:
    """The default walker on one random terrain (``TerrainSpec``'s defaults, noise off, the
    terrain of ``terrain_chunk``) at one control rate."""

    seed: int
    steps: int
    rate_hz: float
    lambda_: float = LAMBDA.default


RATE_COLUMNS = [
    "seed",
    "control_rate_hz",
    "steps",
    "steps_until_fall",  # steps walked by the whole run (to the fall, or ``steps``)
    "fell",
    "trips",  # steps whose swing foot went deeper than the allowed dip (``is_trip``)
    "trips_at_pushed_valleys",  # ... of them at a valley whose mid-stance took a push or pull
    "pushed_valleys",  # steps at a valley whose mid-stance took a push or pull
    "max_avoidable_dip",  # deepest dip past the allowance (l)
    "cost_of_transport",  # positive work (``summarize``)
    "seconds",  # wall time of the run
]


def pushed_valley(r) -> bool:
    """A step (``StepRecord``) whose stance foot is at a valley (its slope less than the last
    one's) and whose mid-stance took a disturbance impulse."""
    return r.vertex_rad < 0.0 and r.impulse != 0.0 and r.impulse_time == r.time


def rate_chunk(c: RateChunk) -> tuple[tuple, list[tuple[float, float]]]:
    """A row of ``RATE_COLUMNS`` and, for every pushed valley (``pushed_valley``), its impulse
    and its dip past the allowance (l; negative: within it)."""
    import time

    data = random_terrain(c.seed, TerrainSpec(steps=c.steps), lambda_=c.lambda_)
    t0 = time.perf_counter()
    res = run_scenario(
        parse_scenario(as_walker(data, "robust")), LoopConfig(control_rate_hz=c.rate_hz)
    )
    seconds = time.perf_counter() - t0
    done = [r for r in res.rows if not math.isnan(r.min_foot_height)]
    pushed = [r for r in done if pushed_valley(r)]
    row = (
        c.seed, c.rate_hz, c.steps, res.summary["steps_walked"], res.fell,
        res.summary["trips"], sum(1 for r in pushed if r.trip), len(pushed),
        res.summary["max_avoidable_dip"], res.summary["cost_of_transport"], seconds,
    )  # fmt: skip
    return row, [(r.impulse, -r.min_foot_height - r.allowed_dip) for r in pushed]


def rate_summary(rows: list[tuple]) -> list[dict]:
    """Per control rate: terrains, steps walked, falls, trips, trips at pushed valleys, pushed
    valleys, the deepest dip past the allowance, the mean cost of transport, seconds per step."""
    col = {c: i for i, c in enumerate(RATE_COLUMNS)}
    out = []
    for rate in sorted({r[col["control_rate_hz"]] for r in rows}):
        sub = [r for r in rows if r[col["control_rate_hz"]] == rate]
        steps = sum(r[col["steps_until_fall"]] for r in sub)
        out.append(
            {
                "rate_hz": rate,
                "terrains": len(sub),
                "steps": steps,
                "fell": sum(1 for r in sub if r[col["fell"]]),
                "trips": sum(r[col["trips"]] for r in sub),
                "trips_at_pushed_valleys": sum(r[col["trips_at_pushed_valleys"]] for r in sub),
                "pushed_valleys": sum(r[col["pushed_valleys"]] for r in sub),
                "max_avoidable_dip": max(r[col["max_avoidable_dip"]] for r in sub),
                "cot": float(np.mean([r[col["cost_of_transport"]] for r in sub])),
                "seconds_per_step": sum(r[col["seconds"]] for r in sub) / max(steps, 1),
            }
        )
    return out


def _past(dip: float) -> str:
    return f"{dip:.2e}" if dip > 0.0 else "none (every dip within it)"


def rate_lines(rows: list[tuple]) -> list[str]:
    """The markdown table of ``rate_summary``."""
    from walker_ros.core.dynamics.kinematics import DIP_TOLERANCE

    lines = [
        "| control rate (Hz) | terrains | steps | falls | trips | of them at a pushed valley "
        "| pushed valleys | deepest dip past the allowance (l) | cost of transport "
        "| ms per step |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for s in rate_summary(rows):
        lines.append(
            f"| {s['rate_hz']:g} | {s['terrains']} | {s['steps']:,} | {s['fell']} "
            f"| {s['trips']} | {s['trips_at_pushed_valleys']} | {s['pushed_valleys']} "
            f"| {_past(s['max_avoidable_dip'])} | {s['cot']:.4f} "
            f"| {1e3 * s['seconds_per_step']:.1f} |"
        )
    lines += [
        "",
        f"A trip is a dip deeper than the allowance plus {DIP_TOLERANCE:g} l. A pushed valley is "
        "a step at a valley whose mid-stance took a push or a pull.",
    ]
    return lines


def plot_rate(points: dict[float, list[tuple[float, float]]], path: Path):
    """Dip past the allowance against the impulse at the mid-stance, every pushed valley, one
    marker per control rate, the trip threshold drawn: (a) every step, (b) near the threshold."""
    from walker_ros.core.dynamics.kinematics import DIP_TOLERANCE

    plt = _styled_pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10.4, 4.4), layout="none")
    marks = {200.0: ("o", "tab:red"), 1000.0: ("s", "tab:blue")}
    limit = 1e6 * DIP_TOLERANCE
    for k, ax in enumerate(axes):
        for rate in sorted(points):
            pts = np.asarray(points[rate], dtype=float).reshape(-1, 2)
            marker, color = marks.get(rate, ("^", "tab:green"))
            tripped = int(np.sum(pts[:, 1] > DIP_TOLERANCE))
            ax.scatter(
                pts[:, 0], 1e6 * pts[:, 1], s=14 if k else 11, marker=marker,
                facecolors="none", edgecolors=color, linewidths=0.8,
                label=f"{rate:g} Hz: {len(pts)} pushed valleys, {tripped} trips",
            )  # fmt: skip
        ax.axhline(limit, color="k", lw=0.9, ls="--", label="trip threshold (above: a trip)")
        ax.set_xlabel(r"impulse at the mid-stance, $p$ ($M\sqrt{g l}$)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"dip past the allowance ($10^{-6}\,l$)")
    axes[0].set_title("(a) every pushed valley", fontsize=9.5)
    axes[1].set_ylim(-6.0 * limit, 4.0 * limit)
    axes[1].set_title("(b) near the trip threshold", fontsize=9.5)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8.5, loc="lower center", ncol=3, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    out = _save(fig, path)
    plt.close(fig)
    return out


def rate_section(out: Path, quick: bool = False, say=print) -> list[str]:
    """``make robustness``: the default walker's trips at 200 Hz and 1 kHz control on the same
    random terrains (10 of 1,000 steps, noise off); figure and table in ``out``, markdown
    returned. ``quick``: 2 short terrains (its test)."""
    from walker_ros.analysis.sweep import run_chunks

    out.mkdir(parents=True, exist_ok=True)
    n_steps, seeds = (40, 2) if quick else (1000, 10)
    say(f"robustness: control rate, {seeds} terrains of {n_steps} steps at {len(RATES_HZ)} rates")
    chunks = [RateChunk(s, n_steps, rate) for rate in RATES_HZ for s in range(seeds)]
    progress = _chunk_progress(say, "control rate", len(chunks))
    done = run_chunks(rate_chunk, chunks, progress=progress)
    rows = [row for row, _ in done]
    points: dict[float, list] = {}
    for c, (_, pts) in zip(chunks, done, strict=True):
        points.setdefault(c.rate_hz, []).extend(pts)
    write_csv(out / "control_rate.csv", RATE_COLUMNS, rows)
    write_csv(
        out / "control_rate_valleys.csv",
        ["control_rate_hz", "impulse", "dip_past_allowance"],
        [(rate, p, d) for rate, pts in points.items() for p, d in pts],
    )
    plot_rate(points, out / "control_rate")
    by_rate = {s["rate_hz"]: s for s in rate_summary(rows)}
    slow, fast = by_rate[RATES_HZ[0]], by_rate[RATES_HZ[1]]
    return [
        "## Trips and the control rate",
        "",
        f"The default walker on {slow['terrains']} random terrains of {n_steps:,} steps (seeds "
        f"0-{seeds - 1}, drawn as those above, noise off) at {RATES_HZ[0]:g} Hz, its default, "
        f"and at {RATES_HZ[1]:g} Hz. At {RATES_HZ[0]:g} Hz {slow['trips']} steps tripped, "
        f"{slow['trips_at_pushed_valleys']} of them at a valley whose mid-stance took a push "
        f"or a pull; at {RATES_HZ[1]:g} Hz {fast['trips']}. At a shallow valley the foot passes "
        "the corner at the bisector, a fraction of a tick after mid-stance "
        "(`swing_constraint`), and a push applied at that mid-stance changes the stance "
        "leg's speed and not the swing leg's: until the next tick the hip torque is the one "
        "computed before the push, and the foot crosses the corner off its constraint. The "
        "faster control sees the push before the crossing. Figure: robustness/control_rate "
        "(PNG and PDF).",
        "",
        *rate_lines(rows),
        "",
    ]


# -- the energy price on the paper scenarios -----------------------------------------------------
def paper_cost_of_transport(paths: list[Path]) -> list[tuple[str, float, float, bool, bool]]:
    """(scenario, CoT of the eq. 21 walker, CoT of the default walker on the same ground, start
    and pushes, eq. 21 walker fell, default walker fell)."""
    import yaml

    out = []
    for p in paths:
        data = yaml.safe_load(p.read_text())
        paper = run_scenario(parse_scenario(as_walker(data, "eq21"), p.stem))
        robust = run_scenario(parse_scenario(as_walker(data, "robust"), p.stem))
        out.append(
            (p.stem, paper.summary["cost_of_transport"], robust.summary["cost_of_transport"],
             paper.fell, robust.fell)
        )  # fmt: skip
    return out


# -- figures -------------------------------------------------------------------------------------
def _save(fig, stem: Path) -> list[Path]:
    """``stem``.png and ``stem``.pdf (``stem`` may hold dots: 'survival_lambda_0.5')."""
    out = [stem.parent / f"{stem.name}.{ext}" for ext in ("png", "pdf")]
    fig.savefig(out[0], dpi=150)
    fig.savefig(out[1])
    return out


def _cell(r: tuple) -> float:
    """Map value of a survival row: 3 walked on, 2 no change, 1 fell before the change (the
    walker cannot walk the first slope: it fell before strike ``change_step``, the first on the
    new ground; the stance after strike ``change_step - 1`` does not depend on the new slope),
    0 fell after the change."""
    if r[3] == r[4]:
        return 2.0
    if r[5]:
        return 3.0
    return 1.0 if 0 <= r[6] < r[2] else 0.0


def _styled_pyplot():
    """pyplot with the package's style applied, whichever figure came before (make paper's, the
    sweep's): made alone, these figures had Matplotlib's defaults."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from walker_ros.analysis import style

    style.apply()
    return plt


def plot_survival(rows: list[tuple], path: Path, lambda_: float, max_change: float = 0.03):
    """Survival map: one panel per walker (rows) and change step (columns), slope before on x,
    slope after on y; the band |change| <= ``max_change`` of the claim is outlined."""
    plt = _styled_pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    steps = sorted({r[2] for r in rows})
    slopes = sorted({r[3] for r in rows})
    n = len(slopes)
    d = slopes[1] - slopes[0] if n > 1 else 0.005
    ext = (slopes[0] - d / 2, slopes[-1] + d / 2, slopes[0] - d / 2, slopes[-1] + d / 2)
    # fell after the change, cannot walk the first slope, no change, walked on
    cmap = ListedColormap(["#d6604d", "#bababa", "#ffffff", "#2166ac"])
    fig, axes = plt.subplots(
        len(WALKERS), len(steps), figsize=(3.0 * len(steps) + 1.0, 3.0 * len(WALKERS) + 0.9),
        sharex=True, sharey=True, squeeze=False, layout="none",  # tight_layout below
    )  # fmt: skip
    x = np.array([slopes[0] - d, slopes[-1] + d])
    for i, w in enumerate(WALKERS):
        sub = [r for r in rows if r[0] == w and (w == "passive" or r[1] == lambda_)]
        for j, s in enumerate(steps):
            ax = axes[i][j]
            z = np.full((n, n), np.nan)
            for r in sub:
                if r[2] == s:
                    b, a = slopes.index(r[3]), slopes.index(r[4])
                    z[a, b] = _cell(r)
            ax.imshow(z, origin="lower", extent=ext, cmap=cmap, vmin=0, vmax=3,
                      interpolation="nearest", aspect="equal")  # fmt: skip
            for off in (-max_change, max_change):
                ax.plot(x, x + off, color="black", lw=0.9, ls="--")
            falls = int(np.sum(z == 0.0))
            inside = [r for r in sub if r[2] == s and r[3] != r[4]
                      and abs(r[3] - r[4]) <= max_change + 1e-9]  # fmt: skip
            falls_in = sum(1 for r in inside if _cell(r) == 0.0)
            ax.set_xlim(ext[0], ext[1])
            ax.set_ylim(ext[2], ext[3])
            ax.set_title(
                f"{LABELS[w]}\nchange at step {s}: {falls} failures after it ({falls_in} in band)",
                fontsize=8.5,
            )
            if i == len(WALKERS) - 1:
                ax.set_xlabel(r"slope before, $\gamma_1$ [rad]")
            if j == 0:
                ax.set_ylabel(r"slope after, $\gamma_2$ [rad]")
            ax.tick_params(labelsize=7.5)
    fig.legend(
        handles=[
            Patch(color="#2166ac", label="walks on"),
            Patch(color="#d6604d", label="falls or trips after the change"),
            Patch(color="#bababa", label="cannot walk the first slope"),
            Patch(facecolor="#ffffff", edgecolor="0.6", label=r"no change ($\gamma_1 = \gamma_2$)"),
            plt.Line2D(
                [], [], color="black", ls="--", label=rf"$|\gamma_2 - \gamma_1| = {max_change}$"
            ),
        ],
        loc="lower center",
        ncol=3,
        fontsize=8.5,
        frameon=False,
    )
    starts = sorted({r[9] for r in rows if len(r) > 9 and not math.isnan(r[9])})
    start = (
        rf", start $\dot\theta_0 = {', '.join(f'{v:g}' for v in starts)}$"
        if starts
        else ", start on the gait"
    )
    fig.suptitle(
        rf"Single slope change, DCLF $\lambda = {lambda_}${start}: who walks on "
        r"($\geq 8$ steps past the change)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.075, 1, 0.97))
    out = _save(fig, path)
    plt.close(fig)
    return out


def plot_terrain(rows: list[tuple], path: Path):
    """Steps to fall on random terrain: one panel per sensor noise level, the fraction of the
    terrains (seeds) still walking after n steps, per walker (capped at the run length)."""
    plt = _styled_pyplot()

    col = {c: i for i, c in enumerate(TERRAIN_COLUMNS)}
    noises = sorted({r[col["noise_std_rad"]] for r in rows})
    fig, axes = plt.subplots(
        1, len(noises), figsize=(5.2 * len(noises), 4.6), squeeze=False, layout="none"
    )
    for j, noise in enumerate(noises):
        ax = axes[0][j]
        sub = [r for r in rows if r[col["noise_std_rad"]] == noise]
        cap = max(r[col["steps"]] for r in sub)
        for w in WALKERS:
            walked = np.sort([r[col[f"{w}_steps_walked"]] for r in sub])
            fell = [r[col[f"{w}_fell"]] for r in sub]  # failed: a fall or a trip (``walked``)
            trips = sum(1 for r in sub if r[col[f"{w}_fall_reason"]] == "trip")
            # S(n) = fraction that walked at least n steps; it drops just after each fall
            n = np.unique(np.concatenate([[0.5], walked, walked + 1, [cap]]))
            n = n[(n >= 0.5) & (n <= cap)]  # a walker still up at the cap stays up
            alive = [np.mean(walked >= k) for k in n]
            mean = float(np.mean(walked))
            label = (
                f"{LABELS[w]}: mean {mean:,.0f}, {sum(fell)}/{len(sub)} failed "
                f"({trips} tripped, {sum(fell) - trips} fell)"
            )
            ax.step(n, alive, where="post", color=COLORS[w], lw=1.8, label=label)
        ax.set_xscale("log")
        ax.set_xlim(0.5, cap * 1.05)
        ax.set_ylim(-0.03, 1.08)
        ax.set_xlabel("steps walked, $n$")
        ax.set_ylabel("fraction of terrains still walking")
        noise_txt = "off" if noise == 0 else rf"$\sigma = {noise:g}$ rad"
        ax.set_title(f"random terrain, {len(sub)} seeds, sensor noise {noise_txt}", fontsize=9.5)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def plot_energy(paper: list[tuple], terrain: list[tuple], path: Path):
    """Cost of transport of the default walker against the paper's (eq. 21) on the paper
    scenarios and on the stretches of random terrain both walked."""
    plt = _styled_pyplot()

    col = {c: i for i, c in enumerate(TERRAIN_COLUMNS)}
    names = [p[0].replace("paper_", "").replace("_", " ") for p in paper]
    a = [p[1] for p in paper]
    b = [p[2] for p in paper]
    clean = [r for r in terrain if r[col["noise_std_rad"]] == 0]
    if clean:
        names.append("random terrain\n(common stretch)")
        a.append(float(np.mean([r[col["eq21_cot_common"]] for r in clean])))
        b.append(float(np.mean([r[col["robust_cot_common"]] for r in clean])))
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(8.6, 3.9), layout="none")  # tight_layout below
    ax.bar(x - 0.2, a, 0.38, color=COLORS["eq21"], label=LABELS["eq21"])
    ax.bar(x + 0.2, b, 0.38, color=COLORS["robust"], label=LABELS["robust"])
    ax.set_xticks(x, names, fontsize=8)
    ax.set_ylabel(r"cost of transport $(W_P + (m/M) W_{hip}) / d$")
    ax.set_yscale("log")
    ax.set_title("The energy price of robustness (same ground, same pushes)", fontsize=10)
    ax.grid(alpha=0.3, axis="y", which="both")
    top = max(max(a), max(b))
    ax.set_ylim(min(min(a), min(b)) / 3, top * 6)
    ax.legend(fontsize=8, loc="upper left", ncol=2)
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def survival_summary(rows: list[tuple], max_change: float = 0.03) -> list[tuple]:
    """(walker, lambda, change_step, changes tried in the band, falls after the change in the
    band, falls after it outside the band, falls before the change (the first slope cannot be
    walked), largest push-off applied) per panel of the map."""
    keys = sorted({(r[0], r[1], r[2]) for r in rows}, key=lambda k: (WALKERS.index(k[0]), k[1:]))
    out = []
    for w, lam, s in keys:
        sub = [r for r in rows if (r[0], r[1], r[2]) == (w, lam, s) and r[3] != r[4]]
        inside = [r for r in sub if abs(r[3] - r[4]) <= max_change + 1e-9]
        outside = [r for r in sub if abs(r[3] - r[4]) > max_change + 1e-9]
        out.append(
            (w, lam, s, len(inside), sum(1 for r in inside if _cell(r) == 0.0),
             sum(1 for r in outside if _cell(r) == 0.0), sum(1 for r in sub if _cell(r) == 1.0),
             max(r[8] for r in sub))
        )  # fmt: skip
    return out


def terrain_summary(rows: list[tuple]) -> list[tuple]:
    """(noise, walker, seeds, failures (falls or trips), trips among them, mean steps walked to
    the failure, median, min) per noise level and walker."""
    col = {c: i for i, c in enumerate(TERRAIN_COLUMNS)}
    out = []
    for noise in sorted({r[col["noise_std_rad"]] for r in rows}):
        sub = [r for r in rows if r[col["noise_std_rad"]] == noise]
        for w in WALKERS:
            walked = [r[col[f"{w}_steps_walked"]] for r in sub]
            out.append(
                (noise, w, len(sub), sum(1 for r in sub if r[col[f"{w}_fell"]]),
                 sum(1 for r in sub if r[col[f"{w}_fall_reason"]] == "trip"),
                 float(np.mean(walked)), float(np.median(walked)), int(min(walked)))
            )  # fmt: skip
    return out


def _start_text(rows: list[tuple]) -> str:
    """How the runs of a survival map start (its ``theta_dot_mid_0`` column)."""
    starts = sorted({r[9] for r in rows if len(r) > 9 and not math.isnan(r[9])})
    if not starts:
        return "Every run starts on the gait of its first slope."
    txt = ", ".join(f"{v:g}" for v in starts)
    return (
        f"Every run starts at mid-stance 0 with theta' = {txt}, away from the gait, so a change "
        "at an early step meets the start transient."
    )


def report_lines(survival: list[tuple] | None, terrain: list[tuple] | None, paper) -> list:
    """The markdown of the robustness sweeps (walker_sweep's sweep.md, make paper's paper.md)."""
    lines: list[str] = []
    if survival:
        lines += [
            "Single slope changes (survival map): changes tried with |change| <= 0.03, failures "
            "(a fall or a trip) at or after the change among them and among the larger changes, "
            "runs that failed before "
            "the change (the walker cannot walk the first slope), the largest push-off applied "
            "(push_off_max = 0.6). " + _start_text(survival),
            "",
            "| walker | lambda | change at step | changes in band | failures in band | "
            "failures outside | failed before | max push-off |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for w, lam, s, n_in, f_in, f_out, f_pre, pmax in survival_summary(survival):
            lam_txt = "-" if w == "passive" else f"{lam:g}"
            lines.append(
                f"| {w} | {lam_txt} | {s} | {n_in} | {f_in} | {f_out} | {f_pre} | {pmax:.3f} |"
            )
        lines.append("")
    if terrain:
        steps = terrain[0][2]
        lines += [
            f"Random terrain ({steps} steps each, slopes in [-0.03, 0.04] changing every 1-6 "
            "steps, pushes and pulls in [-0.02, 0.06] at 20 % of the mid-stances): steps walked "
            f"to the first failure, a fall or a trip (capped at {steps}).",
            "",
            "| sensor noise (rad) | walker | terrains | failed | of them tripped | mean steps "
            "| median | least |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for noise, w, n, failed, tripped, mean, med, least in terrain_summary(terrain):
            lines.append(
                f"| {noise:g} | {w} | {n} | {failed} | {tripped} | {mean:,.1f} | {med:,.0f} "
                f"| {least} |"
            )
        col = {c: i for i, c in enumerate(TERRAIN_COLUMNS)}
        clean = [r for r in terrain if r[col["noise_std_rad"]] == 0]
        if clean:
            a = np.mean([r[col["eq21_cot_common"]] for r in clean])
            b = np.mean([r[col["robust_cot_common"]] for r in clean])
            n_common = np.mean([r[col["common_steps"]] for r in clean])
            full = np.mean([r[col["robust_cot"]] for r in clean])
            dist = sum(r[col["robust_distance"]] for r in clean)
            w_push = sum(r[col["robust_push_off_work"]] for r in clean)
            w_plan = sum(r[col["robust_push_off_work_planned"]] for r in clean)
            w_hip = 0.01 * sum(r[col["robust_hip_work_positive"]] for r in clean)
            w_hip_abs = 0.01 * sum(r[col["robust_hip_work"]] for r in clean)
            lines += [
                "",
                f"Cost of transport on random terrain (noise off): over the stretch both DCLF "
                f"walkers walked (mean {n_common:.1f} steps) eq. 21 {a:.4f}, default {b:.4f}; the "
                f"default over its whole walk {full:.4f}, of which push-offs "
                f"{w_push / dist:.4f} and the hip's positive work (m/M = 0.01) "
                f"{w_hip / dist:.4f} (its absolute work {w_hip_abs / dist:.4f}). The push-offs "
                f"chosen at contact changed the push-off work by {(w_push - w_plan) / dist:+.4f} "
                f"per unit distance against what the mid-stance commands had planned "
                f"({100 * (w_push - w_plan) / w_plan:+.1f} %).",
            ]
        lines.append("")
    if paper:
        lines += [
            "Cost of transport on the paper scenarios (the same ground, start and pushes): the "
            "eq. 21 walker against the default walker.",
            "",
            "| scenario | eq. 21 | default | ratio |",
            "| --- | --- | --- | --- |",
        ]
        for name, a, b, fa, fb in paper:
            note = (" (fell)" if fa else "", " (fell)" if fb else "")
            lines.append(f"| {name} | {a:.5f}{note[0]} | {b:.5f}{note[1]} | {b / a:.3f} |")
        lines.append("")
    return lines


def _chunk_progress(say, what: str, total: int):
    """A progress callback for ``run_chunks``: at every tenth of the chunks and at the end."""
    from walker_ros.analysis.sweep import chunk_progress

    text = f"robustness: {what}, {{done}} of {{total}} chunks done"
    return chunk_progress(say, text, every=max(1, total // 10))


def write_csv(path: Path, header: list[str], rows: list[tuple]) -> None:
    """A table as CSV: its header row, then its rows (make paper's, walker_sweep's)."""
    import csv

    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


SECTION_INTRO = (
    "The default walker chooses each push-off at its contact, with the ground just measured "
    "(README, 'Robust walking'); the paper's walker (eq. 21) chooses it at mid-stance with the "
    "slope of the previous strike."
)


def survival_section(out: Path, quick: bool = False, say=print) -> list[str]:
    """``make paper``'s survival map (lambda 0.5, one slope change at steps 1, 3 and 12 from the
    start ``SURVIVAL_START``, slopes on a 0.005 grid): figure and table in ``out``, markdown
    returned. ``quick``: a coarse version (the test of ``make paper``)."""
    from walker_ros.analysis.sweep import run_chunks

    out.mkdir(parents=True, exist_ok=True)
    slopes = tuple(round(float(x), 6) for x in np.linspace(-0.03, 0.04, 5 if quick else 15))
    steps = (1, 12) if quick else (1, 3, 12)
    chunks = survival_chunks(slopes, (0.5,), steps, theta_dot_mid_0=SURVIVAL_START)
    say(f"robustness: survival map, {len(chunks) * len(slopes)} runs")
    progress = _chunk_progress(say, "survival map", len(chunks))
    survival = [r for part in run_chunks(survival_chunk, chunks, progress=progress) for r in part]
    write_csv(out / "survival.csv", SURVIVAL_COLUMNS, survival)
    plot_survival(survival, out / "survival_lambda_0.5", 0.5)
    return [
        "## Robust walking on ground not yet measured (issue 13)",
        "",
        f"{SECTION_INTRO} Figure: robustness/survival_lambda_0.5 (PNG and PDF). Full maps over "
        "lambda: `walker_sweep --sweeps survival`.",
        "",
        *report_lines(survival, None, None),
    ]


def terrain_section(out: Path, scenarios: Path, quick: bool = False, say=print) -> list[str]:
    """``make robustness``: random terrain (4 terrains of 10,000 steps, sensor noise off and
    1e-4 rad) and the energy price on it and on the paper scenarios; figures and tables in
    ``out``, markdown returned. ``quick``: 2 short terrains (its test)."""
    from walker_ros.analysis.sweep import run_chunks

    out.mkdir(parents=True, exist_ok=True)
    n_steps, seeds = (120, 2) if quick else (10000, 4)
    say(f"robustness: random terrain, {2 * seeds} terrains of {n_steps} steps, 3 walkers each")
    chunks = [TerrainChunk(s, n_steps, noise) for noise in (0.0, 1e-4) for s in range(seeds)]
    progress = _chunk_progress(say, "random terrain", len(chunks))
    terrain = run_chunks(terrain_chunk, chunks, progress=progress)
    paper = paper_cost_of_transport(sorted(scenarios.glob("paper_*.yaml")))
    write_csv(out / "terrain.csv", TERRAIN_COLUMNS, terrain)
    plot_terrain(terrain, out / "terrain")
    plot_energy(paper, terrain, out / "energy")
    return [
        "## Random terrain and the price in energy (issue 13)",
        "",
        "The same three walkers on long random terrains (`make robustness`). Figures: "
        "robustness/terrain, robustness/energy (PNG and PDF). More terrains: "
        "`walker_sweep --sweeps terrain`.",
        "",
        *report_lines(None, terrain, paper),
    ]
