"""Every file a walker tool is given is checked to be a regular file before it is read
(``walker_ros.core.sim.input_files``): a FIFO used to make walker_sim hang for ever (``open``
blocks until a writer comes). Each tool that reads a file the user names - a scenario, a bag or
its MCAP file, a run directory's files, a launcher run's domain file - gets a FIFO (and a
directory or a device where a file is expected) and must answer at once in one line, status 2."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import ROOT

from walker_ros import exit_codes


def _fifo(path):
    os.mkfifo(path)
    return path


def _sim_dir(tmp_path):
    d = tmp_path / "run"
    d.mkdir()
    (d / "summary.json").write_text("{}")
    _fifo(d / "steps.csv")
    return d


def _run_logs(tmp_path):
    (tmp_path / "bag.logs").mkdir()
    _fifo(tmp_path / "bag.logs" / "ros_domain_id")
    return tmp_path / "bag"


def _bag_with_fifo_mcap(tmp_path):
    (tmp_path / "bag").mkdir()
    _fifo(tmp_path / "bag" / "bag_0.mcap")
    return tmp_path / "bag"


CASES = {
    "walker_sim scenario FIFO": lambda t: ["walker_ros.cli.sim", "--scenario", _fifo(t / "s.yaml"),
                                           "--out", t / "out"],
    "walker_sim scenario directory": lambda t: ["walker_ros.cli.sim", "--scenario", t,
                                                "--out", t / "out"],
    "walker_sim scenario device": lambda t: ["walker_ros.cli.sim", "--scenario", "/dev/zero",
                                             "--out", t / "out"],
    "walker_stack_params scenario FIFO": lambda t: ["walker_ros.cli.stack_params", "--scenario",
                                                    _fifo(t / "s.yaml"), "--bag", t / "b",
                                                    "--out", t / "o.yaml"],
    "walker_bag info FIFO": lambda t: ["walker_ros.cli.bag", "info", _fifo(t / "x.mcap")],
    "walker_bag repair FIFO": lambda t: ["walker_ros.cli.bag", "repair", _fifo(t / "x.mcap")],
    "walker_bag info bag of a FIFO": lambda t: ["walker_ros.cli.bag", "info",
                                                _bag_with_fifo_mcap(t)],
    "walker_analyze FIFO": lambda t: ["walker_ros.cli.analyze", _fifo(t / "x.mcap"),
                                      "--out", t / "out", "--no-gif", "--quiet"],
    "walker_analyze run dir with a FIFO": lambda t: ["walker_ros.cli.analyze", _sim_dir(t),
                                                     "--out", t / "out", "--no-gif", "--quiet"],
    "walker_replay FIFO": lambda t: ["walker_ros.cli.replay", _fifo(t / "x.mcap"), "--domain", "0"],
    "walker_push --run with a FIFO domain file": lambda t: ["walker_ros.cli.push", "--impulse",
                                                            "0.01", "--run", _run_logs(t)],
    "walker_param --run with a FIFO domain file": lambda t: ["walker_ros.cli.param", "list",
                                                             "/walker/sim", "--run", _run_logs(t)],
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_file_that_is_not_regular_is_refused_at_once_in_one_line(case, tmp_path):
    argv = [str(a) for a in CASES[case](tmp_path)]
    p = subprocess.run(
        [sys.executable, "-m", *argv], capture_output=True, text=True, cwd=ROOT, timeout=90
    )  # a hang is a TimeoutExpired: the test fails
    assert p.returncode == exit_codes.BAD_INPUT, p.stdout + p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert "not a regular file" in lines[0], lines[0]
    assert not (tmp_path / "out").exists()  # nothing was written
