"""walker_stack_params: the overlay's strings are quoted, so rcl's parameter parser (the one the
nodes use) reads --bag 1e3 as the text '1e3', not the float 1000.0."""

from __future__ import annotations

import subprocess
import sys

from conftest import ROOT


def test_a_bag_named_like_a_number_stays_a_string(tmp_path):
    import rclpy
    from rclpy.node import Node

    out = tmp_path / "overlay.yaml"
    scn = ROOT / "config/scenarios/paper_1_push.yaml"
    p = subprocess.run(
        [sys.executable, "-m", "walker_ros.cli.stack_params", "--scenario", str(scn),
         "--bag", "1e3", "--out", str(out)],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    ctx = rclpy.Context()
    rclpy.init(args=["test", "--ros-args", "--params-file", str(out)], context=ctx)
    try:
        node = Node(
            "recorder",
            namespace="walker",
            context=ctx,
            automatically_declare_parameters_from_overrides=True,
        )
        assert node.get_parameter("bag_path").value == "1e3"
        assert node.get_parameter("scenario").value == str(scn)
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def test_a_scenario_over_the_step_cap_is_refused_before_anything_starts(tmp_path):
    """steps: 100000000 passed validation and failed in the stack after the bag was created."""
    scn = tmp_path / "long.yaml"
    scn.write_text("steps: 100000000\n")
    p = subprocess.run(
        [str(ROOT / "scripts" / "walker_stack.sh"), "--scenario", str(scn),
         "--bag", str(tmp_path / "bag")],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert p.returncode == 2 and "'steps'" in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["long.yaml"]  # no bag, no logs


def test_a_5001_digit_step_count_or_a_repeated_key_is_one_line_and_status_2(tmp_path):
    """The issue: walker_sim exited 1 and the launcher printed a traceback (Exceeds the limit
    (4300 digits)); a scenario with steps 5 then steps 20 walked 20 steps."""
    for name, text in (("big", "steps: " + "1" * 5001 + "\n"), ("dup", "steps: 5\nsteps: 20\n")):
        scn = tmp_path / f"{name}.yaml"
        scn.write_text(text)
        for argv in (
            ["walker_ros.cli.stack_params", "--scenario", scn, "--bag", tmp_path / "b",
             "--out", tmp_path / "o.yaml"],
            ["walker_ros.cli.sim", "--scenario", scn, "--out", tmp_path / "out", "--quiet"],
        ):  # fmt: skip
            p = subprocess.run(
                [sys.executable, "-m", *map(str, argv)],
                capture_output=True, text=True, cwd=ROOT, timeout=120,
            )  # fmt: skip
            assert p.returncode == 2, p.stdout + p.stderr
            lines = p.stderr.strip().splitlines()
            assert len(lines) == 1 and ("5001 digits" in lines[0] or "given twice" in lines[0])
            assert not (tmp_path / "o.yaml").exists() and not (tmp_path / "out").exists()


def test_the_overlay_hands_every_node_its_scenario_values(tmp_path):
    """The scenario is resolved once, by the launcher: each node's section holds every value its
    table takes from the scenario (``ParamSpec.from_scenario``), --lambda included."""
    from walker_ros.cli.stack_params import overlay
    from walker_ros.core.sim.scenario import load_scenario
    from walker_ros.ros import node_params

    scn_file = ROOT / "config/scenarios/paper_1_push.yaml"
    scn = load_scenario(scn_file)
    data, _ = overlay(scn_file, "bag", None, None, lambda_=0.3)
    wanted = 0
    for node, table in node_params.TABLES.items():
        given = data.get(f"/**/{node}", {}).get("ros__parameters", {})
        for s in table:
            if s.from_scenario is not None:
                expected = 0.3 if s.name == "lambda" else s.from_scenario(scn)
                assert given.get(s.name) == expected, (node, s.name)
                wanted += 1
    assert wanted >= 5
    assert data["/**/gait_supervisor"]["ros__parameters"]["reference_mode"] == scn.reference


def test_a_node_given_its_scenario_values_does_not_read_the_scenario():
    import pytest
    import rclpy

    from walker_ros.ros.nodes.dclf_controller_node import DclfControllerNode
    from walker_ros.ros.params import ConfigError

    missing = ["-p", "scenario:=/nonexistent/scenario.yaml"]
    given = ["-p", "lambda:=0.4", "-p", "regime_from_reference:=false"]
    rclpy.init()
    try:
        node = DclfControllerNode(cli_args=["--ros-args", *missing, *given])
        assert node.scenario is None and node.params.lambda_ == 0.4
        node.destroy_node()
        with pytest.raises(ConfigError, match="no such file"):  # one value not given: it reads
            DclfControllerNode(cli_args=["--ros-args", *missing, *given[:2]])
    finally:
        rclpy.shutdown()
