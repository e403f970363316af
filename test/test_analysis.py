"""Issue 5: analysis of recorded runs. The same steps.csv from a stack bag and from walker_sim, a
cut bag analysed up to the cut, and figures that are not empty."""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import time

import numpy as np
import pytest
from conftest import PYTHON, ROOT
from stack_helpers import run_stack, run_walker_sim

SCENARIO = ROOT / "config" / "scenarios" / "paper_2_changing_slope.yaml"
STEPS = 11


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("analysis")
    res = run_stack(d / "bag", SCENARIO, STEPS)
    assert res.returncode == 0, res.stdout + res.stderr
    run_walker_sim(d / "sim", SCENARIO, STEPS)
    return d


def analyze(src, out, *extra) -> subprocess.CompletedProcess:
    res = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.analyze", str(src), "--out", str(out), *extra],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return res


def rows(path):
    return list(csv.DictReader((path / "steps.csv").open()))


def test_bag_and_walker_sim_give_the_same_table(runs):
    analyze(runs / "bag", runs / "a_bag", "--no-gif")
    analyze(runs / "sim", runs / "a_sim", "--no-gif")
    a, b = rows(runs / "a_bag"), rows(runs / "a_sim")
    assert len(a) == len(b) == STEPS + 1
    assert list(a[0]) == list(b[0])
    for ra, rb in zip(a, b, strict=True):
        for key in ra:
            x, y = ra[key], rb[key]
            try:
                fx, fy = float(x), float(y)
            except ValueError:
                assert x == y, key
                continue
            assert (np.isnan(fx) and np.isnan(fy)) or abs(fx - fy) <= 1e-9, (ra["step"], key)
    # and both equal walker_sim's own file
    assert rows(runs / "sim") == b


def test_a_cut_bag_is_analysed_up_to_the_cut(runs, tmp_path):
    bag = tmp_path / "cut"
    shutil.copytree(runs / "bag", bag)
    mcap = next(bag.glob("*.mcap"))
    os.truncate(mcap, mcap.stat().st_size // 2)
    res = analyze(bag, tmp_path / "out", "--no-gif")
    assert "incomplete" in res.stderr
    cut = rows(tmp_path / "out")
    full = rows(runs / "sim")
    assert 2 <= len(cut) < len(full)
    for rc, rf in zip(cut[:-1], full, strict=False):  # every step before the cut is intact
        assert float(rc["theta_dot_mid"]) == float(rf["theta_dot_mid"])
    assert "Warning" in (tmp_path / "out" / "report.md").read_text()


def _image_has_content(path) -> None:
    from PIL import Image

    img = np.asarray(Image.open(path).convert("L"), dtype=float)
    assert img.shape[0] > 200 and img.shape[1] > 200
    dark = np.mean(img < 128)  # lines, text and markers
    assert 0.005 < dark < 0.6, (path, dark)
    assert img.std() > 10, path


def test_figures_and_report_have_content(runs):
    out = runs / "a_full"
    analyze(runs / "bag", out)
    for name in ("velocity.png", "steps.png", "clearance.png", "energy.png", "walk.png"):
        _image_has_content(out / name)
    from PIL import Image

    gif = Image.open(out / "walk.gif")
    assert gif.n_frames > 20
    frames = []
    for i in (0, gif.n_frames // 2):
        gif.seek(i)
        frames.append(np.asarray(gif.convert("L"), dtype=float))
    assert np.abs(frames[0] - frames[1]).mean() > 0.5  # the walker moves
    report = (out / "report.md").read_text()
    assert "![" in report and "cost of transport" in report


def test_replay_republishes_the_bag_with_its_timing(runs, ros_graph):
    from rosgraph_msgs.msg import Clock
    from stack_helpers import read_topics
    from walker_msgs.msg import MidStance

    from walker_ros.ros import qos

    got: list = []
    clocks: list = []
    ros_graph.node.create_subscription(MidStance, "/walker/mid_stance", got.append, qos.EVENTS)
    ros_graph.node.create_subscription(
        Clock, "/clock", lambda m: clocks.append((time.monotonic(), m)), qos.CLOCK
    )
    recorded = read_topics(runs / "bag")["/walker/mid_stance"]
    proc = subprocess.Popen(
        [
            PYTHON,
            "-m",
            "walker_ros.cli.replay",
            str(runs / "bag"),
            "--timing",
            "sim",
            "--rate",
            "8",
            "--topics",
            "/walker/mid_stance",
            "/clock",
            "--wait-subscribers",
            "20",
            "--quiet",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        ros_graph.spin_until(lambda: len(got) >= len(recorded), 120, "the replayed mid-stances")
        ros_graph.spin_until(lambda: proc.poll() is not None, 60, "walker_replay to finish")
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, proc.stdout.read()
    assert [(m.step, m.theta_dot_true) for m in got] == [
        (m.step, m.theta_dot_true) for m in recorded
    ]
    assert len(clocks) > 100
    # paced by sim time at 8x: the wall span of the replay is the sim span / 8 (loosely)
    sim_span = (clocks[-1][1].clock.sec + clocks[-1][1].clock.nanosec * 1e-9) - (
        clocks[0][1].clock.sec + clocks[0][1].clock.nanosec * 1e-9
    )
    wall_span = clocks[-1][0] - clocks[0][0]
    assert 0.7 * sim_span / 8 < wall_span < 2.0 * sim_span / 8 + 1.0


def test_re_sent_joint_states_are_counted_once():
    """sim_node re-sends the joint state it waits on when a controller restarts; the tick table
    keeps the first copy, and each tick keeps the torque of the tick that followed it."""
    from walker_ros.analysis.run_data import _ticks_from_joint_states

    rate = 200.0
    ns = [round(k * 1e9 / rate) for k in range(4)]
    rows = [(t, 0.1 * k, -0.3, 0.2, -0.1, 0.5 * k) for k, t in enumerate(ns)]
    with_dup = [*rows[:3], rows[2], *rows[3:]]
    a = _ticks_from_joint_states(rows, rate, 1.0, 9.81)
    b = _ticks_from_joint_states(with_dup, rate, 1.0, 9.81)
    assert b.tick.tolist() == [0.0, 1.0, 2.0, 3.0]
    for field in ("tick", "time", "theta", "theta_dot", "phi", "phi_dot", "tau"):
        assert np.array_equal(getattr(a, field), getattr(b, field))
