"""Beyond the paper: cost of transport against speed and slope."""

from __future__ import annotations

import math

import numpy as np

from walker_ros.analysis import studies, style
from walker_ros.analysis.paper.context import (
    LAMBDAS,
    Ctx,
)
from walker_ros.core.gait.nominal_gait import nominal_gait
from walker_ros.core.sim.scenario import parse_scenario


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
