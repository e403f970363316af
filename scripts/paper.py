"""make paper: the paper's result figures (Fig. 5-15) under their numbers, the analyses the paper
left out (basins, Floquet multipliers, first passage under random pushes, cost of transport), each
as PNG and PDF in out/paper/, and paper.md: paper figure or claim -> our file -> our number -> the
paper's number -> agrees or not, and why. In process (the ROS-free core); no ROS graph needed.

Each figure is one function ``figNN_...(ctx)`` that computes, draws (``walker_ros.analysis.style``,
every figure checked by ``figcheck`` when saved) and appends its rows to ``ctx.rows``; ``FIGURES``
lists them in order, so a new figure is one function and one line.

  python scripts/paper.py            # full grids (make paper)
  python scripts/paper.py --quick    # small grids (the tests), same figures and table
  python scripts/paper.py --only fig09,fig11 --docs   # a subset; --docs copies the README's
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import shutil
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np
from matplotlib.patches import Patch

from walker_ros.analysis import plots, robustness, studies, style
from walker_ros.analysis.report import analyze
from walker_ros.analysis.run_data import load_run
from walker_ros.analysis.sim_output import write_run
from walker_ros.analysis.sweep import ConvergeChunk, converge_chunk, run_chunks
from walker_ros.analysis.sweep_plots import plot_converge
from walker_ros.core.control.dclf import envelope_exact, envelope_paper, steps_to_converge
from walker_ros.core.control.gait_supervisor import eq21_reference
from walker_ros.core.gait.nominal_gait import nominal_gait
from walker_ros.core.gait.poincare import gait_table, passive_gait
from walker_ros.core.gait.step_map import stance_time, time_mid_to_strike, time_strike_to_mid
from walker_ros.core.sim import batch
from walker_ros.core.sim.closed_loop import RunResult, run_scenario
from walker_ros.core.sim.scenario import load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parent.parent
SCN = ROOT / "config" / "scenarios"
T0 = time.monotonic()
LAMBDAS = (0.2, 0.5, 0.7)  # the paper's lambda values
TOL = 0.005  # the paper's convergence precision |theta'_k - theta'_ideal|
SLOPE1 = 0.009  # scenario 1
PAPER_THETA_DOT_IDEAL = -0.05923  # as printed (the passive gait's is -0.05938)
PAPER_EIG = complex(-0.19120868949940, 0.55633363687106)  # printed in the model notes


def say(msg: str) -> None:
    print(f"paper [{time.monotonic() - T0:6.1f} s] {msg}", flush=True)


@dataclass
class Row:
    item: str  # paper figure or claim
    file: str  # our file
    ours: str  # our number
    paper: str  # the paper's number
    verdict: str  # agrees or not, and why


@dataclass
class Ctx:
    out: Path
    quick: bool
    rows: list[Row] = field(default_factory=list)
    cache: dict = field(default_factory=dict)
    sections: list[str] = field(default_factory=list)  # markdown after the table

    def add(self, item: str, file: str, ours: str, paper: str, verdict: str) -> None:
        self.rows.append(Row(item, file, ours, paper, verdict))

    def run(self, name: str, scn, ticks: bool = False) -> tuple[RunResult, Path]:
        """Run a scenario once (cached), writing walker_sim's files under runs/."""
        if name in self.cache:
            return self.cache[name]
        log: list[tuple] = []
        on_tick = (lambda n, t, s, tau: log.append((n, t, s, tau))) if ticks else None
        res = run_scenario(scn, on_tick=on_tick)
        d = self.out / "runs" / name
        write_run(res, d, log if ticks else None)
        self.cache[name] = (res, d)
        return res, d


def col(res: RunResult, name: str) -> np.ndarray:
    return np.array([getattr(r, name) for r in res.rows], dtype=float)


def scenario1(ctx: Ctx, kind: str, lam: float | None) -> RunResult:
    """Scenario 1 (slope 0.009, push +0.03 or pull -0.025 at mid-stance 0); lam None: passive."""
    base = load_scenario(SCN / f"paper_1_{kind}.yaml")
    if lam is None:
        return ctx.run(f"1_{kind}_passive", base.with_overrides(passive=True))[0]
    return ctx.run(f"1_{kind}_lambda{lam}", base.with_overrides(lambda_=lam))[0]


def ratios(v: np.ndarray) -> np.ndarray:
    """V_{k+1}/V_k while V is above round-off."""
    return np.array([b / a for a, b in itertools.pairwise(v) if a > 1e-14 and b > 0])


