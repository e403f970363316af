"""Two runs side by side: velocity, V_k, cost of transport, steps to converge."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from walker_ros.analysis.run_data import RunData

KEYS = [
    ("steps walked", "steps_walked"),
    ("fell", "fell"),
    ("steps to converge", "steps_to_converge"),
    ("distance [leg lengths]", "distance"),
    ("push-off work [M g l]", "push_off_work"),
    ("hip work, positive [m g l]", "hip_work_positive"),
    ("hip work, absolute [m g l]", "hip_work"),
    ("cost of transport (positive work)", "cost_of_transport"),
    ("cost of transport (absolute work)", "cot_abs"),
    ("saturated steps", "saturated_steps"),
]


def _label(run: RunData) -> str:
    return f"{run.name} ({run.source.name})"


def _fmt(v) -> str:
    if isinstance(v, float):
        return "n/a" if math.isnan(v) else f"{v:.6g}"
    return "n/a" if v is None else str(v)


def compare(a: RunData, b: RunData, out: Path) -> dict[str, Path]:
    out.mkdir(parents=True, exist_ok=True)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for run, color in ((a, "tab:blue"), (b, "tab:red")):
        k = np.array([r.step for r in run.rows])
        ax1.plot(
            k,
            [r.theta_dot_mid for r in run.rows],
            "o-",
            ms=3,
            color=color,
            label=f"theta'_k: {_label(run)}",
        )
        ax1.plot(k, [r.theta_dot_ref for r in run.rows], "--", color=color, lw=0.8)
        v = np.array([r.v_k for r in run.rows])
        ax2.semilogy(k, np.maximum(v, 1e-300), "o-", ms=3, color=color, label=_label(run))
    ax1.set_ylabel("theta' at mid-stance (dashed: reference)")
    ax1.set_title("comparison: mid-stance velocity")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.set_xlabel("step k")
    ax2.set_ylabel("V_k")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3, which="both")
    fig.tight_layout()
    png = out / "compare.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    lines = [
        "# Comparison",
        "",
        f"| quantity | A: {_label(a)} | B: {_label(b)} |",
        "| --- | --- | --- |",
    ]
    for label, key in KEYS:
        lines.append(f"| {label} | {_fmt(a.summary.get(key))} | {_fmt(b.summary.get(key))} |")
    ca, cb = a.summary.get("cost_of_transport"), b.summary.get("cost_of_transport")
    if isinstance(ca, float) and isinstance(cb, float) and cb > 0:
        lines += ["", f"Cost of transport A / B = {ca / cb:.3f}."]
    lines += ["", "![comparison](compare.png)", ""]
    md = out / "compare.md"
    md.write_text("\n".join(lines) + "\n")
    return {"compare_plot": png, "compare_report": md}
