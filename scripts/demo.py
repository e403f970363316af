"""Every paper scenario in the in-process closed loop (the core the nodes wrap): a table, and
walker_sim's output plus one plot per scenario under out/demo/scenarios/."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from walker_ros.analysis.report import steps_to_converge_text
from walker_ros.analysis.sim_output import write_run
from walker_ros.core.gait.poincare import passive_gait
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def plot(result, path: Path) -> None:
    rows = result.rows
    k = [r.step for r in rows]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax1.plot(k, [r.theta_dot_mid for r in rows], "o-", label="mid-stance velocity theta'_k")
    ax1.plot(k, [r.theta_dot_ref for r in rows], "k--", label="reference theta'_ideal")
    ax1.set_ylabel("theta' at mid-stance (dimensionless)")
    ax1.legend()
    ax1.set_title(f"{result.scenario.name}: lambda = {result.scenario.lambda_}")
    ax2.step(k, [r.slope_true for r in rows], where="post", label="true slope")
    ax2.plot(k, [r.slope_est for r in rows], "x", label="slope estimate")
    ax2.set_xlabel("step k")
    ax2.set_ylabel("slope (rad)")
    ax2.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> int:
    out = ROOT / "out" / "demo" / "scenarios"
    out.mkdir(parents=True, exist_ok=True)
    g = passive_gait(0.009)
    print(
        f"passive long-period gait at slope 0.009: theta* = {g.theta:.12f}, "
        f"theta_dot* = {g.theta_dot:.12f}, step time {g.step_time:.6f}, "
        f"|eigenvalue| {abs(g.eigenvalues[0]):.4f}\n"
    )
    header = f"{'scenario':<30} {'steps':>5} {'fell':>5} {'converged':>9} {'CoT':>8}  plot"
    print(header)
    print("-" * len(header))
    failed = False
    shipped = ROOT / "config" / "scenarios"
    for path in [*sorted(shipped.glob("paper_*.yaml")), shipped / "robust_profile.yaml"]:
        scn = load_scenario(path)
        res = run_scenario(scn)
        d = out / path.stem
        write_run(res, d)
        plot(res, d / "velocity.png")
        s = res.summary
        conv = steps_to_converge_text(s["steps_to_converge"])
        print(
            f"{path.stem:<30} {s['steps_walked']:>5} {s['fell']!s:>5} {conv:>9} "
            f"{s['cost_of_transport']:>8.5f}  {(d / 'velocity.png').relative_to(ROOT)}"
        )
        failed |= res.fell
    rel = out.relative_to(ROOT)
    print(f"\nwrote steps.csv, summary.json and velocity.png per scenario under {rel}/")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
