"""Fig. 9-11: scenario 1 (push and pull at slope 0.009), passive against DCLF."""

from __future__ import annotations

import math

import matplotlib
import matplotlib.colors
import matplotlib.lines
import numpy as np

from walker_ros.analysis import style
from walker_ros.analysis.paper.context import (
    LAMBDAS,
    SLOPE1,
    TOL,
    Ctx,
    col,
    ratios,
    scenario1,
)
from walker_ros.core.control.dclf import envelope_exact, envelope_paper, steps_to_converge
from walker_ros.core.gait.poincare import passive_gait
from walker_ros.core.sim.scenario import load_scenario


def fig09_passive_push_pull(ctx: Ctx) -> None:
    """The passive walker after the push and the pull of scenario 1: theta'_k and |e_k|, with the
    decay |mu|^k of the passive gait's eigenvalue and the DCLF's sqrt(1 - lambda)^k at 0.5."""
    fig, (a, b) = style.figure("one", 1.15, 2, 1, sharex=True)
    mu = abs(passive_gait(SLOPE1).eigenvalues[0])
    errs = []
    for kind, mk in (("push", "o"), ("pull", "s")):
        res = scenario1(ctx, kind, None)
        k, td, ref = col(res, "step"), col(res, "theta_dot_mid"), col(res, "theta_dot_ref")
        imp = load_scenario(ctx.scenarios / f"paper_1_{kind}.yaml").disturbances[0].impulse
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
        imp = load_scenario(ctx.scenarios / f"paper_1_{kind}.yaml").disturbances[0].impulse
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
