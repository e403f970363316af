"""What every figure of ``make paper`` shares: the paper's constants, the run context (output
folder, grids, the table rows, a cache of runs shared between figures, progress lines) and the
small helpers that read a run's per-step columns."""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from walker_ros.analysis.paper.results import Row
from walker_ros.analysis.report import analyze
from walker_ros.analysis.run_data import load_run
from walker_ros.analysis.sim_output import write_run
from walker_ros.core.gait.poincare import gait_table
from walker_ros.core.sim.closed_loop import RunResult, run_scenario
from walker_ros.core.sim.scenario import load_scenario

LAMBDAS = (0.2, 0.5, 0.7)  # the paper's lambda values
TOL = 0.005  # the paper's convergence precision |theta'_k - theta'_ideal|
SLOPE1 = 0.009  # scenario 1
PAPER_THETA_DOT_IDEAL = -0.05923  # as printed (the passive gait's is -0.05938)
PAPER_EIG = complex(-0.19120868949940, 0.55633363687106)  # printed in the model notes


def _print(line: str) -> None:
    print(line, flush=True)


@dataclass
class Ctx:
    """One ``make paper`` run: ``out`` the folder, ``scenarios`` the shipped scenario files,
    ``quick`` the small grids of the tests."""

    out: Path
    scenarios: Path
    quick: bool = False
    rows: list[Row] = field(default_factory=list)
    cache: dict = field(default_factory=dict)
    sections: list[str] = field(default_factory=list)  # markdown after the table
    progress: Callable[[str], None] = _print
    t0: float = field(default_factory=time.monotonic)

    def say(self, msg: str) -> None:
        """A progress line with the seconds since the start."""
        self.progress(f"paper [{time.monotonic() - self.t0:6.1f} s] {msg}")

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
    """One per-step column of a run."""
    return np.array([getattr(r, name) for r in res.rows], dtype=float)


def scenario1(ctx: Ctx, kind: str, lam: float | None) -> RunResult:
    """Scenario 1 (slope 0.009, push +0.03 or pull -0.025 at mid-stance 0); lam None: passive."""
    base = load_scenario(ctx.scenarios / f"paper_1_{kind}.yaml")
    if lam is None:
        return ctx.run(f"1_{kind}_passive", base.with_overrides(passive=True))[0]
    return ctx.run(f"1_{kind}_lambda{lam}", base.with_overrides(lambda_=lam))[0]


def ratios(v: np.ndarray) -> np.ndarray:
    """V_{k+1}/V_k while V is above round-off."""
    return np.array([b / a for a, b in itertools.pairwise(v) if a > 1e-14 and b > 0])


def passive_table(ctx: Ctx):
    """The passive long-period gaits over slope (shared by Fig. 7, 8 and the Floquet figure)."""
    if "passive_table" not in ctx.cache:
        step = 0.002 if ctx.quick else 0.0005
        slopes = list(np.arange(0.001, 0.0201, step))
        ctx.cache["passive_table"] = gait_table(
            [float(s) for s in slopes], stop_when_unstable=False
        )
    return ctx.cache["passive_table"]


def analysed(ctx: Ctx, name: str):
    """A shipped scenario run with its per-tick log, and walker_analyze's files of it (cached)."""
    key = f"analysed_{name}"
    if key not in ctx.cache:
        res, d = ctx.run(name, load_scenario(ctx.scenarios / f"{name}.yaml"), ticks=True)
        run = load_run(d)
        files = analyze(run, ctx.out / name, gif=False)
        ctx.cache[key] = (res, run, files)
    return ctx.cache[key]