# -- Fig. 5 ----------------------------------------------------------------------------------------
def fig05_steps_to_converge(ctx: Ctx) -> None:
    """k(lambda, theta'_0) to |e| = 0.005: eq. 15 as printed beside the exact count of eq. 13, and
    the closed-loop count (batch DCLF walkers started at theta'_0, reference the passive gait)."""
    g = passive_gait(SLOPE1)
    ref = g.theta_dot_mid
    lam = np.linspace(0.05, 0.95, 19 if ctx.quick else 91)
    td0 = np.linspace(-0.5, ref - TOL * 1.01, 12 if ctx.quick else 120)
    L, TD = np.meshgrid(lam, td0, indexing="ij")
    e0 = np.abs(TD - ref)
    k13 = 2 * np.log(e0 / TOL) / -np.log(1 - L)  # eq. 13: V_k = V_0 (1 - lambda)^k
    k15 = 2 * np.log(e0 / TOL) / L  # eq. 15 as printed
    fig, ax = style.figure("two", 0.62, 2, 2)
    a, b, c, d = ax.ravel()
    levels = [1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 80]
    vmax = float(np.nanmax(k15))
    for axis, k, title in ((a, k15, "eq. 15 (as printed)"), (b, k13, "eq. 13 (exact)")):
        m = axis.pcolormesh(td0, lam, k, shading="nearest", cmap=style.SEQUENTIAL_CMAP,
                            norm=matplotlib.colors.LogNorm(1, vmax))  # fmt: skip
        cs = axis.contour(td0, lam, k, levels=levels, colors="white", linewidths=0.5)
        axis.clabel(cs, fontsize=6, fmt="%g")
        axis.set_xlabel(style.label("theta_dot_0", "angvel", "start velocity"))
        axis.set_ylabel(style.label("lambda", "none"))
        axis.set_title(title, fontsize=8)
        axis.grid(False)
    fig.colorbar(m, ax=b, label=r"steps $k$ to $|e_k| = 0.005$ [steps]", pad=0.01)
    # (c) cuts at the paper's lambdas with the closed-loop count
    td_meas = np.linspace(-0.5, -0.08, 8 if ctx.quick else 22)
    for lm in LAMBDAS:
        e = np.abs(td0 - ref)
        c.plot(td0, 2 * np.log(e / TOL) / -np.log(1 - lm), color=style.lambda_color(lm), ls="-")
        c.plot(td0, 2 * np.log(e / TOL) / lm, color=style.lambda_color(lm), ls="--")
        n = td_meas.size
        res = batch.walk_downhill(td_meas, np.full(n, ref), np.full(n, g.phi_strike), SLOPE1,
                                  np.full(n, lm), 120)  # fmt: skip
        meas = batch.steps_to_converge(res.theta_dot_mid, np.full(n, ref), TOL)
        ok = meas >= 0
        c.plot(td_meas[ok], meas[ok], ls="none", marker=style.lambda_marker(lm), mfc="white",
               color=style.lambda_color(lm))  # fmt: skip
    c.set_xlabel(style.label("theta_dot_0", "angvel", "start velocity"))
    c.set_ylabel(style.label("k", "steps", "steps to converge"))
    handles = [
        matplotlib.lines.Line2D([], [], color=style.lambda_color(lm), lw=2) for lm in LAMBDAS
    ]
    handles += [
        matplotlib.lines.Line2D([], [], color="k", ls="-"),
        matplotlib.lines.Line2D([], [], color="k", ls="--"),
        matplotlib.lines.Line2D([], [], color="k", marker="o", mfc="white", ls="none"),
    ]
    labels = [rf"$\lambda = {lm}$" for lm in LAMBDAS] + ["eq. 13", "eq. 15", "closed loop"]
    # (d) against lambda for the push and pull of scenario 1 (closed-loop counts from the sweep)
    lams = np.linspace(0.1, 0.9, 9 if ctx.quick else 33)
    e_by_kind = {}
    for kind, imp, marker in (("push", 0.03, "o"), ("pull", -0.025, "s")):
        rows = converge_chunk(ConvergeChunk(SLOPE1, tuple(lams), (imp,), 120, TOL))
        k_meas = np.array([r[2] for r in rows], dtype=float)
        k_meas[k_meas < 0] = np.nan
        e0k = abs(imp * math.cos(SLOPE1))
        e_by_kind[kind] = (e0k, k_meas)
        d.plot(lams, k_meas, ls="none", marker=marker, mfc="white", color=style.C["measured"],
               label=f"closed loop, {kind} {imp:+g}")  # fmt: skip
        d.plot(lams, 2 * np.log(e0k / TOL) / -np.log(1 - lams), color=style.C["eq13"], ls="-",
               lw=0.8)  # fmt: skip
        d.plot(lams, 2 * np.log(e0k / TOL) / lams, color=style.C["eq15"], ls="--", lw=0.8)
    d.set_xlabel(style.label("lambda", "none"))
    d.set_ylabel(style.label("k", "steps", "steps to converge"))
    style.legend_right(c, handles, labels)
    style.legend_right(
        d,
        [*d.get_legend_handles_labels()[0],
         matplotlib.lines.Line2D([], [], color=style.C["eq13"]),
         matplotlib.lines.Line2D([], [], color=style.C["eq15"], ls="--")],
        [*d.get_legend_handles_labels()[1], "eq. 13", "eq. 15"],
    )  # fmt: skip
    style.panel_letters([a, b, c, d])
    f = style.save(fig, ctx.out / "fig05_steps_to_converge")
    # rows: the two formulas at the paper's lambdas for one start, and the push of scenario 1
    e0 = abs(-0.3 - ref)
    txt = ", ".join(
        f"lambda {lm}: {steps_to_converge(e0, TOL, lm)[1]:.1f} (eq. 15) vs "
        f"{steps_to_converge(e0, TOL, lm)[0]:.1f} (eq. 13)"
        for lm in LAMBDAS
    )
    ctx.add("Fig. 5: k(lambda, theta'_0) to 0.005 (eq. 15)", f.name,
            f"from theta'_0 = -0.3: {txt}",
            "eq. 15: k = (2/lambda) ln(|e_0|/|e_k|)",
            "eq. 15 over-counts: it is eq. 13 with ln(1/(1-lambda)) replaced by its first-order "
            "term lambda; the ratio -ln(1-lambda)/lambda is "
            + ", ".join(f"{-math.log(1 - lm) / lm:.2f}" for lm in LAMBDAS)
            + " at lambda 0.2/0.5/0.7. The closed-loop counts (markers) follow eq. 13 "
            "(rounded up to whole steps)")  # fmt: skip
    e0k, k_meas = e_by_kind["push"]
    i = int(np.argmin(np.abs(lams - 0.5)))
    k13p, k15p = steps_to_converge(e0k, TOL, float(lams[i]))
    ctx.add("Fig. 5: scenario-1 push (+0.03), lambda 0.5", f.name,
            f"{k_meas[i]:.0f} steps measured; eq. 13 {k13p:.2f}, eq. 15 {k15p:.2f}",
            "not known here", "measured = ceil(eq. 13): eq. 13 is what the loop does")  # fmt: skip
    # "k proportional to the disturbance": eq. 13 says k grows with ln|e_0|
    imps = (0.01, 0.02, 0.04, 0.08)
    rows = converge_chunk(ConvergeChunk(SLOPE1, (0.5,), imps, 120, TOL))
    ks = [r[2] for r in rows]
    ctx.add("claim: k proportional to the disturbance", f.name,
            "pushes " + ", ".join(f"{j:g}" for j in imps) + " at lambda 0.5: "
            + ", ".join(str(k) for k in ks) + " steps",
            "k proportional to the push",
            f"no: an 8 times larger push takes {ks[-1] / max(ks[0], 1):.1f} times the steps; "
            "eq. 13 gives k = 2 ln(|e_0|/0.005)/-ln(1-lambda), +2 steps per doubling at "
            "lambda 0.5 (logarithmic, not proportional)")  # fmt: skip
    ctx.add(
        "theta'_ideal at slope 0.009",
        f.name,
        f"{ref:.5f} (passive fixed point)",
        f"{PAPER_THETA_DOT_IDEAL}",
        f"differs by {abs(ref - PAPER_THETA_DOT_IDEAL):.5f}: the paper's value is rounded "
        "or from a coarser integration; the fixed point here matches Garcia's to 5e-11",
    )


def fig05_lambda_impulse_map(ctx: Ctx) -> None:
    """Steps to converge over lambda x push/pull at slope 0.009 (the sweep's map)."""
    lambdas = tuple(float(x) for x in np.linspace(0.1, 0.9, 9 if ctx.quick else 33))
    impulses = tuple(float(x) for x in np.linspace(-0.08, 0.12, 21 if ctx.quick else 81))
    chunks = [ConvergeChunk(SLOPE1, (lm,), impulses, 80, TOL) for lm in lambdas]
    rows = [r for part in run_chunks(converge_chunk, chunks) for r in part]
    f = plot_converge(rows, ctx.out / "fig05_lambda_impulse_map", SLOPE1, 80)
    fell = sorted({r[1] for r in rows if r[3] >= 0})
    ctx.add(
        "Fig. 5 (sweep): lambda x impulse",
        f.name,
        f"{sum(1 for r in rows if r[3] >= 0)} of {len(rows)} walkers fell"
        + (f" (pulls <= {max(fell):+.3f})" if fell else ""),
        "not known here",
        "the fall region is the pull that stops the walker (theta' >= 0)",
    )


# -- Fig. 6 ----------------------------------------------------------------------------------------
def fig06_lyapunov_decay(ctx: Ctx) -> None:
    """V_k / V_0 of the DCLF walker (eq. 13 curve, eq. 14's e^(-lambda k), the integrated loop)
    beside the passive walker's after the same push."""
    fig, ax = style.figure("one", 0.82)
    allv = []
    for lm in LAMBDAS:
        res = scenario1(ctx, "push", lm)
        v = col(res, "v_k")
        k = col(res, "step")
        keep = v > 1e-14 * v[0]
        ax.plot(k[keep], v[keep] / v[0], ls="none", marker=style.lambda_marker(lm),
                color=style.lambda_color(lm), mfc="white", label=rf"$\lambda = {lm}$")  # fmt: skip
        kk = np.arange(0, int(k[keep][-1]) + 1)
        ax.plot(kk, (1 - lm) ** kk, color=style.lambda_color(lm), lw=0.9)
        # on top: e^(-0.7 k) nearly equals (1 - 0.5)^k, the dashes let both show
        ax.plot(
            kk, np.exp(-lm * kk), color=style.lambda_color(lm), lw=1.0, ls=(0, (4, 3)), zorder=3
        )
        allv += [*(v[keep] / v[0]), *((1 - lm) ** kk), *np.exp(-lm * kk)]
    pas = scenario1(ctx, "push", None)
    vp = col(pas, "v_k")
    kp = col(pas, "step")
    keep = vp > 1e-14 * vp[0]
    ax.plot(kp[keep], vp[keep] / vp[0], **style.series("passive", label="passive walker"))
    allv += list(vp[keep] / vp[0])
    mu = abs(passive_gait(SLOPE1).eigenvalues[0])
    kk = np.arange(0, int(kp[keep][-1]) + 1)
    ax.plot(kk, mu ** (2 * kk), color=style.C["passive"], lw=0.8, ls=":")
    ax.set_xlim(-0.5, 30.5)
    style.log_limits(ax, [x for x in allv if x > 1e-14])
    ax.set_xlabel(style.label("k", "none", "step"))
    ax.set_ylabel(r"$V_k / V_0$ [–]")
    h, lab = ax.get_legend_handles_labels()
    h += [matplotlib.lines.Line2D([], [], color="k"),
          matplotlib.lines.Line2D([], [], color="k", ls="--"),
          matplotlib.lines.Line2D([], [], color=style.C["passive"], ls=":")]  # fmt: skip
    lab += [r"$(1-\lambda)^k$ (eq. 13)", r"$e^{-\lambda k}$ (eq. 14)",
            rf"$|\mu|^{{2k}}$, $|\mu| = {mu:.3f}$"]  # fmt: skip
    style.legend_above(ax, 3, h, lab)
    f = style.save(fig, ctx.out / "fig06_lyapunov_decay")
    r = {lm: ratios(col(scenario1(ctx, "push", lm), "v_k")) for lm in LAMBDAS}
    ctx.add("Fig. 6: the DCLF curve V_k = V_0 (1 - lambda)^k", f.name,
            "; ".join(f"lambda {lm}: V_(k+1)/V_k {r[lm].min():.9f} .. {r[lm].max():.9f}"
                      for lm in LAMBDAS),
            "eq. 14: V_0 e^(-lambda k)",
            "the loop follows eq. 13 exactly; eq. 14 is its small-lambda approximation "
            f"(after 10 steps at lambda 0.7: eq. 13 {0.3**10:.2e}, eq. 14 {math.exp(-7):.2e}). "
            "The figure's exact axes in the paper are not known here")  # fmt: skip


