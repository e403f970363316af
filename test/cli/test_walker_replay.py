"""walker_replay publishes a bag again with its recorded timing."""

from __future__ import annotations

import os
import subprocess
import time

import pytest
from conftest import PYTHON, ROOT
from inproc_stack import record_bag
from stack_helpers import run_walker_sim

SCENARIO = ROOT / "config" / "scenarios" / "paper_2_changing_slope.yaml"

STEPS = 11


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("analysis")
    record_bag(d, SCENARIO, STEPS)  # in process: the bag a launcher run records
    run_walker_sim(d / "sim", SCENARIO, STEPS)
    return d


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
            "--domain",  # told to publish where this test listens (by default: its own)
            os.environ["ROS_DOMAIN_ID"],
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
