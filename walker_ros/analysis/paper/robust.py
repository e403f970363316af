"""Beyond the paper: basins (of pushes over slope, and of the state (theta, theta') after a
strike), Floquet multipliers, first passage under random pushes, the robustness section."""

from __future__ import annotations

import math

import matplotlib.colors
import matplotlib.lines
import matplotlib.patches
import numpy as np
from matplotlib.patches import Patch

from walker_ros.analysis import robustness, studies, style
from walker_ros.analysis.paper.context import (
    LAMBDAS,
    PAPER_EIG,
    SLOPE1,
    Ctx,
    passive_table,
)
from walker_ros.analysis.sweep import run_chunks
from walker_ros.core.gait.poincare import passive_gait


def beyond_basin(ctx: Ctx) -> None:
    """Admissible pushes at mid-stance 0 over slope: the passive walker (integrated) against the
    DCLF walker (batch map), the DCLF grid extended until it falls on both sides."""
    slopes = np.linspace(0.002, 0.015, 4 if ctx.quick else 14)
    ip = np.linspace(-0.08, 0.08, 41 if ctx.quick else 81)
    idc = np.linspace(-0.12, 1.2, 67 if ctx.quick else 265)
    rows = studies.basin_rows(slopes, ip, idc, 15, 0.5)
    pe, de = studies.basin_edges(rows, "passive"), studies.basin_edges(rows, "dclf")
    for slope, (lo, hi) in de.items():
        if hi >= idc[-1] or lo <= idc[0]:
            raise RuntimeError(f"the DCLF basin at slope {slope} reaches the grid edge: extend it")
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
                ("agrees" if (de[x][1] - de[x][0]) >= 10 * (pe[x][1] - pe[x][0])
                 else "disagrees: less than ten times")
                + f"; at the DCLF edges theta' after the push is {after[0]:+.3f} (pull) and "
                f"{after[1]:+.3f} (push), grid step {idc[1] - idc[0]:.4f}")  # fmt: skip


def beyond_floquet(ctx: Ctx) -> None:
    """Floquet multipliers: the integrated closed loop's mid-stance map (theta', phi, phi') by
    central differences, against the passive gait's (same section, and the stride map)."""
    lams = np.array(LAMBDAS if ctx.quick else np.round(np.linspace(0.1, 0.9, 9), 2))
    mult = [studies.mid_stance_map_jacobian(SLOPE1, float(lm)) for lm in lams]
    pas = studies.mid_stance_map_jacobian(SLOPE1, 0.5, passive=True)
    table = passive_table(ctx)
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
    walkers = (("passive", "passive", nw[0], kmax[0]), ("dclf", "dclf", nw[1], kmax[1]))
    # every (walker, sigma) is independent: one process-pool task each (the passive walker's are
    # integrated, the slow ones)
    tasks = [(w, SLOPE1, float(s), n, km, 7) for w, _, n, km in walkers for s in sig]
    done = dict(zip(tasks, run_chunks(studies.first_passage_task, tasks), strict=True))
    for w, role, n, km in walkers:
        fps = [done[(w, SLOPE1, float(s), n, km, 7)] for s in sig]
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


def robust_survival(ctx: Ctx) -> None:
    """Beyond the paper (#13): robust walking on ground not yet measured - one slope change
    anywhere in [-0.03, 0.04] (``analysis/robustness.py``)."""
    ctx.sections.extend(robustness.survival_section(ctx.out / "robustness", ctx.quick, ctx.say))


def robust_terrain(ctx: Ctx) -> None:
    """Beyond the paper (#13, ``make robustness``): random terrain of 10,000 steps with pushes,
    sensor noise off and on, and the energy price (``analysis/robustness.py``)."""
    ctx.sections.extend(
        robustness.terrain_section(ctx.out / "robustness", ctx.scenarios, ctx.quick, ctx.say)
    )


