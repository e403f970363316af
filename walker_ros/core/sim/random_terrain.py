"""Random terrain scenarios: piecewise-constant slopes and random pushes and pulls.

The slope holds for a random number of steps (``hold_min`` .. ``hold_max``, uniform) and then
jumps to a new slope drawn uniformly from [``slope_min``, ``slope_max``] (rounded to
``slope_quantum`` so that the supervisor's and the passive-gait caches see few distinct values);
at each mid-stance a hip impulse is applied with probability ``disturbance_rate``, uniform in
[``pull_min``, ``push_max``]. The defaults keep every disturbance inside the DCLF walker's basin on
every slope of the range (the slowest gait of the range, the passive gait of slope 0.001, the
least downhill slope of the quantised range, has |theta'_mid| = 0.029 > |pull_min|; tested in
``test_random_terrain.py``).

A scenario is a plain mapping (``scenario.parse_scenario`` checks it), made from a seed, so a
sweep on a cluster sends only numbers and every run can be walked again from its seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walker_ros.core.control.dclf import LAMBDA


@dataclass(frozen=True)
class TerrainSpec:
    steps: int = 1000
    slope_min: float = -0.03
    slope_max: float = 0.04
    slope_quantum: float = 0.0005
    hold_min: int = 1
    hold_max: int = 6
    disturbance_rate: float = 0.2
    pull_min: float = -0.02
    push_max: float = 0.06

    def __post_init__(self) -> None:
        if not self.slope_min < self.slope_max:
            raise ValueError("slope_min must be < slope_max")
        if not 1 <= self.hold_min <= self.hold_max:
            raise ValueError("need 1 <= hold_min <= hold_max")
        if not 0.0 <= self.disturbance_rate <= 1.0:
            raise ValueError("disturbance_rate must be in [0, 1]")
        if not self.pull_min <= 0.0 <= self.push_max:
            raise ValueError("need pull_min <= 0 <= push_max")


def random_terrain(
    seed: int, spec: TerrainSpec, lambda_: float = LAMBDA.default, reference: str | None = None
) -> dict:
    """The scenario mapping of one random terrain (``reference`` None: the default walker)."""
    # Two streams, each drawn step by step: the first N steps of a terrain are the same whatever
    # its length (a short test run walks the beginning of the long one).
    ground, pushes = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    q = spec.slope_quantum

    def draw_slope() -> float:
        x = ground.uniform(spec.slope_min, spec.slope_max)
        return float(np.clip(round(x / q) * q, spec.slope_min, spec.slope_max))

    profile: list[dict] = []
    k = 0
    while k <= spec.steps:
        slope = round(draw_slope(), 6)
        if not profile or slope != profile[-1]["slope"]:  # an unchanged slope holds longer
            profile.append({"from_step": k, "slope": slope})
        k += int(ground.integers(spec.hold_min, spec.hold_max + 1))
    disturbances = []
    for step in range(1, spec.steps):
        hit, u = pushes.uniform(size=2)
        if hit < spec.disturbance_rate:
            impulse = round(float(spec.pull_min + (spec.push_max - spec.pull_min) * u), 6)
            if impulse != 0.0:
                disturbances.append({"step": step, "impulse": impulse})
    data: dict = {
        "name": f"random_terrain_{seed}",
        "steps": spec.steps,
        "lambda": lambda_,
        "slope_profile": profile,
        "disturbances": disturbances,
    }
    if reference is not None:
        data["reference"] = reference
    return data
