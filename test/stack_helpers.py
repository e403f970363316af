"""Running scripts/walker_stack.sh from tests and reading its bags with rosbags (an independent
reader that uses only the schemas embedded in the bag)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import yaml
from conftest import ROOT

STACK = ROOT / "scripts" / "walker_stack.sh"


def run_stack(
    bag: Path,
    scenario: Path,
    steps: int | None = None,
    timeout: float = 240.0,
    extra: list[str] | None = None,
) -> subprocess.CompletedProcess:
    cmd = [str(STACK), "--scenario", str(scenario), "--bag", str(bag)]
    if steps is not None:
        cmd += ["--steps", str(steps)]
    cmd += extra or []
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def start_stack(bag: Path, scenario: Path, steps: int | None = None) -> subprocess.Popen:
    cmd = [str(STACK), "--scenario", str(scenario), "--bag", str(bag)]
    if steps is not None:
        cmd += ["--steps", str(steps)]
    return subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT
    )


def read_topics(bag: Path) -> dict[str, list]:
    """Every message of the bag, decoded with the embedded schemas, by topic (in log order)."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for c in reader.connections:
            out.setdefault(c.topic, [])
        for conn, _t, raw in reader.messages():
            out[conn.topic].append(reader.deserialize(raw, conn.msgtype))
    return out


def metadata_counts(bag: Path) -> dict[str, int]:
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }


def write_scenario(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