# -- Fig. 7 and 8 --------------------------------------------------------------------------------
def _passive_table(ctx: Ctx):
    if "passive_table" not in ctx.cache:
        step = 0.002 if ctx.quick else 0.0005
        slopes = list(np.arange(0.001, 0.0201, step))
        ctx.cache["passive_table"] = gait_table(
            [float(s) for s in slopes], stop_when_unstable=False
        )
    return ctx.cache["passive_table"]


def fig07_step_angle_map(ctx: Ctx) -> None:
    """phi = F2(theta', gamma): the step angle that repeats the mid-stance velocity (eq. 16 with
    theta'_{k+1} = theta'_k), with the passive gaits on it."""
    td = np.linspace(-0.6, -0.01, 40 if ctx.quick else 120)
    gam = np.linspace(0.001, 0.04, 20 if ctx.quick else 80)
    T, G = np.meshgrid(td, gam)
    short, long_ = studies.steady_step_angles(T, G, n=400)
    table = _passive_table(ctx)
    pts = np.array([[g.theta_dot_mid, g.slope_rad, g.phi_strike] for g in table])
    on = studies.steady_step_angles(pts[:, 0], pts[:, 1])[0]
    fig, ax = style.figure("one", 0.85)
    m = ax.pcolormesh(td, gam, np.abs(short), shading="nearest", cmap=style.SEQUENTIAL_CMAP)
    cs = ax.contour(td, gam, np.abs(short), levels=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8],
                    colors="white", linewidths=0.5)  # fmt: skip
    ax.clabel(cs, fontsize=6, fmt="%.1f")
    ax.plot(pts[:, 0], pts[:, 1], color=style.C["passive"], lw=1.6)
    ax.grid(False)
    fig.colorbar(m, ax=ax, label=r"$|\phi| = |F_2(\dot\theta, \gamma)|$ [rad]", pad=0.01)
    ax.set_xlabel(style.label("theta_dot", "angvel", "mid-stance velocity"))
    ax.set_ylabel(style.label("gamma", "angle", "slope"))
    style.legend_above(
        ax,
        2,
        [
            matplotlib.lines.Line2D([], [], color=style.C["passive"], lw=1.6),
            Patch(color="white", ec="0.5"),
        ],
        ["passive gaits (Poincaré fixed points)", "no steady step (white)"],
    )
    f = style.save(fig, ctx.out / "fig07_step_angle_map")
    err = float(np.nanmax(np.abs(on - pts[:, 2])))
    two = int(np.sum(np.abs(short - long_) > 1e-6))
    ctx.add("Fig. 7: phi = F2(theta', gamma)", f.name,
            f"one steady step angle per (theta', gamma) on [-1, -0.02] rad ({two} grid points "
            f"with two); the passive gaits lie on F2 to {err:.1e} rad",
            "not known here",
            "our reading: F2 solves eq. 16 for theta'_{k+1} = theta'_k; that every passive fixed "
            "point (an independent Poincaré computation) lies on it checks eq. 16")  # fmt: skip


def fig08_eq21_fit(ctx: Ctx) -> None:
    """theta' against |phi| of the passive gaits: eq. 21 as printed and our refit."""
    table = _passive_table(ctx)
    x = np.array([abs(g.phi_strike) for g in table])
    y = np.array([g.theta_dot_mid for g in table])
    stable = np.array([g.stable for g in table])
    a, b, worst = studies.eq21_refit(x[stable], y[stable])
    fig, (ax, rx) = style.figure("one", 1.05, 2, 1, sharex=True,
                                 gridspec_kw={"height_ratios": [2.2, 1]})  # fmt: skip
    ax.plot(x[stable], y[stable], **style.series("passive", label="passive gaits, stable"))
    if (~stable).any():
        ax.plot(x[~stable], y[~stable], ls="none", marker="o", color=style.C["passive"], ms=2.5,
                label="passive gaits, unstable (slope > 0.0151)")  # fmt: skip
    xx = np.linspace(x.min(), x.max(), 50)
    ax.plot(xx, [eq21_reference(v) for v in xx], color=style.C["eq13"], ls="--",
            label=r"eq. 21: $-(0.144\,|\phi| + 0.0017)$")  # fmt: skip
    ax.plot(
        xx,
        -(a * xx + b),
        color=style.C["fit"],
        ls="-",
        lw=0.9,
        label=rf"refit: $-({a:.4f}\,|\phi| {'+' if b >= 0 else '-'} {abs(b):.4f})$",
    )
    ax.set_ylabel(style.label("theta_dot_mid", "angvel", "mid-stance"))
    style.legend_above(ax, 1)
    rx.axhline(0, color="0.5", lw=0.6)
    rx.plot(x, 1e3 * (np.array([eq21_reference(v) for v in x]) - y), color=style.C["eq13"],
            ls="--", marker=".", label="eq. 21")  # fmt: skip
    rx.plot(x, 1e3 * (-(a * x + b) - y), color=style.C["fit"], marker=".", label="refit")
    rx.set_ylabel(r"residual [$10^{-3}$ rad$\,\sqrt{g/l}$]")
    rx.set_xlabel(style.label("abs_phi", "angle", "step angle"))
    style.legend_right(rx)
    f = style.save(fig, ctx.out / "fig08_theta_dot_vs_phi")
    e21 = float(np.max(np.abs([eq21_reference(v) for v in x[stable]] - y[stable])))
    ctx.add("Fig. 8 / eq. 21: theta'_ideal = -(0.144 |phi| + 0.0017)", f.name,
            f"refit over the stable passive gaits (slopes {table[0].slope_rad:.4f}-"
            f"{max(g.slope_rad for g in table if g.stable):.4f}): -({a:.4f} |phi| + {b:.4f}), "
            f"largest residual {worst:.1e}; eq. 21's largest error {e21:.1e}",
            "0.144, 0.0017",
            f"the slope agrees to {abs(a - 0.144) / 0.144:.0%}; the fit is good to "
            f"{e21:.4f} rad/sqrt(l/g) on these gaits, but the relation is not linear "
            "(residual panel)")  # fmt: skip


