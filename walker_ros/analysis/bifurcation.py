"""Passive gaits over slope as a figure: the bifurcation diagram of the simplest walker, and what
the ``exact`` reference costs where no stable period-one gait exists.

``bifurcation_figure`` draws (a) both period-one branches from slope 0 to where they end, on log
axes (theta* ~ slope^(1/3)), and (b) the period-doubling cascade (period 1, 2, 4, 8), each branch
solid where stable and dashed where not, over the attractor of the passive walker simulated
stride by stride (grey dots: the gait it settles on, or where it falls). The branches come from
``core.gait.poincare`` (continuation); the attractor is an independent simulation of the same map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from walker_ros.analysis import style
from walker_ros.core.control.dclf import LAMBDA
from walker_ros.core.gait.poincare import (
    NoGait,
    branch_data,
    first_flip,
    passive_gait,
    stable_spans,
)
from walker_ros.core.gait.stride import stride_map
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.scenario import parse_scenario

CASCADE = ("long", "period2", "period4", "period8")
_COLORS = {
    "long": style.OKABE_ITO["blue"],
    "short": style.OKABE_ITO["vermillion"],
    "period2": style.OKABE_ITO["green"],
    "period4": style.OKABE_ITO["purple"],
    "period8": style.OKABE_ITO["orange"],
}
_LABELS = {
    "long": "long-period gait (period 1)",
    "short": "short-period gait (period 1)",
    "period2": "period 2",
    "period4": "period 4",
    "period8": "period 8",
}


@dataclass(frozen=True)
class Attractor:
    """Where the passive walker settles, slope by slope: ``theta[i]`` the stance angles after its
    last strikes at ``slope_rad[i]`` (empty where it fell)."""

    slope_rad: np.ndarray
    theta: tuple[np.ndarray, ...]

    @property
    def first_fall_rad(self) -> float:
        """The lowest slope where the walker fell (nan if it never did)."""
        fell = [s for s, th in zip(self.slope_rad, self.theta, strict=True) if th.size == 0]
        return float(min(fell)) if fell else math.nan


def passive_attractor(
    slopes: np.ndarray, transient: int = 200, keep: int = 64, perturbation: float = 1e-4
) -> Attractor:
    """Simulate the passive stride map at each slope (increasing), starting from the previous
    slope's last state (or from the long gait, slightly perturbed, after a fall), and keep the
    stance angle of the last ``keep`` of ``transient + keep`` strides."""
    thetas: list[np.ndarray] = []
    x: np.ndarray | None = None
    for slope in slopes:
        if x is None:
            g = passive_gait(float(slope))
            x = np.array([g.theta + perturbation, g.theta_dot])
        seen = []
        try:
            for k in range(transient + keep):
                x = stride_map(x, float(slope))
                if k >= transient:
                    seen.append(float(x[0]))
        except NoGait:
            seen, x = [], None
        thetas.append(np.array(seen))
    return Attractor(np.asarray(slopes, dtype=float), tuple(thetas))


def _complement(
    spans: list[tuple[float, float]], lo: float, hi: float
) -> list[tuple[float, float]]:
    """The parts of [lo, hi] outside ``spans`` (sorted, disjoint)."""
    out, at = [], lo
    for a, b in spans:
        if a > at:
            out.append((at, a))
        at = max(at, b)
    if at < hi:
        out.append((at, hi))
    return out


def _draw_branch(ax, gait: str, sheets: bool, lo: float = 0.0, hi: float = math.inf) -> None:
    """One branch, solid where stable, dashed where not; every orbit point when ``sheets``. The
    stable pieces are the located stable spans (``stable_spans``: they end at the flip or
    stability event itself), each piece's ends interpolated on the branch, so that a stable line
    stops at its flip and the dashed line starts there."""
    d = branch_data(gait)
    s_all = d.slope_rad
    if np.any(np.diff(s_all) <= 0):  # not a graph over slope: no interpolation at the events
        order = np.argsort(s_all)
    else:
        order = np.arange(s_all.size)
    s_all = s_all[order]
    first, last = float(s_all[0]), float(s_all[-1])
    stable = [(max(a, first), min(b, last)) for a, b in stable_spans(gait)]
    kinds = [(stable, "-", 1.6), (_complement(stable, first, last), "--", 0.9)]
    color = _COLORS[gait]
    for k in range(d.period if sheets else 1):
        th = d.theta[order, k]
        for spans, dash, width in kinds:
            for a, b in spans:
                a, b = max(a, lo), min(b, hi)
                if b <= a:
                    continue
                inside = (s_all > a) & (s_all < b)
                xs = np.concatenate([[a], s_all[inside], [b]])
                ax.plot(xs, np.interp(xs, s_all, th), dash, color=color, lw=width)
    if stable:
        ax.plot([], [], "-", color=color, lw=1.6, label=_LABELS[gait])
    else:  # an everywhere-unstable branch is labelled by its dashed line
        ax.plot([], [], "--", color=color, lw=0.9, label=_LABELS[gait] + ", unstable everywhere")


def bifurcation_figure(
    out_dir: Path,
    cascade_slopes: tuple[float, float] = (0.0145, 0.0195),
    attractor_points: int = 200,
    transient: int = 200,
    keep: int = 64,
) -> dict:
    """Write ``bifurcation.png`` and ``bifurcation.pdf`` into ``out_dir``; return the numbers it
    shows (onsets, ends, where the passive walker first falls) and the paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    onsets = {}
    for g in CASCADE:
        flip = first_flip(g)
        if flip is not None:
            onsets[g] = flip.slope_rad
    ends = {}
    for g in ("long", "short", "period2"):
        end = next(e for e in branch_data(g).events if e.kind == "end")
        ends[g] = (end.slope_rad, end.note)
    lo, hi = cascade_slopes
    attractor = passive_attractor(np.linspace(lo, hi, attractor_points), transient, keep)

    fig, (a, b) = style.figure("two", 0.46, 1, 2, gridspec_kw={"width_ratios": [1, 1.25]})
    for g in ("long", "short"):
        _draw_branch(a, g, sheets=False)
    _draw_branch(a, "period2", sheets=True)
    for g, (slope, _) in ends.items():
        d = branch_data(g)
        a.plot(slope, d.theta[-1, 0], "x", color=_COLORS[g], ms=7, mew=1.5)
    a.plot([], [], "kx", ms=7, mew=1.5, label=r"end: stance foot lifts (eq. 9)")
    a.axvline(onsets["long"], color="0.4", lw=0.8, ls=":")
    a.set_xscale("log")
    a.set_yscale("log")
    a.set_xlabel(style.label("gamma", "angle", "slope"))
    a.set_ylabel(r"stance angle after the strike $\theta^*$ [rad]")
    a.set_title("period-one gaits, to their ends")
    a.grid(alpha=0.3, which="both")

    for s, th in zip(attractor.slope_rad, attractor.theta, strict=True):
        if th.size:
            b.plot(np.full(th.size, s), th, ".", color="0.5", ms=1.2, mew=0, rasterized=True)
    b.plot([], [], ".", color="0.5", ms=6, label=f"passive walker, simulated (last {keep} strides)")
    for g in CASCADE:
        _draw_branch(b, g, sheets=True, lo=lo, hi=hi)
    ymin, ymax = b.get_ylim()
    for k, slope in enumerate(onsets.values(), start=1):
        b.axvline(slope, color="0.4", lw=0.7, ls=":")
        # close onsets: alternate sides of the line
        side = {"ha": "right", "x": slope - 2e-5} if k % 2 == 1 and k > 2 else {"ha": "left"}
        x = side.pop("x", slope + 2e-5)
        b.text(x, ymax, rf"$\gamma_{k}$", va="top", fontsize=7, **side)
    fall = attractor.first_fall_rad
    if not math.isnan(fall):
        b.axvspan(fall, hi, color="0.9", zorder=0)
        b.text(0.5 * (fall + hi), ymin + 0.03 * (ymax - ymin), "falls", ha="center", fontsize=7)
    b.set_ylim(ymin, ymax)
    b.set_xlim(lo, hi)
    b.set_xlabel(style.label("gamma", "angle", "slope"))
    b.set_ylabel(r"$\theta^*$ [rad]")
    b.set_title("period-doubling cascade (solid: stable, dashed: unstable)", pad=10)
    b.grid(alpha=0.3)
    ha, la = a.get_legend_handles_labels()
    hb, lb = b.get_legend_handles_labels()
    seen = dict(zip(la, ha, strict=True))
    seen.update(zip(lb, hb, strict=True))
    fig.legend(list(seen.values()), list(seen.keys()), loc="outside lower center", ncol=3)
    style.panel_letters([a, b])
    png = style.save(fig, out_dir / "bifurcation")
    pdf = png.with_suffix(".pdf")
    return {"png": png, "pdf": pdf, "onsets": onsets, "ends": ends, "first_fall": fall}


