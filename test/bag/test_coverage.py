"""walker_bag info holds each node's per-step topics against the mid-stances: a bag that lacks a
node's output for steps it should have is INCOMPLETE (status 5), not "complete" (#22: a passive
run's bag without /walker/gait_reference for steps 0-16 of 1,001 mid-stances)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import ROOT

from walker_ros import exit_codes
from walker_ros.bag.coverage import coverage_problems, ranges

MIDS = 1001  # mid-stances 0 .. 1000


def write_run_bag(bag, skip: dict[str, set[int]], fall_at: int | None = None) -> None:
    """The per-step messages of a passive run of MIDS mid-stances, as the sim, the estimator and
    the supervisor publish them (their parameters recorded), less the steps in ``skip``."""
    from rclpy.serialization import serialize_message
    from walker_msgs.msg import Fall, FootStrike, GaitReference, MidStance, SlopeEstimate, Terrain

    from walker_ros.bag.metadata import qos_dict
    from walker_ros.bag.writer import BagWriter

    last = MIDS - 1 if fall_at is None else fall_at
    w = BagWriter(bag)
    q = [qos_dict("reliable", "transient_local", 10)]
    per_mid = {
        "/walker/mid_stance": MidStance,
        "/walker/terrain": Terrain,
        "/walker/gait_reference": GaitReference,
    }
    per_step = {"/walker/foot_strike": FootStrike, "/walker/slope_estimate": SlopeEstimate}
    for topic, cls in [*per_mid.items(), *per_step.items(), ("/walker/fall", Fall)]:
        w.add_topic(topic, f"walker_msgs/msg/{cls.__name__}", q)
    for node in ("sim", "slope_estimator", "gait_supervisor", "recorder"):
        w.add_metadata(f"parameters:/walker/{node}", {"use_sim_time": "True"})
    t = 1
    w.write("/walker/slope_estimate", t, serialize_message(SlopeEstimate(step=-1)))  # the prior
    for k in range(last + 1):
        todo = [*per_mid.items()]
        if k < last:
            todo += per_step.items()
        for topic, cls in todo:
            if k not in skip.get(topic, set()):
                t += 1
                w.write(topic, t, serialize_message(cls(step=k)))
    if fall_at is not None:
        w.write("/walker/fall", t + 1, serialize_message(Fall(step=fall_at, reason="flight")))
    w.close()


def info(bag) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "walker_ros.cli.bag", "info", str(bag)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )


def test_a_bag_without_the_first_17_references_is_incomplete(tmp_path):
    write_run_bag(tmp_path / "bag", {"/walker/gait_reference": set(range(17))})
    p = info(tmp_path / "bag")
    assert p.returncode == exit_codes.DATA_DAMAGED, p.stdout + p.stderr
    head = p.stdout.splitlines()[0]
    assert "INCOMPLETE" in head and "complete," not in head, p.stdout
    lines = [ln for ln in p.stdout.splitlines() if "problem:" in ln]
    assert lines == [
        "  problem: /walker/gait_reference (/walker/gait_supervisor) lacks 17 of the 1001 "
        "mid-stances it should have: 0-16"
    ], p.stdout


def test_every_step_held_is_complete(tmp_path):
    write_run_bag(tmp_path / "bag", {})
    p = info(tmp_path / "bag")
    assert p.returncode == exit_codes.OK, p.stdout + p.stderr
    assert "complete, every CRC checks" in p.stdout.splitlines()[0], p.stdout


def test_a_fallen_run_owes_no_strike_for_the_step_it_fell_in(tmp_path):
    write_run_bag(tmp_path / "bag", {}, fall_at=40)
    p = info(tmp_path / "bag")
    assert p.returncode == exit_codes.OK, p.stdout + p.stderr


def test_a_missing_strike_and_estimate_in_the_middle_are_named(tmp_path):
    write_run_bag(
        tmp_path / "bag",
        {"/walker/foot_strike": {500}, "/walker/slope_estimate": {500, 501, 502, 900}},
    )
    p = info(tmp_path / "bag")
    assert p.returncode == exit_codes.DATA_DAMAGED, p.stdout + p.stderr
    assert "/walker/foot_strike (/walker/sim) lacks 1 of the 1000 steps" in p.stdout
    assert "/walker/slope_estimate (/walker/slope_estimator) lacks 4 of the 1000 steps it " \
        "should have: 500-502, 900" in p.stdout  # fmt: skip


@pytest.mark.parametrize(
    ("nodes", "expect_problem"), [({"sim", "gait_supervisor"}, True), ({"sim"}, False)]
)
def test_a_topic_with_no_message_at_all_counts_when_its_node_ran(nodes, expect_problem):
    steps = {
        "/walker/mid_stance": {0, 1, 2},
        "/walker/terrain": {0, 1, 2},
        "/walker/foot_strike": {0, 1},
    }
    problems = coverage_problems(steps, nodes)
    assert bool(problems) is expect_problem, problems
    if expect_problem:
        assert problems == [
            "/walker/gait_reference (/walker/gait_supervisor) lacks 3 of the 3 mid-stances it "
            "should have: 0-2"
        ]


def test_missing_mid_stances_are_named_too():
    problems = coverage_problems({"/walker/mid_stance": {0, 1, 5}}, set())
    assert problems == [
        "/walker/mid_stance (/walker/sim) lacks 3 of the 6 mid-stances it should have: 2-4"
    ]


def test_ranges():
    assert ranges([]) == ""
    assert ranges([3, 0, 1, 2, 7, 9, 10]) == "0-3, 7, 9-10"