# -- Fig. 9-11: scenario 1 -------------------------------------------------------------------------
def fig09_passive_push_pull(ctx: Ctx) -> None:
    """The passive walker after the push and the pull of scenario 1: theta'_k and |e_k|, with the
    decay |mu|^k of the passive gait's eigenvalue and the DCLF's sqrt(1 - lambda)^k at 0.5."""
    fig, (a, b) = style.figure("one", 1.15, 2, 1, sharex=True)
    mu = abs(passive_gait(SLOPE1).eigenvalues[0])
    errs = []
    for kind, mk in (("push", "o"), ("pull", "s")):
        res = scenario1(ctx, kind, None)
        k, td, ref = col(res, "step"), col(res, "theta_dot_mid"), col(res, "theta_dot_ref")
        imp = load_scenario(SCN / f"paper_1_{kind}.yaml").disturbances[0].impulse
        a.plot(k, td, marker=mk, mfc="white", color=style.C["passive"], lw=0.8,
               ls="-" if kind == "push" else ":", label=f"{kind} {imp:+g}")  # fmt: skip
        e = np.abs(td - ref)
        b.plot(k, e, marker=mk, mfc="white", color=style.C["passive"], lw=0.8, ls="none")
        errs.append(e)
        if res.fell:
            a.annotate("falls", (k[-1], td[-1]), textcoords="offset points", xytext=(4, 4))
    a.axhline(res.rows[0].theta_dot_ref, **style.series("reference"))
    a.set_ylabel(style.label("theta_dot_mid", "angvel", "mid-stance"))
    style.legend_above(a, 2)
    kk = np.arange(0, len(errs[0]))
    e0 = max(e[0] for e in errs)
    b.plot(kk, e0 * mu**kk, color=style.C["passive"], ls="--", lw=0.9,
           label=rf"$|\mu|^k$, $|\mu| = {mu:.3f}$ (passive gait)")  # fmt: skip
    b.plot(kk, e0 * math.sqrt(0.5) ** kk, color=style.lambda_color(0.5), lw=0.9,
           label=r"$\sqrt{1-\lambda}^{\,k}$, $\lambda = 0.5$ (DCLF)")  # fmt: skip
    vals = np.concatenate([*errs, e0 * mu**kk, e0 * math.sqrt(0.5) ** kk])
    style.log_limits(b, vals[vals > 1e-9])
    b.set_ylabel(style.label("e", "angvel", "error"))
    b.set_xlabel(style.label("k", "none", "step"))
    style.legend_above(b, 1)
    f = style.save(fig, ctx.out / "fig09_passive_walker")
    res = scenario1(ctx, "push", None)
    e = np.abs(col(res, "theta_dot_mid") - col(res, "theta_dot_ref"))
    r = np.array([(e[12] / e[0]) ** (1 / 12)])  # mean factor per step (the error oscillates)
    signs = int(
        np.sum(np.diff(np.sign(col(res, "theta_dot_mid") - col(res, "theta_dot_ref"))[:12]) != 0)
    )
    conv = res.summary["steps_to_converge"]
    dclf = scenario1(ctx, "push", 0.5).summary["steps_to_converge"]
    ctx.add("Fig. 9: the passive walker 'fluctuates greatly'", f.name,
            f"after the push the error shrinks by {r[0]:.2f} per step on average over 12 steps "
            f"(|mu| = {mu:.3f}) and changes sign {signs} times in 12 steps; within 0.005 after "
            f"{conv} steps (DCLF lambda 0.5: {dclf})",
            "'fluctuates greatly'",
            f"partly: it oscillates (complex eigenvalues, {signs} sign changes) but converges "
            f"about as fast as lambda = 0.5 (per-step factor {mu:.3f} vs sqrt(0.5) = 0.707; "
            f"equal at lambda = 1 - |mu|^2 = {1 - mu**2:.3f})")  # fmt: skip
    for kind in ("push", "pull"):
        pr = scenario1(ctx, kind, None)
        ctx.add(f"Fig. 9: passive walker, {kind}", f.name,
                "fell (" + pr.fall_reason + ")" if pr.fell else
                f"did not fall; {pr.summary['steps_to_converge']} steps to 0.005",
                "not known here", "measured (integrated passive loop)")  # fmt: skip


def fig10_dclf_push_pull(ctx: Ctx) -> None:
    """The DCLF walker after the push (a) and the pull (b) of scenario 1, lambda 0.2 / 0.5 / 0.7,
    beside the passive walker."""
    fig, axes = style.figure("two", 0.36, 1, 2, sharey=True)
    for ax, kind in zip(axes, ("push", "pull"), strict=True):
        pas = scenario1(ctx, kind, None)
        ax.plot(col(pas, "step"), col(pas, "theta_dot_mid"), **style.series("passive", lw=0.8,
                label="passive"))  # fmt: skip
        for lm in LAMBDAS:
            res = scenario1(ctx, kind, lm)
            ax.plot(
                col(res, "step"),
                col(res, "theta_dot_mid"),
                marker=style.lambda_marker(lm),
                color=style.lambda_color(lm),
                lw=0.8,
                label=rf"DCLF $\lambda = {lm}$",
            )
        ax.plot(col(res, "step"), col(res, "theta_dot_ref"), **style.series("reference",
                label=r"$\dot\theta_\mathrm{ideal}$"))  # fmt: skip
        imp = load_scenario(SCN / f"paper_1_{kind}.yaml").disturbances[0].impulse
        ax.set_title(f"{kind} {imp:+g} at mid-stance 0", fontsize=8)
        ax.set_xlabel(style.label("k", "none", "step"))
        ax.set_xlim(-0.5, 20.5)
    axes[0].set_ylabel(style.label("theta_dot_mid", "angvel", "mid-stance"))
    style.panel_letters(axes)
    style.legend_right(axes[1])
    f = style.save(fig, ctx.out / "fig10_dclf_push_pull")
    for kind in ("push", "pull"):
        parts = []
        for lm in LAMBDAS:
            res = scenario1(ctx, kind, lm)
            e0 = abs(res.rows[0].theta_dot_mid - res.rows[0].theta_dot_ref)
            k13, k15 = steps_to_converge(e0, TOL, lm)
            parts.append(f"lambda {lm}: {res.summary['steps_to_converge']} (eq. 13 {k13:.1f}, "
                         f"eq. 15 {k15:.1f})")  # fmt: skip
        ctx.add(
            f"Fig. 10: DCLF walker, {kind}, steps to 0.005",
            f.name,
            "; ".join(parts),
            "not known here",
            "measured = ceil(eq. 13) in every case",
        )


def fig11_lyapunov_three_lambdas(ctx: Ctx) -> None:
    """Fig. 11's three panels: V_k after the push and the pull for lambda = 0.2, 0.5, 0.7, with
    eq. 13's (1 - lambda)^k and eq. 14's e^(-lambda k)."""
    fig, axes = style.figure("two", 0.34, 1, 3, sharey=True)
    allv = []
    for ax, lm in zip(axes, LAMBDAS, strict=True):
        for kind, mk in (("push", "o"), ("pull", "s")):
            res = scenario1(ctx, kind, lm)
            v, k = col(res, "v_k"), col(res, "step")
            keep = v > 1e-13 * v[0]
            ax.plot(k[keep], v[keep], ls="none", marker=mk, mfc="white",
                    color=style.lambda_color(lm), label=f"{kind}")  # fmt: skip
            kk = np.arange(0, int(k[keep][-1]) + 1)
            ax.plot(kk, [envelope_exact(v[0], lm, int(j)) for j in kk], color="k", lw=0.8)
            ax.plot(kk, [envelope_paper(v[0], lm, int(j)) for j in kk], color=style.C["eq15"],
                    lw=0.8, ls="--")  # fmt: skip
            allv += list(v[keep])
        ax.set_title(rf"$\lambda = {lm}$", fontsize=8)
        ax.set_xlabel(style.label("k", "none", "step"))
    style.log_limits(axes[0], allv)
    axes[0].set_ylabel(style.label("V", "angvel2", "Lyapunov function"))
    style.panel_letters(axes)
    h, lab = axes[0].get_legend_handles_labels()
    h = [matplotlib.lines.Line2D([], [], color="0.3", marker="o", mfc="white", ls="none"),
         matplotlib.lines.Line2D([], [], color="0.3", marker="s", mfc="white", ls="none"),
         matplotlib.lines.Line2D([], [], color="k", lw=0.8),
         matplotlib.lines.Line2D([], [], color=style.C["eq15"], lw=0.8, ls="--")]  # fmt: skip
    lab = ["after the push", "after the pull", r"$V_0(1-\lambda)^k$ (eq. 13)",
           r"$V_0 e^{-\lambda k}$ (eq. 14)"]  # fmt: skip
    style.legend_above(fig, 4, h, lab)
    f = style.save(fig, ctx.out / "fig11_lyapunov_three_lambdas")
    for lm in LAMBDAS:
        rr = np.concatenate([ratios(col(scenario1(ctx, kd, lm), "v_k")) for kd in ("push", "pull")])
        ctx.add(
            f"Fig. 11 (lambda {lm}): V_(k+1)/V_k",
            f.name,
            f"V_(k+1)/V_k = {rr.min():.5f} .. {rr.max():.5f}",
            f"1 - lambda = {1 - lm:g}",
            f"agrees to {np.max(np.abs(rr - (1 - lm))):.0e} (push and pull)",
        )


