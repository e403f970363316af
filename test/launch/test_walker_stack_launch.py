"""launch/walker_stack.launch.py and scripts/walker_stack.sh start the same nodes with the same
parameter files, from the one table (``stack_params.STACK_NODES``).

ros2 launch is not on PyPI, so the launch file cannot be run here: it is imported with stand-ins
for the ``launch`` and ``launch_ros`` classes it uses, which record what it builds, and that is
compared with the command lines the launcher script prints (``--print-commands``)."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest
import yaml
from conftest import ROOT

from walker_ros.cli.stack_params import STACK_NODES, nodes_for

LAUNCH_FILE = ROOT / "launch" / "walker_stack.launch.py"


class _Recorded:
    def __init__(self, *args, **kwargs) -> None:
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: dict) -> str:
        return context[self.name]


def _stub_modules(monkeypatch) -> None:
    mods = {
        "launch": {"LaunchDescription": _Recorded},
        "launch.actions": {
            n: type(n, (_Recorded,), {})
            for n in (
                "DeclareLaunchArgument",
                "EmitEvent",
                "OpaqueFunction",
                "RegisterEventHandler",
            )
        },
        "launch.event_handlers": {"OnProcessExit": type("OnProcessExit", (_Recorded,), {})},
        "launch.events": {"Shutdown": type("Shutdown", (_Recorded,), {})},
        "launch.substitutions": {"LaunchConfiguration": _LaunchConfiguration},
        "launch_ros": {},
        "launch_ros.actions": {"Node": type("Node", (_Recorded,), {})},
    }
    for name, attrs in mods.items():
        m = types.ModuleType(name)
        for k, v in attrs.items():
            setattr(m, k, v)
        monkeypatch.setitem(sys.modules, name, m)


def _launch_nodes(monkeypatch, context: dict) -> list[_Recorded]:
    _stub_modules(monkeypatch)
    spec = importlib.util.spec_from_file_location("walker_stack_launch", LAUNCH_FILE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    desc = mod.generate_launch_description()
    declared = {a.args[0] for a in desc.args[0] if type(a).__name__ == "DeclareLaunchArgument"}
    assert declared == {"scenario", "bag", "mode", "lambda", "steps"}
    opaque = next(a for a in desc.args[0] if type(a).__name__ == "OpaqueFunction")
    actions = opaque.kwargs["function"](context)
    handlers = [a for a in actions if type(a).__name__ == "RegisterEventHandler"]
    assert len(handlers) == 1  # the run ends when the simulator exits
    return [a for a in actions if type(a).__name__ == "Node"]


def _script_commands(scenario: Path, bag: Path, *extra: str) -> dict[str, list[str]]:
    res = subprocess.run(
        [str(ROOT / "scripts" / "walker_stack.sh"), "--scenario", str(scenario), "--bag",
         str(bag), "--print-commands", *extra],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    out = {}
    for line in res.stdout.splitlines():
        name, cmd = line.split(": ", 1)
        out[name] = cmd.split()
    return out


def test_the_table_names_every_executable_and_parameter_file():
    from ament_index_python.packages import get_package_prefix

    prefix = Path(get_package_prefix("walker_ros"))
    assert STACK_NODES[0].name == "recorder" and STACK_NODES[-1].name == "sim"
    for n in STACK_NODES:
        assert (prefix / "lib" / "walker_ros" / n.executable).is_file(), n
        assert (ROOT / "config" / n.params_file).is_file(), n
        assert (prefix / "share" / "walker_ros" / "config" / n.params_file).is_file(), n
    assert (prefix / "share" / "walker_ros" / "launch" / LAUNCH_FILE.name).is_file()
    assert {n.name for n in nodes_for("passive")} == {
        "recorder", "slope_estimator", "gait_supervisor", "sim"
    }  # fmt: skip


@pytest.mark.parametrize(
    ("scenario", "control"), [("paper_1_push", "dclf"), ("paper_1_push", "passive")]
)
def test_launch_file_and_launcher_script_start_the_same_stack(
    monkeypatch, tmp_path, scenario, control
):
    scn = tmp_path / f"{scenario}.yaml"
    text = (ROOT / "config" / "scenarios" / f"{scenario}.yaml").read_text()
    if control == "passive":  # the scenario's own 'control' line says so (a key given twice is
        # refused)
        text = re.sub(r"(?m)^control:.*$", "control: passive", text)
        assert "control: passive" in text
    scn.write_text(text)
    bag_a, bag_b = tmp_path / "a" / "bag", tmp_path / "b" / "bag"
    bag_b.parent.mkdir()
    nodes = _launch_nodes(
        monkeypatch,
        {"scenario": str(scn), "bag": str(bag_a), "mode": "realtime", "lambda": "0.3",
         "steps": "7"},
    )  # fmt: skip
    script = _script_commands(scn, bag_b, "--mode", "realtime", "--lambda", "0.3", "--steps", "7")
    assert [n.kwargs["name"] for n in nodes] == list(script) == [n.name for n in nodes_for(control)]
    for node in nodes:
        kw = node.kwargs
        cmd = script[kw["name"]]
        assert cmd[:4] == ["ros2", "run", "walker_ros", kw["executable"]]
        assert kw["package"] == "walker_ros" and kw["namespace"] == "walker"
        files = [cmd[i + 1] for i, a in enumerate(cmd) if a == "--params-file"]
        assert [Path(f).name for f in kw["parameters"]] == [Path(f).name for f in files]
        assert kw["parameters"][:2] == files[:2]  # the same installed config files
    # the same overlay, but for the bag path each was given
    made = [
        yaml.safe_load(Path(p).read_text())
        for p in (nodes[0].kwargs["parameters"][2], str(bag_b) + ".logs/scenario_params.yaml")
    ]
    for m, bag in zip(made, (bag_a, bag_b), strict=True):
        assert Path(m["/**/recorder"]["ros__parameters"].pop("bag_path")).resolve() == bag
    assert made[0] == made[1]
    assert made[0]["/**/dclf_controller"]["ros__parameters"]["lambda"] == 0.3
    assert made[0]["/**/sim"]["ros__parameters"] == {"steps": 7, "mode": "realtime"}
