"""What a node's process imports before it starts: scipy.optimize (~0.35 s, a fifth of a node's
start on this machine) only where the node solves with it, and then at its start (``COMPILED``),
not at its first message; numba (~0.4 s, ~60 MB) not in the launcher, which only reads the
scenario, nor in the nodes that run no compiled code (the recorder, the slope estimator)."""

from __future__ import annotations

import subprocess

import pytest
from conftest import PYTHON, ROOT

from walker_ros.cli.stack_params import STACK_NODES

NODES = [n.executable for n in STACK_NODES]  # the launcher's one table (module = executable)


def _imports_optimize(statement: str, module: str = "scipy.optimize") -> bool:
    code = f"import sys\n{statement}\nprint({module!r} in sys.modules)"
    res = subprocess.run(
        [PYTHON, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0, res.stderr
    return res.stdout.strip() == "True"


@pytest.mark.parametrize(
    "module",
    [f"walker_ros.ros.nodes.{n}" for n in NODES]
    + [
        "walker_ros.cli.stack",
        "walker_ros.core.sim.scenario",
    ],
)
def test_importing_a_node_or_the_launcher_does_not_import_scipy_optimize(module):
    assert not _imports_optimize(f"import {module}")


@pytest.mark.parametrize(
    ("node", "cls"),
    [
        ("dclf_controller_node", "DclfControllerNode"),
        ("gait_supervisor_node", "GaitSupervisorNode"),
    ],
)
def test_a_node_that_solves_with_scipy_optimize_imports_it_at_its_start(node, cls):
    # The nodes whose callbacks reach dclf's solver or the nominal gait list a module that
    # imports it in COMPILED: their prepare() runs before the node says ready.
    statement = (
        "import importlib\n"
        f"from walker_ros.ros.nodes import {node} as m\n"
        f"[importlib.import_module(x).prepare() for x in m.{cls}.COMPILED]"
    )
    assert _imports_optimize(statement)


@pytest.mark.parametrize(
    "module",
    [
        "walker_ros.cli.stack",
        "walker_ros.core.sim.scenario",
        "walker_ros.ros.nodes.recorder_node",
        "walker_ros.ros.nodes.slope_estimator_node",
    ],
)
def test_the_launcher_and_the_nodes_without_compiled_code_do_not_import_numba(module):
    # the supervisor's continued branch (compiled) is imported where a reference is looked up;
    # the parameter tables every node reads are in modules without compiled code
    # (swing_params, protocol_params)
    assert not _imports_optimize(f"import {module}", "numba")