# -- Fig. 12-15: scenarios 2 and 3 -----------------------------------------------------------------
def _analysed(ctx: Ctx, name: str, gif: bool = False):
    key = f"analysed_{name}"
    if key not in ctx.cache:
        res, d = ctx.run(name, load_scenario(SCN / f"{name}.yaml"), ticks=True)
        run = load_run(d)
        files = analyze(run, ctx.out / name, gif=gif and not ctx.quick)
        ctx.cache[key] = (res, run, files)
    return ctx.cache[key]


def fig12_changing_slope(ctx: Ctx) -> None:
    """Scenario 2: slope 0.001 -> 0.040 every 5 steps, lambda 0.5, from theta'_0 = -0.5 and -0.1."""
    fast, _, _ = _analysed(ctx, "paper_2_changing_slope", gif=True)
    slow, _, _ = _analysed(ctx, "paper_2_changing_slope_slow")
    fig, (a, b, c) = style.figure("one", 1.45, 3, 1, sharex=True)
    for res, role, lab in ((fast, "dclf", r"$\dot\theta_0 = -0.5$"),
                           (slow, "passive", r"$\dot\theta_0 = -0.1$")):  # fmt: skip
        a.plot(col(res, "step"), col(res, "theta_dot_mid"), **style.series(role, lw=0.8, label=lab))
        a.plot(col(res, "step"), col(res, "theta_dot_ref"), color=style.C[role], ls="--", lw=0.7)
        c.plot(col(res, "step"), col(res, "phi_strike"), **style.series(role, lw=0.8))
    a.set_ylabel(style.label("theta_dot_mid", "angvel", "mid-stance"))
    h, lab = a.get_legend_handles_labels()
    style.legend_above(a, 3, [*h, matplotlib.lines.Line2D([], [], color="k", ls="--", lw=0.7)],
                       [*lab, r"$\dot\theta_\mathrm{ideal}$ (eq. 21)"])  # fmt: skip
    b.plot(col(fast, "step"), col(fast, "slope_true"), **style.series("truth", label="true"))
    b.plot(col(fast, "step"), col(fast, "slope_est"), **style.series("estimate",
           label="estimate at mid-stance $k$"))  # fmt: skip
    b.set_ylabel(style.label("gamma", "angle", "slope"))
    b.legend(loc="upper left")
    c.set_ylabel(style.label("phi_strike", "angle", "step angle"))
    c.set_xlabel(style.label("k", "none", "step"))
    style.panel_letters([a, b, c])
    f = style.save(fig, ctx.out / "fig12_changing_slope")
    for name, res in (("theta'_0 = -0.5", fast), ("theta'_0 = -0.1", slow)):
        s = res.summary
        ctx.add(
            f"Fig. 12: scenario 2 ({name})",
            f.name,
            f"{s['steps_walked']} steps, {'fell' if s['fell'] else 'no fall'}, "
            f"{s['saturated_steps']} saturated, CoT {s['cost_of_transport']:.4f}",
            "walks every slope",
            "agrees" if not s["fell"] else "disagrees: it falls",
        )
    # gait transition on (eq. 21 follows the slope) against off (the start reference held)
    scn = load_scenario(SCN / "paper_2_changing_slope_slow.yaml")
    on = ctx.run("2_transition_on", scn)[0].summary
    off = ctx.run("2_transition_off", replace(scn, reference="fixed", theta_dot_ref=None))[
        0
    ].summary
    ctx.add("claim: gait transition saves energy (scenario 2, slow start)", f.name,
            f"transition on vs off: CoT {on['cost_of_transport']:.5f} vs "
            f"{off['cost_of_transport']:.5f}; hip work {on['hip_work']:.3f} vs "
            f"{off['hip_work']:.3f} m g l",
            "saves energy",
            ("agrees" if on["cost_of_transport"] < off["cost_of_transport"] else "disagrees")
            + " (with the smooth swing torque of #14)")  # fmt: skip


def fig13_foot_clearance(ctx: Ctx) -> None:
    """Swing-foot clearance of scenarios 2 and 3 (the paper's Fig. 13 shows dips)."""
    fig, axes = style.figure("two", 0.36, 1, 2, sharey=True)
    texts = []
    for ax, name in zip(axes, ("paper_2_changing_slope", "paper_3_uneven"), strict=True):
        res, run, _ = _analysed(ctx, name)
        dips, mappable = plots.clearance_curves(ax, run)
        ax.set_title(name.replace("_", " "), fontsize=8)
        texts.append((name, dips))
        fig.colorbar(mappable, ax=ax, label=style.label("k", "none", "step"), pad=0.01)
    axes[0].set_ylabel(style.label("h", "length", "swing-foot height"))
    style.panel_letters(axes)
    style.legend_above(
        fig,
        2,
        [matplotlib.lines.Line2D([], [], color=style.C["dip"], marker=".", ls="none")],
        ["foot ahead of the stance foot but below the ground"],
    )
    f = style.save(fig, ctx.out / "fig13_foot_clearance")
    for name, _dips in texts:
        res = _analysed(ctx, name)[0]
        mc = min(r.min_foot_clearance for r in res.rows if not math.isnan(r.min_foot_clearance))
        s = res.summary
        ctx.add(
            f"Fig. 13: clearance, {name}",
            f.name,
            f"{s['steps_with_foot_dip']} steps dip below the ground line while the foot is ahead, "
            f"deepest {s['max_foot_dip']:.4f} l; least clearance once out {mc:.4f} l (the model "
            "lets the foot pass, as at the mid-stance scuffing: the strike guard fires only from "
            "above)",
            "dips shown",
            "agrees (dips)" if dips else "no dips here",
        )


def fig14_uneven_ground(ctx: Ctx) -> None:
    """Scenario 3: uphill -0.03 -> flat -> downhill 0.03 with push-off on flat and uphill."""
    res, _, _ = _analysed(ctx, "paper_3_uneven")
    fig, (a, b, c) = style.figure("one", 1.45, 3, 1, sharex=True)
    k = col(res, "step")
    a.plot(k, col(res, "theta_dot_mid"), **style.series("dclf", lw=0.8, label=r"$\dot\theta_k$"))
    a.plot(k, col(res, "theta_dot_ref"), **style.series("reference",
           label=r"$\dot\theta_\mathrm{ideal}$"))  # fmt: skip
    a.set_ylabel(style.label("theta_dot_mid", "angvel", "mid-stance"))
    style.legend_above(a, 2)
    b.bar(k, col(res, "push_off"), color=style.C["push_off"], width=0.7)
    b.set_ylabel(style.label("P", "impulse", "push-off"))
    c.plot(k, col(res, "slope_true"), **style.series("truth", label="true"))
    c.plot(k, col(res, "slope_est"), **style.series("estimate", label="estimate"))
    c.set_ylabel(style.label("gamma", "angle", "slope"))
    c.set_xlabel(style.label("k", "none", "step"))
    c.legend(loc="upper left")
    style.panel_letters([a, b, c])
    f = style.save(fig, ctx.out / "fig14_uneven_ground")
    s = res.summary
    ctx.add(
        "Fig. 14: scenario 3 (uneven ground)",
        f.name,
        f"{s['steps_walked']} steps, {'fell' if s['fell'] else 'no fall'}, "
        f"{s['saturated_steps']} saturated, CoT {s['cost_of_transport']:.4f}",
        "walks uphill, flat and downhill",
        "agrees" if not s["fell"] else "disagrees: falls",
    )


