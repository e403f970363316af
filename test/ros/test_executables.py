"""Executables where `ros2 run` looks for them (the ament index)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT


def _executables() -> list[str]:
    text = (ROOT / "setup.py").read_text()
    block = text[text.index("EXECUTABLES = {") : text.index("}", text.index("EXECUTABLES = {"))]
    return re.findall(r'"([a-z_]+)":\s*"walker_ros\.', block)


@pytest.mark.parametrize("exe", _executables())
def test_executable_resolves_like_ros2_run(exe):
    from ament_index_python.packages import get_package_prefix

    path = Path(get_package_prefix("walker_ros")) / "lib" / "walker_ros" / exe
    assert path.is_file(), f"{path} missing: run 'make setup'"
    p = subprocess.run([str(path), "--help"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert "usage" in p.stdout.lower()


def test_ros2_run_works_after_sourcing_env_sh():
    p = subprocess.run(
        ["bash", "-c", "set -u; source scripts/env.sh && ros2 run walker_ros sim_node --help"],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert "usage: sim_node" in p.stdout and "scenario" in p.stdout


def test_ros2_says_which_walker_tool_does_another_verbs_job():
    for verb, tool in [("bag info x", "walker_bag info"), ("param bogus /n", "walker_param"),
                       ("topic pub /walker/disturbance", "walker_push"),
                       ("bag play x", "walker_replay"),
                       ("doctor", "pkg, node, topic, param")]:  # fmt: skip
        p = subprocess.run(
            ["bash", "-c", f"source scripts/env.sh && ros2 {verb}"],
            capture_output=True, text=True, cwd=ROOT, timeout=60,
        )  # fmt: skip
        assert p.returncode == 2
        assert len(p.stderr.strip().splitlines()) == 1 and tool in p.stderr, p.stderr
    p = subprocess.run(
        ["bash", "-c", "source scripts/env.sh && ros2 run walker_ros no_such_exe"],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert p.returncode == 1 and "sim_node" in p.stderr  # it lists what the package has


def test_ros2_hands_every_call_to_a_real_ros2_further_on_path(tmp_path):
    real = tmp_path / "ros2"
    real.write_text('#!/bin/sh\necho "real ros2: $*"\n')
    real.chmod(0o755)
    p = subprocess.run(
        ["bash", "-c", f'source scripts/env.sh && PATH="$PATH:{tmp_path}" ros2 run a b c'],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert p.returncode == 0 and p.stdout.strip() == "real ros2: run a b c", p.stdout + p.stderr


@pytest.mark.parametrize("copy_first", [True, False])
def test_ros2_passes_over_a_copy_of_itself_on_path(tmp_path, copy_first):
    """Two clones' .venv/bin/ros2 on PATH (one clone's env.sh sourced, another's make test run):
    neither is a real ros2; before, each exec'd the other for ever and a launcher's nodes never
    started."""
    import shutil

    copy = tmp_path / "ros2"
    shutil.copy(ROOT / "scripts" / "ros2", copy)
    copy.chmod(0o755)
    path = f"{tmp_path}:$PATH" if copy_first else f"$PATH:{tmp_path}"
    p = subprocess.run(
        ["bash", "-c", f'source scripts/env.sh && PATH="{path}" ros2 run walker_ros no_such_exe'],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert p.returncode == 1 and "sim_node" in p.stderr, p.stdout + p.stderr
