"""The passive gaits over slope: the bifurcation diagram and the DCLF past the flip."""

from __future__ import annotations

from walker_ros.analysis.paper.context import (
    Ctx,
)


def beyond_bifurcation(ctx: Ctx) -> None:
    """Passive gaits over slope: both period-one branches by continuation, their stability, the
    period-doubling cascade, and what the ``exact`` reference does beyond the flip (#14)."""
    from walker_ros.analysis.bifurcation import bifurcation_figure, exact_reference_costs_at
    from walker_ros.analysis.sweep import run_chunks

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
            ("agrees" if abs(res["first_fall"] - 0.019) < 5e-4 else "disagrees")
            + f": the simulated passive walker first falls at {res['first_fall']:.5f}; the "
            "period-one orbits go on as unstable orbits")  # fmt: skip
    slopes = (0.02, 0.03) if ctx.quick else (0.016, 0.02, 0.025, 0.03, 0.04)
    rows = [r for part in run_chunks(exact_reference_costs_at, slopes) for r in part]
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