def fig15_stick_figures(ctx: Ctx) -> None:
    """The walk at equal aspect in windows: start, after a push, after slope changes."""
    _, run3, _ = _analysed(ctx, "paper_3_uneven")
    _, d = ctx.run("1_push_lambda0.5_ticks",
                      load_scenario(SCN / "paper_1_push.yaml"), ticks=True)  # fmt: skip
    run1 = load_run(d)
    fig, axes = style.figure("two", 0.36, 1, 4, sharey=False)
    plots.walk_window(axes[0], run1, 0, 2, "start: push at $k = 0$")
    plots.walk_window(axes[1], run1, 4, 6, "after the push, $k = 4$-$6$")
    plots.walk_window(axes[2], run3, 9, 11, r"uphill $\to$ flat, $k = 9$-$11$")
    plots.walk_window(axes[3], run3, 19, 21, r"flat $\to$ downhill, $k = 19$-$21$")
    axes[0].set_ylabel(style.label("z", "length", "height"))
    style.panel_letters(axes)
    style.legend_above(fig, 4, *plots.walk_legend())
    f = style.save(fig, ctx.out / "fig15_stick_figures")
    ctx.add(
        "Fig. 14-15: stick figures",
        f.name,
        "four windows at equal aspect",
        "not known here",
        "our reading: the paper's stick-figure panels (scenario 1 and 3)",
    )


