"""Idle target: CPU of each node while nothing happens (the simulator waiting for its graph),
measured once every node has said it is ready and a few seconds more (start-up is not idle)."""

from __future__ import annotations

import os
import subprocess
import tempfile
import time
from pathlib import Path

from common import PYTHON, ROOT, cpu_seconds, domain

NODES = [
    "sim_node",
    "slope_estimator_node",
    "gait_supervisor_node",
    "dclf_controller_node",
    "swing_controller_node",
    "recorder_node",
]


# after the last node's "ready": discovery's first burst is over, and the sim looks for its
# graph twice a second instead of ten times (sim_node.START_POLL_FAST_S: start-up, not idle)
SETTLE_S = 12.0


def _wait_ready(logs: dict[str, Path], procs: dict, timeout_s: float = 120.0) -> None:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if all(": ready" in p.read_text(errors="replace") for p in logs.values()):
            return
        if any(p.poll() is not None for p in procs.values()):
            break  # a node ended: it will not say ready
        time.sleep(0.2)
    missing = [n for n, p in logs.items() if ": ready" not in p.read_text(errors="replace")]
    why = []
    for n in missing:
        lines = logs[n].read_text(errors="replace").strip().splitlines()
        status = procs[n].poll()
        why.append(
            f"{n} ({'running' if status is None else f'exited {status}'}): "
            f"{lines[-1] if lines else 'no output'}"
        )
    raise RuntimeError("idle benchmark: never said ready: " + "; ".join(why))


def run(report, seconds: float = 30.0) -> None:
    """CPU seconds over ``seconds`` of wall time: /proc's clock ticks (10 ms), so 30 s resolve
    0.03 % of a core (10 s resolved 0.1 %, a fifth of the target)."""
    from ament_index_python.packages import get_package_prefix

    prefix = Path(get_package_prefix("walker_ros")) / "lib" / "walker_ros"
    env = dict(os.environ, ROS_DOMAIN_ID=domain(50))
    with tempfile.TemporaryDirectory() as d:
        procs, logs = {}, {}
        try:
            use = _measure(procs, logs, prefix, env, d, seconds)
        finally:
            for p in procs.values():
                if p.poll() is None:
                    p.terminate()
                    p.wait(10)
    worst = max(use, key=use.get)
    report(
        "idle: CPU of an idle node (worst of 6)",
        f"{use[worst]:.2%} ({worst})",
        "0.5 % of a core (target)",
        use[worst] / 0.005,
        use[worst] < 0.005,
        ", ".join(f"{n.replace('_node', '')} {u:.2%}" for n, u in use.items()),
    )
    _ = PYTHON, ROOT


def _measure(procs: dict, logs: dict, prefix: Path, env: dict, d: str, seconds: float) -> dict:
    """Start the six nodes, wait for their ready lines and SETTLE_S, then CPU per node."""
    for n in NODES:
        args = ["--ros-args", "-p", f"bag_path:={d}/bag"] if n == "recorder_node" else []
        if n == "sim_node":
            args = [
                "--ros-args",
                "-p",
                "wait_for_nodes:=['nobody']",
                "-p",
                "start_timeout_s:=3600.0",
            ]
        logs[n] = Path(d) / f"{n}.log"
        with open(logs[n], "wb") as log:
            procs[n] = subprocess.Popen(
                [str(prefix / n), *args], env=env, stdout=log, stderr=subprocess.STDOUT
            )
    _wait_ready(logs, procs)
    time.sleep(SETTLE_S)
    c0 = {n: cpu_seconds(p.pid) for n, p in procs.items()}
    time.sleep(seconds)
    return {n: (cpu_seconds(p.pid) - c0[n]) / seconds for n, p in procs.items()}
