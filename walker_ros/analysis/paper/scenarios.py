"""Fig. 12-15: scenarios 2 and 3 (changing slope, uneven ground), clearance and stick figures."""

from __future__ import annotations

import math
from dataclasses import replace

import matplotlib
import matplotlib.colors
import matplotlib.lines

from walker_ros.analysis import plots, style
from walker_ros.analysis.paper.context import (
    Ctx,
    analysed,
    col,
)
from walker_ros.analysis.run_data import load_run
from walker_ros.core.sim.scenario import load_scenario


def fig12_changing_slope(ctx: Ctx) -> None:
    """Scenario 2: slope 0.001 -> 0.040 every 5 steps, lambda 0.5, from theta'_0 = -0.5 and -0.1."""
    # no walk.gif here (100 s of the 5-minute budget; walker_analyze makes it from runs/)
    fast, _, _ = analysed(ctx, "paper_2_changing_slope")
    slow, _, _ = analysed(ctx, "paper_2_changing_slope_slow")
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
    scn = load_scenario(ctx.scenarios / "paper_2_changing_slope_slow.yaml")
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


SCENARIO2 = (("paper_2_changing_slope", r"$\dot\theta_0 = -0.5$"),
             ("paper_2_changing_slope_slow", r"$\dot\theta_0 = -0.1$"))  # fmt: skip


def fig13_foot_clearance(ctx: Ctx) -> None:
    """Fig. 13: swing-foot clearance of scenario 2 from the starts -0.5 and -0.1 (the paper's cubic
    swing; the paper shows dips from the fast start and none from the slow one)."""
    fig, axes = style.figure("two", 0.36, 1, 2, sharey=True)
    found = []
    for ax, (name, lab) in zip(axes, SCENARIO2, strict=True):
        res, run, _ = analysed(ctx, name)
        dips, mappable = plots.clearance_curves(ax, run)
        ax.set_title(f"scenario 2, {lab}", fontsize=8)
        found.append((name, lab, res, dips))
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
    paper = {"paper_2_changing_slope": "dips shown", "paper_2_changing_slope_slow": "no dips"}
    for name, lab, res, _drawn_dips in found:
        mc = min(r.min_foot_clearance for r in res.rows if not math.isnan(r.min_foot_clearance))
        s = res.summary
        start = lab.replace("$", "").replace("\\dot\\theta_0", "theta'_0")
        n_dip = s["steps_with_foot_dip"]
        agree = (n_dip > 0) == (name == "paper_2_changing_slope")
        ctx.add(
            f"Fig. 13: clearance, scenario 2, {start}",
            f.name,
            f"{s['steps_with_foot_dip']} of {s['steps_walked']} steps dip below the ground while "
            f"the foot is ahead, deepest {s['max_foot_dip']:.2e} l; least clearance once out "
            f"{mc:.4f} l (the strike guard fires only from above, so the model lets it pass)",
            paper[name],
            ("agrees" if agree else "disagrees")
            + (f": {n_dip} steps dip" if n_dip else ": no dip")
            + " (the paper's cubic swing of sec. 3.3)",
        )


def fig14_stick_figure(ctx: Ctx) -> None:
    """Fig. 14: the stick figure of scenario 2 (slope 0.001 -> 0.040, start -0.5), the whole walk
    at equal aspect in three windows of the slope profile."""
    _, run, _ = analysed(ctx, "paper_2_changing_slope")
    last = run.rows[-1].step
    wins = [(0, 3, "slope 0.001, $k = 0$-3"), (18, 21, r"0.015 $\to$ 0.020, $k = 18$-21"),
            (min(38, last - 3), min(41, last), r"0.035 $\to$ 0.040, $k = 38$-41")]  # fmt: skip
    fig, axes = style.figure("two", 0.3, 1, len(wins))
    for ax, (k0, k1, title) in zip(axes, wins, strict=True):
        plots.walk_window(ax, run, k0, k1, title)
    plots.same_window_size(axes)
    axes[0].set_ylabel(style.label("z", "length", "height"))
    style.panel_letters(axes)
    style.legend_above(fig, 4, *plots.walk_legend())
    f = style.save(fig, ctx.out / "fig14_stick_figure")
    s = analysed(ctx, "paper_2_changing_slope")[0].summary
    ctx.add(
        "Fig. 14: stick figure of scenario 2",
        f.name,
        f"{s['steps_walked']} steps drawn in three windows, {'fell' if s['fell'] else 'no fall'}",
        "stick figure of scenario 2",
        "agrees in kind (the same walk drawn; the paper's windows and scale are not known here)",
    )


def scenario3_uneven_ground(ctx: Ctx) -> None:
    """Scenario 3: uphill -0.03 -> flat -> downhill 0.03 with push-off on flat and uphill."""
    res, _, _ = analysed(ctx, "paper_3_uneven")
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
    f = style.save(fig, ctx.out / "scenario3_uneven_ground")
    s = res.summary
    ctx.add(
        "scenario 3 (uneven ground): velocity, push-off, slope",
        f.name,
        f"{s['steps_walked']} steps, {'fell' if s['fell'] else 'no fall'}, "
        f"{s['saturated_steps']} saturated, CoT {s['cost_of_transport']:.4f}",
        "walks uphill, flat and downhill",
        ("agrees" if not s["fell"] else "disagrees: falls") + " (a time series; the paper's own "
        "scenario-3 figure is not known here)",
    )


def fig15_stick_figures(ctx: Ctx) -> None:
    """The walk at equal aspect in windows: start, after a push, after slope changes."""
    _, run3, _ = analysed(ctx, "paper_3_uneven")
    _, d = ctx.run("1_push_lambda0.5_ticks",
                      load_scenario(ctx.scenarios / "paper_1_push.yaml"), ticks=True)  # fmt: skip
    run1 = load_run(d)
    fig, axes = style.figure("two", 0.36, 1, 4, sharey=False)
    plots.walk_window(axes[0], run1, 0, 2, "start: push at $k = 0$")
    plots.walk_window(axes[1], run1, 4, 6, "after the push, $k = 4$-$6$")
    plots.walk_window(axes[2], run3, 9, 11, r"uphill $\to$ flat, $k = 9$-$11$")
    plots.walk_window(axes[3], run3, 19, 21, r"flat $\to$ downhill, $k = 19$-$21$")
    plots.same_window_size(axes)
    axes[0].set_ylabel(style.label("z", "length", "height"))
    style.panel_letters(axes)
    style.legend_above(fig, 4, *plots.walk_legend())
    f = style.save(fig, ctx.out / "fig15_stick_figures")
    ctx.add(
        "Fig. 15: stick figures",
        f.name,
        "four windows at equal aspect",
        "not known here",
        "not checked: our reading (scenario 1 and 3 windows); the paper's Fig. 15 is not "
        "known here",
    )