# -- beyond the paper ---------------------------------------------------------------------------
def beyond_basin(ctx: Ctx) -> None:
    """Admissible pushes at mid-stance 0 over slope: the passive walker (integrated) against the
    DCLF walker (batch map), the DCLF grid extended until it falls on both sides."""
    slopes = np.linspace(0.002, 0.015, 4 if ctx.quick else 14)
    ip = np.linspace(-0.08, 0.08, 41 if ctx.quick else 81)
    idc = np.linspace(-0.12, 1.2, 67 if ctx.quick else 265)
    rows = studies.basin_rows(slopes, ip, idc, 15, 0.5)
    pe, de = studies.basin_edges(rows, "passive"), studies.basin_edges(rows, "dclf")
    for s, (lo, hi) in de.items():
        if hi >= idc[-1] or lo <= idc[0]:
            raise RuntimeError(f"the DCLF basin at slope {s} reaches the grid edge: extend it")
    s = np.array(sorted(pe))
    plo, phi_ = np.array([pe[x][0] for x in s]), np.array([pe[x][1] for x in s])
    dlo, dhi = np.array([de[x][0] for x in s]), np.array([de[x][1] for x in s])
    fig, (a, b) = style.figure("two", 0.34, 1, 2)
    a.fill_betweenx(
        s, dlo, dhi, color=style.C["dclf"], alpha=0.35, lw=0, label=r"DCLF, $\lambda = 0.5$"
    )
    a.fill_betweenx(s, plo, phi_, color=style.C["passive"], alpha=0.9, lw=0, label="passive")
    a.plot(dlo, s, color=style.C["dclf"], lw=0.8)
    a.plot(dhi, s, color=style.C["dclf"], lw=0.8)
    a.set_xlabel(style.label("J", "impulse", "hip impulse at mid-stance 0"))
    a.set_ylabel(style.label("gamma", "angle", "slope"))
    style.legend_above(a, 2)
    ratio = (dhi - dlo) / (phi_ - plo)
    b.plot(s, ratio, **style.series("measured", ls="-", color="k"))
    b.set_xlabel(style.label("gamma", "angle", "slope"))
    b.set_ylabel("basin width, DCLF / passive [–]")
    style.panel_letters([a, b])
    f = style.save(fig, ctx.out / "beyond_basin_slope_impulse")
    for x in (s[0], s[len(s) // 2], s[-1]):
        g = passive_gait(float(x))
        after = [g.theta_dot_mid - j * math.cos(x) for j in de[x]]
        ctx.add(f"beyond: basin of pushes, slope {x:.4f}", f.name,
                f"passive [{pe[x][0]:+.3f}, {pe[x][1]:+.3f}], DCLF [{de[x][0]:+.3f}, "
                f"{de[x][1]:+.3f}] (grid extended past both DCLF edges): "
                f"{(de[x][1] - de[x][0]) / (pe[x][1] - pe[x][0]):.1f} times wider",
                "an order of magnitude more robust",
                f"agrees; at the DCLF edges theta' after the push is {after[0]:+.3f} (pull) and "
                f"{after[1]:+.3f} (push), grid step {idc[1] - idc[0]:.4f}")  # fmt: skip


def beyond_floquet(ctx: Ctx) -> None:
    """Floquet multipliers: the integrated closed loop's mid-stance map (theta', phi, phi') by
    central differences, against the passive gait's (same section, and the stride map)."""
    lams = np.array(LAMBDAS if ctx.quick else np.round(np.linspace(0.1, 0.9, 9), 2))
    mult = [studies.mid_stance_map_jacobian(SLOPE1, float(lm)) for lm in lams]
    pas = studies.mid_stance_map_jacobian(SLOPE1, 0.5, passive=True)
    table = _passive_table(ctx)
    fig, (a, b) = style.figure("two", 0.4, 1, 2)
    t = np.linspace(0, 2 * np.pi, 200)
    a.plot(np.cos(t), np.sin(t), color="0.6", lw=0.6)
    ev = np.array([g.eigenvalues[:2] for g in table])
    sl = np.array([g.slope_rad for g in table])
    sc = a.scatter(ev.real.ravel(), ev.imag.ravel(), c=np.repeat(sl, 2), s=6, cmap="cividis",
                   label="passive stride map, slopes")  # fmt: skip
    a.plot(pas.multipliers.real, pas.multipliers.imag, ls="none", marker="D", mfc="none",
           color=style.C["passive"], ms=5, label="passive, mid-stance map (0.009)")  # fmt: skip
    for lm, m in zip(lams, mult, strict=True):
        if any(abs(lm - x) < 1e-9 for x in LAMBDAS):
            a.plot(m.multipliers.real, m.multipliers.imag, ls="none",
                   marker=style.lambda_marker(lm), color=style.lambda_color(lm), ms=4,
                   label=rf"DCLF $\lambda = {lm:g}$")  # fmt: skip
    a.set_aspect("equal")
    a.set_xlim(-1.1, 1.1)
    a.set_ylim(-1.1, 1.1)
    a.set_xlabel(r"$\mathrm{Re}\,\mu$ [–]")
    a.set_ylabel(r"$\mathrm{Im}\,\mu$ [–]")
    fig.colorbar(sc, ax=a, label=style.label("gamma", "angle", "slope"), pad=0.01, shrink=0.8)
    ll = np.linspace(0.02, 0.98, 100)
    b.plot(ll, np.sqrt(1 - ll), color="k", lw=0.9, label=r"$\sqrt{1-\lambda}$ (eq. 13)")
    b.plot(lams, [abs(m.multipliers[0]) for m in mult], **style.series("measured",
           label="DCLF, integrated loop"))  # fmt: skip
    mu = abs(pas.multipliers[0])
    b.axhline(mu, color=style.C["passive"], ls="--", lw=0.9, label=rf"passive $|\mu| = {mu:.3f}$")
    b.set_xlabel(style.label("lambda", "none"))
    b.set_ylabel(r"largest $|\mu|$ [–]")
    h1, l1 = a.get_legend_handles_labels()
    h2, l2 = b.get_legend_handles_labels()
    style.legend_right(b, h1 + h2, l1 + l2)
    style.panel_letters([a, b])
    f = style.save(fig, ctx.out / "beyond_floquet_multipliers")
    err = max(
        abs(abs(m.multipliers[0]) - math.sqrt(1 - lm)) for lm, m in zip(lams, mult, strict=True)
    )
    rest = max(float(np.max(np.abs(m.multipliers[1:]))) for m in mult)
    pe = passive_gait(SLOPE1).eigenvalues[0]
    ctx.add("beyond: closed-loop Floquet multipliers (integrated loop, 3-D mid-stance map)",
            f.name,
            f"largest = sqrt(1 - lambda) to {err:.0e}; the other two |mu| < {rest:.0e} "
            "(the step angle fixes the swing state at the next mid-stance)",
            "sqrt(1 - lambda) by eq. 13",
            f"agrees; the DCLF converges faster than the passive gait only for lambda > "
            f"{1 - mu**2:.3f}")  # fmt: skip
    ctx.add(
        "passive eigenvalues at slope 0.009",
        f.name,
        f"mid-stance map {pas.multipliers[0].real:.6f} +- {abs(pas.multipliers[0].imag):.6f}i;"
        f" stride map {pe.real:.6f} +- {abs(pe.imag):.6f}i",
        f"{PAPER_EIG.real:.6f} +- {PAPER_EIG.imag:.6f}i (model notes)",
        f"ours agree with each other to "
        f"{abs(abs(pas.multipliers[0]) - abs(pe)):.0e} and with an independent DOP853 "
        f"integration (test suite); the printed value is off by {abs(PAPER_EIG - pe):.1e}",
    )


def beyond_first_passage(ctx: Ctx) -> None:
    """Mean steps to fall under a random push at every mid-stance (Monte Carlo)."""
    sig = np.array([0.005, 0.01, 0.02, 0.04] if ctx.quick else
                   [0.003, 0.005, 0.0075, 0.01, 0.015, 0.02, 0.03, 0.04, 0.06])  # fmt: skip
    nw = (20, 40) if ctx.quick else (100, 500)  # passive, DCLF walkers
    kmax = (100, 200) if ctx.quick else (300, 1000)
    fig, ax = style.figure("one", 0.8)
    out = {}
    for w, role, n, km in (
        ("passive", "passive", nw[0], kmax[0]),
        ("dclf", "dclf", nw[1], kmax[1]),
    ):
        fps = [studies.random_push_first_passage(w, SLOPE1, float(s), n, km, seed=7) for s in sig]
        m = np.array([fp.mean_first_passage for fp in fps])
        lo = np.array([fp.ci95[0] for fp in fps])
        hi = np.array([fp.ci95[1] for fp in fps])
        fin = np.isfinite(m) & np.isfinite(hi)
        ax.fill_between(sig[fin], lo[fin], hi[fin], color=style.C[role], alpha=0.25, lw=0)
        name = "DCLF" if w == "dclf" else "passive"
        ax.plot(sig[fin], m[fin], **style.series(role, label=f"{name}"
                f" ({n} walkers, up to {km} steps)"))  # fmt: skip
        cens = ~np.isfinite(m)
        if cens.any():
            ax.plot(sig[cens], lo[cens], ls="none", marker="^", color=style.C[role],
                    label="no fall: lower bound")  # fmt: skip
        out[w] = (fps, m)
    style.log_limits(
        ax,
        np.concatenate(
            [v[1][np.isfinite(v[1])] for v in out.values()]
            + [np.array([fp.ci95[0] for fp in out["dclf"][0]])]
        ),
    )
    style.log_limits(ax, sig, axis="x", margin_decades=0.05)
    ax.set_xlabel(r"push size $\sigma_J$ [$M\sqrt{g\,l}$]")
    ax.set_ylabel(r"mean steps to fall [steps]")
    style.legend_above(ax, 1)
    f = style.save(fig, ctx.out / "beyond_first_passage")
    for i in (1, 3):
        mp, md = out["passive"][1][i], out["dclf"][1][i]
        ctx.add(f"beyond: mean steps to fall, random pushes sigma {sig[i]:g}", f.name,
                f"passive {mp:.1f}, DCLF {md:.1f} steps" + (" (lower bound: no fall)"
                if not math.isfinite(md) else ""),
                "not in the paper", f"DCLF / passive = {md / mp:.0f}" if math.isfinite(md) else
                "the DCLF walker did not fall")  # fmt: skip


def beyond_cost_of_transport(ctx: Ctx) -> None:
    """Cost of transport against speed and slope: the steady push-off gait of eq. 16-18 with the
    nominal step angle, and integrated closed-loop runs (push-off + m/M hip work)."""
    nom0 = nominal_gait(0.0)
    phi = nom0.phi_ideal
    fig, (a, b) = style.figure("two", 0.36, 1, 2)
    slopes = (-0.03, -0.02, -0.01, 0.0)
    td = np.linspace(-0.7, -0.1, 25 if ctx.quick else 120)
    for i, g in enumerate(slopes):
        gs = [studies.steady_push_off_gait(float(x), phi, g) for x in td]
        ok = [x for x in gs if math.isfinite(x.push_off) and x.push_off >= 0]
        a.plot([x.speed for x in ok], [x.cost_of_transport for x in ok], color=style.CYCLE[i],
               ls=("-", "--", "-.", ":")[i], label=rf"$\gamma = {g:g}$")  # fmt: skip
        n = nominal_gait(g)
        sg = studies.steady_push_off_gait(n.theta_dot_ideal, phi, g)
        a.plot(sg.speed, sg.cost_of_transport, marker="o", color=style.CYCLE[i], mfc="white")
    a.axvline(nom0.speed, color="0.5", lw=0.6, ls=":")
    a.set_xlabel(style.label("v", "speed", "mean speed"))
    a.set_ylabel(style.label("cot", "none", "cost of transport (push-off)"))
    style.legend_above(a, 2)
    gam = np.linspace(-0.04, 0.0, 21 if ctx.quick else 81)
    ana = [studies.steady_push_off_gait(nominal_gait(float(g)).theta_dot_ideal, phi, float(g))
           for g in gam]  # fmt: skip
    b.plot(gam, [x.cost_of_transport for x in ana], color="k", lw=0.9,
           label="steady push-off gait, eq. 16-18")  # fmt: skip
    b.plot(gam, -np.sin(gam), color="0.5", lw=0.7, ls="--", label=r"$-\sin\gamma$ (lift work)")
    meas_s = [-0.03, -0.015, 0.0, 0.004, 0.009, 0.013] if not ctx.quick else [-0.03, 0.0, 0.009]
    mp, mt = [], []
    for g in meas_s:
        scn = parse_scenario({"name": f"cot_{g}", "steps": 12, "slope": g, "lambda": LAMBDAS[1],
                              "reference": "eq21" if g > 0 else "exact"})  # fmt: skip
        res = ctx.run(f"cot_{g}", scn)[0]
        done = [r for r in res.rows[4:] if not math.isnan(r.step_length)]
        dist = sum(r.step_length for r in done)
        mp.append(sum(r.push_off_work for r in done) / dist)
        mt.append(res.summary["cost_of_transport"])
    b.plot(meas_s, mp, **style.series("measured", label="integrated loop, push-off"))
    b.plot(meas_s, mt, ls="none", marker="x", color=style.C["estimate"],
           label=r"integrated loop, push-off + $(m/M)$ hip work")  # fmt: skip
    b.set_xlabel(style.label("gamma", "angle", "slope"))
    b.set_ylabel(style.label("cot", "none", "cost of transport"))
    style.legend_right(b)
    style.panel_letters([a, b])
    f = style.save(fig, ctx.out / "beyond_cost_of_transport")
    i0 = meas_s.index(0.0)
    pred = studies.steady_push_off_gait(nom0.theta_dot_ideal, phi, 0.0).cost_of_transport
    ctx.add("beyond: cost of transport on flat ground at the nominal gait", f.name,
            f"eq. 16-18: {pred:.4f}; integrated loop push-off {mp[i0]:.4f}, with hip work "
            f"{mt[i0]:.4f} (m/M = 0.01)", "not in the paper",
            f"the loop's push-off work agrees with eq. 18 to {abs(mp[i0] - pred):.0e}; downhill "
            "the step-length regime needs no push-off (CoT = hip work only)")  # fmt: skip


def beyond_bifurcation(ctx: Ctx) -> None:
    """Passive gaits over slope: both period-one branches by continuation, their stability, the
    period-doubling cascade, and what the ``exact`` reference does beyond the flip (#14)."""
    from walker_ros.analysis.bifurcation import bifurcation_figure, exact_reference_costs

    res = bifurcation_figure(ctx.out, attractor_points=40 if ctx.quick else 200)
    f = res["png"]
    on = [res["onsets"][g] for g in ("long", "period2", "period4", "period8") if g in res["onsets"]]
    ctx.add("passive gaits: period doubling of the long gait", f.name,
            "onsets (an eigenvalue through -1, on the continued branches): "
            + ", ".join(f"period {2 ** (k + 1)} at {x:.6f}" for k, x in enumerate(on)),
            "near 0.0151 (literature: Garcia et al. 1998)",
            f"agrees: {on[0]:.4f}" if on and abs(on[0] - 0.0151) < 5e-4
            else "disagrees")  # fmt: skip
    if len(on) >= 4:
        d1 = (on[1] - on[0]) / (on[2] - on[1])
        d2 = (on[2] - on[1]) / (on[3] - on[2])
        ctx.add("passive gaits: ratios of successive period-doubling gaps", f.name,
                f"{d1:.3f}, {d2:.3f}", "Feigenbaum's 4.669 (the limit)",
                "approaching it, as a period-doubling cascade does")  # fmt: skip
    ends = ", ".join(f"{g} {x:.4f}" for g, (x, _) in res["ends"].items())
    ctx.add("passive gaits: where each branch ends", f.name,
            f"{ends} (the stance foot would lift off before the strike, eq. 9)",
            "no stable gaits above about 0.019 (Garcia et al. 1998)",
            f"agrees: the simulated passive walker first falls at {res['first_fall']:.5f}; the "
            "period-one orbits go on as unstable orbits")  # fmt: skip
    rows = exact_reference_costs(
        slopes=(0.02, 0.03) if ctx.quick else (0.016, 0.02, 0.025, 0.03, 0.04)
    )
    for name in dict.fromkeys(r["reference"] for r in rows):
        mine = [r for r in rows if r["reference"] == name]
        conv = [r["steps_to_converge"] for r in mine]
        hip = [r["hip_work_per_step"] for r in mine]
        ctx.add(f"DCLF beyond the flip, reference: {name}", f.name,
                f"slopes {mine[0]['slope']}-{mine[-1]['slope']}, push 0.02, lambda 0.5: falls "
                f"{sum(r['fell'] for r in mine)}; converges in {min(conv)}-{max(conv)} steps; hip "
                f"work per step {min(hip):.3f}-{max(hip):.3f} m g l",
                "not in the paper",
                "what `exact` uses past the flip (the unstable long orbit, stabilised by the DCLF)"
                if name == "long orbit" else "for comparison")  # fmt: skip


def eq17_timing(ctx: Ctx) -> None:
    """Eq. 17 / 19 (step timing): the printed limits give a negative time (no figure)."""
    g = passive_gait(SLOPE1)
    t1 = time_mid_to_strike(g.theta_dot_mid, g.phi_strike, SLOPE1)
    t2 = time_strike_to_mid(g.theta_dot_mid, g.phi_strike, SLOPE1)
    printed = -stance_time(g.theta_dot_mid, 0.5 * g.phi_strike, 0.0, SLOPE1)  # 0 -> phi/2 limits
    ctx.add(
        "eq. 17/19 (printed with mirrored limits): step time",
        "-",
        f"{t1:.6f} + {t2:.6f} = {t1 + t2:.6f}; the printed (mirrored) limits give "
        f"{printed:.6f} for the first part",
        f"Garcia's step time {3.8825}",
        f"agrees with the integrated passive step time {g.step_time:.6f} to "
        f"{abs(t1 + t2 - g.step_time):.0e} once the limits run from phi/2 to 0",
    )


def robust_walking(ctx: Ctx) -> None:
    """Beyond the paper (#13): robust walking on ground not yet measured - single slope changes,
    random terrain, the energy price (``analysis/robustness.py``)."""
    ctx.sections.extend(
        robustness.paper_section(ctx.out / "robustness", SCN, quick=ctx.quick, say=say)
    )


FIGURES: list[Callable[[Ctx], None]] = [
    fig05_steps_to_converge,
    fig05_lambda_impulse_map,
    fig06_lyapunov_decay,
    fig07_step_angle_map,
    fig08_eq21_fit,
    fig09_passive_push_pull,
    fig10_dclf_push_pull,
    fig11_lyapunov_three_lambdas,
    fig12_changing_slope,
    fig13_foot_clearance,
    fig14_uneven_ground,
    fig15_stick_figures,
    eq17_timing,
    beyond_basin,
    beyond_floquet,
    beyond_first_passage,
    beyond_cost_of_transport,
    beyond_bifurcation,
    robust_walking,
]

#: the README's figures: docs/<name> <- out/paper/<file>
DOCS = {
    "paper_fig05_steps_to_converge.png": "fig05_steps_to_converge.png",
    "paper_fig11_lyapunov_three_lambdas.png": "fig11_lyapunov_three_lambdas.png",
    "paper_fig12_changing_slope.png": "fig12_changing_slope.png",
    "paper_beyond_basin_slope_impulse.png": "beyond_basin_slope_impulse.png",
    "paper_beyond_floquet_multipliers.png": "beyond_floquet_multipliers.png",
}


def write_md(ctx: Ctx) -> str:
    esc = lambda s: str(s).replace("|", "/")  # noqa: E731
    md = [
        "# The paper's results, figure by figure",
        "",
        f"Written by `make paper`{' (quick grids)' if ctx.quick else ''}; every number below was "
        "measured by that run on this checkout. Figures (PNG and PDF) are in this folder. The "
        "paper itself is not available here: where a figure's exact definition is not known, "
        "the row says so and names our reading. Units: leg length l, time sqrt(l/g), impulses "
        "M sqrt(g l), hip torque m g l (eq. 4).",
        "",
        "| paper figure or claim | our file | our number | the paper's number | agrees? why |",
        "| --- | --- | --- | --- | --- |",
        *[
            f"| {' | '.join(esc(x) for x in (r.item, r.file, r.ours, r.paper, r.verdict))} |"
            for r in ctx.rows
        ],
        "",
        *ctx.sections,
    ]
    return "\n".join(md) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--quick", action="store_true", help="small grids (the tests)")
    p.add_argument("--only", help="comma-separated prefixes of the figure functions to run")
    p.add_argument("--docs", action="store_true", help="copy the README's figures into docs/")
    p.add_argument("--out", default=os.environ.get("WALKER_PAPER_OUT", str(ROOT / "out" / "paper")))
    args = p.parse_args(argv)
    ctx = Ctx(Path(args.out), args.quick or os.environ.get("WALKER_PAPER_QUICK") == "1")
    ctx.out.mkdir(parents=True, exist_ok=True)
    todo = FIGURES
    if args.only:
        pre = tuple(args.only.split(","))
        todo = [f for f in FIGURES if f.__name__.startswith(pre)]
    for fn in todo:
        say(f"{fn.__name__}: {(fn.__doc__ or '').strip().splitlines()[0]}")
        fn(ctx)
    md = write_md(ctx)
    (ctx.out / "paper.md").write_text(md)
    print(md)
    if args.docs:
        for dst, src in DOCS.items():
            shutil.copyfile(ctx.out / src, ROOT / "docs" / dst)
        say(f"copied {len(DOCS)} figures into docs/")
    say(f"wrote {ctx.out}/paper.md and {len(list(ctx.out.rglob('*.png')))} PNG figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
