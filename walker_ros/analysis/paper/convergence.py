"""Fig. 5 and 6: steps to converge (eq. 13 against eq. 15 as printed) and the Lyapunov decay."""

from __future__ import annotations

import math

import matplotlib
import matplotlib.colors
import matplotlib.lines
import numpy as np

from walker_ros.analysis import style
from walker_ros.analysis.paper.context import (
    LAMBDAS,
    PAPER_THETA_DOT_IDEAL,
    SLOPE1,
    TOL,
    Ctx,
    col,
    ratios,
    scenario1,
)
from walker_ros.analysis.sweep import ConvergeChunk, converge_chunk, run_chunks
from walker_ros.analysis.sweep_plots import plot_converge
from walker_ros.core.control.dclf import steps_to_converge
from walker_ros.core.gait.poincare import passive_gait
from walker_ros.core.sim import batch


def fig05_steps_to_converge(ctx: Ctx) -> None:
    """k(lambda, theta'_0) to |e| = 0.005: eq. 15 as printed beside the exact count of eq. 13, and
    the closed-loop count (batch DCLF walkers started at theta'_0, reference the passive gait)."""
    g = passive_gait(SLOPE1)
    ref = g.theta_dot_mid
    lam = np.linspace(0.05, 0.95, 19 if ctx.quick else 91)
    # k grows with ln|e_0|: a grid even in theta'_0 leaves the last column (|e_0| from 0.005 to
    # 0.009) to carry k from 0 to ~20 at small lambda, and the contours break up there (the
    # jagged right edge); a grid geometric in |e_0| resolves the edge like the rest
    e0_grid = TOL * np.geomspace(1.01, (ref + 0.5) / TOL, 24 if ctx.quick else 120)
    td0 = np.sort(ref - e0_grid)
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
        axis.set_xlim(-0.5, td0[-1])
        axis.grid(False)
    fig.colorbar(m, ax=[a, b], label=r"steps $k$ to $|e_k| = 0.005$ [steps]", pad=0.01)
    # (c) cuts at the paper's lambdas with the closed-loop count
    td_meas = np.linspace(-0.5, -0.08, 8 if ctx.quick else 22)
    for lm in LAMBDAS:
        e = np.abs(td0 - ref)
        c.plot(td0, 2 * np.log(e / TOL) / -np.log(1 - lm), color=style.lambda_color(lm), ls="-")
        c.plot(td0, 2 * np.log(e / TOL) / lm, color=style.lambda_color(lm), ls="--")
        n = td_meas.size
        res = batch.walk_downhill(td_meas, np.full(n, ref), np.full(n, g.phi_strike),
                                  np.full(n, SLOPE1), np.full(n, lm), 120)  # fmt: skip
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
    e_start = abs(-0.3 - ref)
    txt = ", ".join(
        f"lambda {lm}: {steps_to_converge(e_start, TOL, lm)[1]:.1f} (eq. 15) vs "
        f"{steps_to_converge(e_start, TOL, lm)[0]:.1f} (eq. 13)"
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
