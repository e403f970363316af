"""Robustness maps, computed in parallel chunks on the local cores or on a Dask cluster.

- steps to converge over lambda x push/pull size (paper Fig. 5 and 11), DCLF walkers from the
  passive gait of the slope, pushed at mid-stance 0 (``batch.walk_downhill``);
- the basin of admissible disturbances of the passive walker (integrated, ``closed_loop`` with
  ``control: passive``) versus the DCLF walker (batch map), over slope and impulse.

The chunk functions are pure: the local pool and a Dask cluster run the same ones on the same
chunks, so both give the same table.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from walker_ros.core.gait.poincare import passive_gait
from walker_ros.core.sim import batch


@dataclass(frozen=True)
class ConvergeChunk:
    slope: float
    lambdas: tuple[float, ...]
    impulses: tuple[float, ...]
    steps: int
    tol: float


def converge_chunk(c: ConvergeChunk) -> list[tuple[float, float, int, int]]:
    """(lambda, impulse, steps_to_converge or -1, fell_at or -1) for every pair of the chunk."""
    g = passive_gait(c.slope)
    lam, imp = np.meshgrid(np.array(c.lambdas), np.array(c.impulses), indexing="ij")
    lam, imp = lam.ravel(), imp.ravel()
    n = lam.size
    ref = np.full(n, g.theta_dot_mid)
    res = batch.walk_downhill(
        np.full(n, g.theta_dot_mid), ref, np.full(n, g.phi_strike), c.slope, lam, c.steps, imp
    )
    conv = batch.steps_to_converge(res.theta_dot_mid, ref, c.tol)
    conv = np.where(res.fell_at >= 0, -1, conv)
    return [
        (float(a), float(b), int(s), int(f))
        for a, b, s, f in zip(lam, imp, conv, res.fell_at, strict=True)
    ]


@dataclass(frozen=True)
class BasinChunk:
    slope: float
    impulses: tuple[float, ...]
    steps: int
    lambda_: float


def basin_chunk(c: BasinChunk) -> list[tuple[float, float, bool, bool]]:
    """(slope, impulse, passive walker survives, DCLF walker survives) for each impulse."""
    from walker_ros.core.sim.closed_loop import run_scenario
    from walker_ros.core.sim.scenario import parse_scenario

    g = passive_gait(c.slope)
    imp = np.array(c.impulses)
    n = imp.size
    dclf = batch.walk_downhill(
        np.full(n, g.theta_dot_mid),
        np.full(n, g.theta_dot_mid),
        np.full(n, g.phi_strike),
        c.slope,
        np.full(n, c.lambda_),
        c.steps,
        imp,
    )
    out = []
    for j, J in enumerate(c.impulses):
        scn = parse_scenario(
            {"name": "basin", "steps": c.steps, "slope": c.slope, "control": "passive",
             "disturbances": [{"step": 0, "impulse": float(J)}] if J else []}
        )  # fmt: skip
        passive_ok = not run_scenario(scn).fell
        out.append((c.slope, float(J), passive_ok, bool(dclf.fell_at[j] < 0)))
    return out


def chunk_progress(say: Callable[[str], None], text: str, every: int = 1):
    """A ``run_chunks`` progress callback: says ``text`` (formatted with ``done`` and ``total``)
    after every ``every``-th chunk and after the last."""

    def report(done: int, total: int) -> None:
        if done % every == 0 or done == total:
            say(text.format(done=done, total=total))

    return report


def run_chunks(
    fn: Callable,
    chunks: Sequence,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list:
    """Map ``fn`` over ``chunks`` in order: on a Dask cluster if ``scheduler`` is given, else in
    a local process pool (``workers`` processes, default: every core)."""
    results: list = [None] * len(chunks)
    if scheduler:
        from distributed import Client, as_completed

        with Client(scheduler, timeout="30s") as client:
            futs = client.map(fn, list(chunks), pure=False)
            index = {f.key: i for i, f in enumerate(futs)}
            for done, fut in enumerate(as_completed(futs), 1):
                results[index[fut.key]] = fut.result()
                if progress:
                    progress(done, len(chunks))
        return results
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futs = {pool.submit(fn, c): i for i, c in enumerate(chunks)}
        from concurrent.futures import as_completed as done_iter

        for done, fut in enumerate(done_iter(futs), 1):
            results[futs[fut]] = fut.result()
            if progress:
                progress(done, len(chunks))
    return results


def grid(spec: str) -> tuple[float, ...]:
    """'a:b:n' -> n values from a to b; 'x,y,z' -> those values."""
    if ":" in spec:
        a, b, n = spec.split(":")
        return tuple(float(x) for x in np.linspace(float(a), float(b), int(n)))
    return tuple(float(x) for x in spec.split(","))


def basin_interval(rows: list[tuple[float, float, bool, bool]], which: int) -> tuple[float, float]:
    """The contiguous interval of admissible impulses around 0 (index 2 passive, 3 DCLF)."""
    ok = sorted((r[1], r[which]) for r in rows)
    zero = min(range(len(ok)), key=lambda i: abs(ok[i][0]))
    if not ok[zero][1]:
        return (math.nan, math.nan)
    lo = hi = zero
    while lo > 0 and ok[lo - 1][1]:
        lo -= 1
    while hi < len(ok) - 1 and ok[hi + 1][1]:
        hi += 1
    return ok[lo][0], ok[hi][0]
