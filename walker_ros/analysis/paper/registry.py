"""Every figure of ``make paper`` in order, those of ``make robustness`` (the long Monte Carlo
runs beyond the paper), and the run of a selection of them."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import matplotlib

matplotlib.use("Agg")

from walker_ros.analysis.paper import (
    convergence,
    energy,
    gaits,
    robust,
    scenario1,
    scenarios,
    step_maps,
)
from walker_ros.analysis.paper.context import Ctx
from walker_ros.analysis.paper.results import RESULTS_FILE, ROBUSTNESS_FILE

Figure = Callable[[Ctx], None]

FIGURES: list[Figure] = [
    convergence.fig05_steps_to_converge,
    convergence.fig05_lambda_impulse_map,
    convergence.fig06_lyapunov_decay,
    step_maps.fig07_step_angle_map,
    step_maps.fig08_eq21_fit,
    scenario1.fig09_passive_push_pull,
    scenario1.fig10_dclf_push_pull,
    scenario1.fig11_lyapunov_three_lambdas,
    scenarios.fig12_changing_slope,
    scenarios.fig13_foot_clearance,
    scenarios.fig14_stick_figure,
    scenarios.scenario3_uneven_ground,
    scenarios.fig15_stick_figures,
    step_maps.eq17_timing,
    robust.beyond_basin,
    robust.beyond_state_basin,
    robust.beyond_floquet,
    robust.beyond_first_passage,
    energy.beyond_cost_of_transport,
    gaits.beyond_bifurcation,
    robust.robust_survival,
]

#: ``make robustness``: the random terrains (80,000 closed-loop steps, most of the CPU time the
#: two would take together; ``make paper`` stays a few minutes) and the trips at two control
#: rates (20,000 steps, half of them at 1 kHz)
ROBUSTNESS: list[Figure] = [robust.robust_terrain, robust.robust_control_rate]


#: the figures shown in docs/: docs/<name> <- out/paper/<file>
DOCS = {
    "paper_fig05_steps_to_converge.png": "fig05_steps_to_converge.png",
    "paper_fig11_lyapunov_three_lambdas.png": "fig11_lyapunov_three_lambdas.png",
    "paper_fig12_changing_slope.png": "fig12_changing_slope.png",
    "paper_beyond_basin_slope_impulse.png": "beyond_basin_slope_impulse.png",
    "paper_beyond_floquet_multipliers.png": "beyond_floquet_multipliers.png",
    "robust_survival.png": "robustness/survival_lambda_0.5.png",
}
#: the same for ``make robustness``
ROBUSTNESS_DOCS = {
    "robust_terrain.png": "robustness/terrain.png",
    "robust_energy.png": "robustness/energy.png",
    "robust_control_rate.png": "robustness/control_rate.png",
}


#: each group: its figures, its results file, its markdown page, its make target, its docs figures
GROUPS = {
    "paper": (FIGURES, RESULTS_FILE, "paper.md", "make paper", DOCS),
    "robustness": (ROBUSTNESS, ROBUSTNESS_FILE, "robustness.md", "make robustness",
                   ROBUSTNESS_DOCS),
}  # fmt: skip


def select(prefixes: Sequence[str] | None, group: str = "paper") -> list[Figure]:
    """The figures of ``group`` whose function names start with one of ``prefixes`` (all for
    None)."""
    figures = GROUPS[group][0]
    if not prefixes:
        return list(figures)
    return [f for f in figures if f.__name__.startswith(tuple(prefixes))]


def _cpu_s() -> float:
    """CPU seconds of this process and of its ended children (the process pools')."""
    import resource

    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def run(ctx: Ctx, figures: Sequence[Figure]) -> dict[str, tuple[float, float]]:
    """Make ``figures`` in order with a progress line each; (wall, CPU) seconds per figure (on a
    shared machine the CPU seconds are the steadier measure)."""
    import time

    spent = {}
    for fn in figures:
        ctx.say(f"{fn.__name__}: {(fn.__doc__ or '').strip().splitlines()[0]}")
        t, c = time.monotonic(), _cpu_s()
        fn(ctx)
        spent[fn.__name__] = (time.monotonic() - t, _cpu_s() - c)
    return spent