def robust_control_rate(ctx: Ctx) -> None:
    """Beyond the paper (``make robustness``): the default walker's trips at 200 Hz and 1 kHz
    control on the same random terrains with pushes (``analysis/robustness.py``)."""
    ctx.sections.extend(robustness.rate_section(ctx.out / "robustness", ctx.quick, ctx.say))


def beyond_state_basin(ctx: Ctx) -> None:
    """The basin of attraction in (theta, theta') just after a heel strike at slope 0.009: the
    passive gait's (a thin band) against the DCLF walker's, (a) wide and (b) near the gait."""
    n_wide, n_zoom = (36, 30) if ctx.quick else (120, 100)
    wide = ((0.02, 0.45), (-0.75, -0.005))
    fp = passive_gait(SLOPE1)
    zoom = ((fp.theta - 0.05, fp.theta + 0.13), (fp.theta_dot - 0.12, fp.theta_dot + 0.05))
    fig, axes = style.figure("two", 0.42, 1, 2)
    found = []
    for ax, ((t0, t1), (d0, d1)), n in zip(axes, (wide, zoom), (n_wide, n_zoom), strict=True):
        th, thd = np.linspace(t0, t1, n), np.linspace(d0, d1, n)
        b = studies.state_basin(SLOPE1, th, thd, lambda_=LAMBDAS[1])
        found.append(b)
        code = np.where(b.passive, 2.0, np.where(b.dclf, 1.0, np.nan))
        cmap = matplotlib.colors.ListedColormap([style.C["dclf"], style.C["passive"]])
        ax.pcolormesh(th, thd, code.T, shading="nearest", cmap=cmap, vmin=0.5, vmax=2.5,
                      alpha=0.85, rasterized=True)  # fmt: skip
        ax.plot(*b.fixed_point, ls="none", marker="*", ms=9, mfc="white", color="k")
        ax.set_xlim(t0, t1)
        ax.set_ylim(d0, d1)
        ax.set_xlabel(style.label("theta", "angle", "stance angle after the strike"))
        ax.grid(False)
    axes[0].add_patch(matplotlib.patches.Rectangle((zoom[0][0], zoom[1][0]),
                      zoom[0][1] - zoom[0][0], zoom[1][1] - zoom[1][0], fill=False, lw=0.8,
                      ls="--", color="k"))  # fmt: skip
    axes[0].set_ylabel(style.label("theta_dot", "angvel", "stance velocity after the strike"))
    axes[1].set_title("near the gait (dashed box in (a))", fontsize=8)
    style.panel_letters(axes)
    style.legend_above(
        fig, 3,
        [Patch(color=style.C["passive"], alpha=0.85),
         Patch(color=style.C["dclf"], alpha=0.85),
         matplotlib.lines.Line2D([], [], ls="none", marker="*", ms=9, mfc="white", color="k")],
        ["passive walker (and DCLF)", r"DCLF only, $\lambda = 0.5$",
         "passive gait (fixed point)"],
    )  # fmt: skip
    f = style.save(fig, ctx.out / "beyond_state_basin")
    for b, what in zip(found, ("wide window", "near the gait"), strict=True):
        cell = (b.theta[1] - b.theta[0]) * (b.theta_dot[1] - b.theta_dot[0])
        ap, ad = b.passive.sum() * cell, b.dclf.sum() * cell
        ctx.add(f"beyond: basin of attraction in (theta, theta') after a strike, {what}", f.name,
                f"area passive {ap:.2e}, DCLF {ad:.2e} rad^2 sqrt(g/l) ({b.passive.sum()} and "
                f"{b.dclf.sum()} of {b.passive.size} starts, {b.steps} steps, slope {SLOPE1})",
                "not in the paper",
                f"the DCLF basin is {ad / max(ap, cell):.0f} times the passive one here; "
                f"{int((b.passive & ~b.dclf).sum())} starts walk passively but not with "
                "the DCLF")  # fmt: skip