def bifurcation_notes(result: dict) -> list[str]:
    """Rows of ``paper.md``'s table for the numbers of ``bifurcation_figure``."""
    on = result["onsets"]
    gammas = [on[g] for g in CASCADE if g in on]
    rows = [
        "| passive gaits | period doubling | onsets (eigenvalue -1, located on the branches): "
        + ", ".join(f"period {2**k}: {s:.6f}" for k, s in enumerate(gammas, start=1))
        + " |"
    ]
    if len(gammas) >= 4:
        d1 = (gammas[1] - gammas[0]) / (gammas[2] - gammas[1])
        d2 = (gammas[2] - gammas[1]) / (gammas[3] - gammas[2])
        rows.append(f"| passive gaits | Feigenbaum ratios | {d1:.3f}, {d2:.3f} (limit 4.669) |")
    ends = ", ".join(f"{g} {s:.4f}" for g, (s, _) in result["ends"].items())
    rows.append(f"| passive gaits | branch ends (stance foot would lift, eq. 9) | {ends} |")
    rows.append(
        f"| passive gaits | simulated passive walker first falls at | {result['first_fall']:.5f} |"
    )
    return rows


def exact_reference_costs(
    slopes: tuple[float, ...] = (0.016, 0.02, 0.025, 0.03, 0.04),
    impulse: float = 0.02,
    steps: int = 40,
    lambda_: float = LAMBDA.default,
) -> list[dict]:
    """The DCLF walker beyond the flip with three candidate references, from a push: the unstable
    long-period orbit (what ``exact`` uses), the short-period orbit (what an uncontinued Newton
    solve returned), and eq. 21. Per run: steps to converge, mean hip work per step and the least
    foot clearance over the last 10 steps. The walker is the paper's (its swing planner, the
    cubic of sec. 3.3, as the paper scenarios select): the references are what differs."""
    rows = []
    for slope in slopes:
        candidates = {
            "long orbit": ("fixed", passive_gait(slope, "long").theta_dot_mid),
            "short orbit": ("fixed", passive_gait(slope, "short").theta_dot_mid),
            "eq. 21": ("eq21", None),
        }
        for name, (mode, ref) in candidates.items():
            spec: dict = {
                "steps": steps,
                "lambda": lambda_,
                "slope": slope,
                "reference": mode,
                "disturbances": [{"step": 0, "impulse": impulse}],
                "swing_planner": "cubic",
            }
            if ref is not None:
                spec["theta_dot_ref"] = ref
            res = run_scenario(parse_scenario(spec))
            done = [r for r in res.rows if not math.isnan(r.step_length)][-10:]
            rows.append(
                {
                    "slope": slope,
                    "reference": name,
                    "theta_dot_ref": res.rows[-1].theta_dot_ref,
                    "fell": res.fell,
                    "steps_to_converge": res.summary["steps_to_converge"],
                    "hip_work_per_step": float(np.mean([r.hip_work for r in done])),
                    "min_clearance": float(min(r.min_foot_clearance for r in done)),
                }
            )
    return rows


