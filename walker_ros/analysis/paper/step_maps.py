"""Fig. 7 and 8 and eq. 17/19: the step-to-step map at mid-stance (eq. 16), the eq. 21 fit and
the step timing."""

from __future__ import annotations

import matplotlib
import matplotlib.colors
import matplotlib.lines
import numpy as np
from matplotlib.patches import Patch

from walker_ros.analysis import studies, style
from walker_ros.analysis.paper.context import (
    SLOPE1,
    Ctx,
    passive_table,
)
from walker_ros.core.control.gait_supervisor import eq21_reference
from walker_ros.core.gait.poincare import passive_gait
from walker_ros.core.gait.step_map import stance_time, time_mid_to_strike, time_strike_to_mid


def fig07_step_angle_map(ctx: Ctx) -> None:
    """phi = F2(theta', gamma): the step angle that repeats the mid-stance velocity (eq. 16 with
    theta'_{k+1} = theta'_k), with the passive gaits on it."""
    td = np.linspace(-0.6, -0.01, 40 if ctx.quick else 120)
    gam = np.linspace(0.001, 0.04, 20 if ctx.quick else 80)
    T, G = np.meshgrid(td, gam)
    short, long_ = studies.steady_step_angles(T, G, n=400)
    table = passive_table(ctx)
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
    table = passive_table(ctx)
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


def eq17_timing(ctx: Ctx) -> None:
    """Eq. 17 / 19 (step timing): the printed forms taken literally, against ours (no figure)."""
    g = passive_gait(SLOPE1)
    t1 = time_mid_to_strike(g.theta_dot_mid, g.phi_strike, SLOPE1)
    t2 = time_strike_to_mid(g.theta_dot_mid, g.phi_strike, SLOPE1)
    # the printed integrands have cos(theta + gamma): the same integrals on the slope -gamma
    p1 = stance_time(g.theta_dot_mid, 0.5 * g.phi_strike, 0.0, -SLOPE1)
    p2 = stance_time(g.theta_dot_mid, 0.0, -0.5 * g.phi_strike, -SLOPE1)
    ctx.add(
        "eq. 17/19 as printed: t_mid2strike, t_strike2mid",
        "-",
        f"ours (stance integrated): {t1:.6f} + {t2:.6f} = {t1 + t2:.6f}; the printed forms taken "
        f"literally: {p1:.6f} (eq. 17) + {p2:.6f} (eq. 19)",
        f"Garcia's step time {3.8825}",
        f"disagrees per part: the printed eq. 17 gives {p1:.6f}, ours {t1:.6f} (the two parts "
        f"swap, step_map.py); the sum {p1 + p2:.6f} agrees with the integrated passive step time "
        f"{g.step_time:.6f} to {abs(t1 + t2 - g.step_time):.0e}",
    )
