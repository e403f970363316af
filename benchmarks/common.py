"""Shared helpers of the benchmarks: repository paths, the launcher, process CPU time."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PYTHON = sys.executable
FINISHED = re.compile(
    r"finished \((?P<why>[^)]*)\): (?P<steps>\d+) steps, (?P<ticks>\d+) ticks, "
    r"(?P<sim>[\d.]+) s of sim in (?P<wall>[\d.]+) s wall "
    r"\(real-time factor (?P<rtf>[\d.]+)\)(?:, (?P<late>\d+) late ticks \((?P<late_event>\d+) of)?"
)


def domain(offset: int) -> str:
    """A ROS domain of a benchmark's own: ``offset`` from this run's ROS_DOMAIN_ID. Fast DDS has
    ports for domains 0 .. 232 only (past that every node exits 1), and wrapping round would land
    in domains others use: a run whose offset goes past 232 stops here and says so."""
    base = int(os.environ.get("ROS_DOMAIN_ID", "42"))
    if not 0 <= base + offset <= 232:
        raise RuntimeError(
            f"ROS_DOMAIN_ID {base} + {offset} is past 232, the last domain Fast DDS has ports "
            f"for: run make bench with ROS_DOMAIN_ID at most {232 - offset}"
        )
    return str(base + offset)


def scenario(text: str) -> Path:
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(text)
    f.close()
    return Path(f.name)


def run_stack(
    scn: Path,
    bag: Path,
    mode: str | None = None,
    extra: Path | None = None,
    composed: bool = False,
    env_extra: dict | None = None,
) -> dict:
    """One launcher run; the sim's 'finished' numbers (and ``logs``: the run's log directory)."""
    cmd = [str(ROOT / "scripts" / "walker_stack.sh"), "--scenario", str(scn), "--bag", str(bag)]
    if mode:
        cmd += ["--mode", mode]
    if composed:
        cmd += ["--composed"]
    env = dict(os.environ, **(env_extra or {}))
    if extra is not None:
        env["WALKER_STACK_EXTRA_PARAMS"] = str(extra)
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT, timeout=1800)
    m = FINISHED.search(res.stdout + res.stderr)
    if res.returncode != 0 or m is None:
        raise RuntimeError(
            f"stack run failed ({res.returncode}):\n{res.stdout[-2000:]}{res.stderr[-2000:]}"
        )
    d = {k: v for k, v in m.groupdict().items()}
    d["logs"] = str(bag) + ".logs"
    return d


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