def exact_reference_costs_at(slope: float) -> list[dict]:
    """``exact_reference_costs`` at one slope: one task of a process pool (``sweep.run_chunks``)."""
    return exact_reference_costs(slopes=(slope,))


def exact_reference_notes(rows: list[dict]) -> list[str]:
    """Rows of ``paper.md``'s table for ``exact_reference_costs``: per reference, over the slopes,
    the range of steps to converge, mean hip work per step and least clearance."""
    out = []
    for name in dict.fromkeys(r["reference"] for r in rows):
        mine = [r for r in rows if r["reference"] == name]
        slopes = f"{mine[0]['slope']}-{mine[-1]['slope']}"
        conv = [r["steps_to_converge"] for r in mine]
        hip = [r["hip_work_per_step"] for r in mine]
        clear = [r["min_clearance"] for r in mine]
        fell = sum(r["fell"] for r in mine)
        out.append(
            f"| DCLF beyond the flip, reference: {name} | slopes {slopes}, push 0.02, lambda 0.5 "
            f"| falls {fell}; converges in {min(conv)}-{max(conv)} steps; hip work per step "
            f"{min(hip):.3f}-{max(hip):.3f} (mean of the last 10); clearance >= "
            f"{min(clear) * 1000:.1f} mm |"
        )
    return out
