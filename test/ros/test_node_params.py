"""One declaration per parameter (``walker_ros/core/declared.py``): a node parameter that is a field
of a core dataclass takes its default, range, unit and description from that field; no node table,
shipped parameters file or module states them a second time; lambda's range and default are typed
in ``DclfParams.lambda_`` only, and every reader of lambda refuses the same values."""

from __future__ import annotations

import io
import re
import subprocess
import tokenize
from pathlib import Path

import pytest
import yaml
from conftest import PYTHON, ROOT

from walker_ros import exit_codes
from walker_ros.core.control.dclf import LAMBDA, DclfParams
from walker_ros.core.control.gait_supervisor import SupervisorParams
from walker_ros.core.control.slope_estimator import SlopeEstimatorParams
from walker_ros.core.control.swing_control import SwingControlParams
from walker_ros.core.declared import declaration, declarations
from walker_ros.core.sim.lockstep import ProtocolParams
from walker_ros.ros import node_params, params

#: the core dataclasses whose fields nodes expose as parameters
CORE = (DclfParams, SupervisorParams, SlopeEstimatorParams, SwingControlParams, ProtocolParams)

TABLES = {
    "sim": node_params.SIM,
    "swing_controller": node_params.SWING_CONTROLLER,
    "dclf_controller": node_params.DCLF_CONTROLLER,
    "gait_supervisor": node_params.GAIT_SUPERVISOR,
    "slope_estimator": node_params.SLOPE_ESTIMATOR,
    "recorder": node_params.RECORDER,
    "shared": (*params.SHARED, params.EXIT_ON_RUN_END),
}
ALL_SPECS = [(node, s) for node, table in TABLES.items() for s in table]

#: node parameters named like a core field that are not that field (the node's value means
#: something else), with why
NOT_THE_CORE_FIELD = {
    "measurement_variance": "0 selects measurement_variance_for(sensor_noise_std_rad)",
    "theta_dot_ref_fixed": "0 selects the passive gait of the start slope (the core's nan)",
    "recorder_lag_ticks": "the core's 0 (no recorder in-process) is not the stack's pacing",
}


def _core_declarations():
    return [d for cls in CORE for d in declarations(cls).values()]


def test_every_linked_parameter_is_its_core_declaration():
    linked = [(node, s) for node, s in ALL_SPECS if s.core is not None]
    assert len(linked) >= 25, len(linked)  # the check covers the tables, not an empty list
    for node, s in linked:
        d = s.core
        what = f"{node}: {s.name} ({d.owner}.{d.field})"
        assert s.default == d.default and type(s.default) is type(d.default), what
        assert s.range == d.range and s.choices == d.choices, what
        assert s.description == d.description and s.unit == d.unit, what
        # ... and the declaration is the core's own, not one built beside it
        owner = next(c for c in CORE if c.__name__ == d.owner)
        assert declaration(owner, d.field) == d, what


def test_lambda_is_the_dclf_field():
    spec = next(s for s in node_params.DCLF_CONTROLLER if s.name == "lambda")
    assert spec.core == declaration(DclfParams, "lambda_") == LAMBDA
    assert spec.range == LAMBDA.range and spec.default == LAMBDA.default
    assert spec.dynamic  # may be changed while running (the range is the descriptor's)
    d = spec.descriptor().floating_point_range[0]
    assert (d.from_value, d.to_value) == LAMBDA.range


def test_no_node_parameter_restates_a_core_field():
    """A parameter not built with ``ParamSpec.of`` must not be a core field under its own name,
    nor copy a core field's default and range under another one."""
    core = _core_declarations()
    field_names = {d.field for d in core} | {s.name for _, s in ALL_SPECS if s.core is not None}
    for node, s in ALL_SPECS:
        if s.core is not None:
            continue
        if s.name in field_names:
            assert s.name in NOT_THE_CORE_FIELD, f"{node}: {s.name} restates a core field"
        for d in core:
            if d.range is not None and (s.default, s.range) == (d.default, d.range):
                pytest.fail(f"{node}: {s.name} copies {d.owner}.{d.field}'s default and range")


def test_a_shared_quantity_has_one_declaration():
    """The flat-slope threshold (law, supervisor, the sim's reset) and the push-off limit (law,
    sim) are declared on DclfParams and shared, not declared again."""
    for cls, name in [
        (SupervisorParams, "flat_slope_threshold_rad"),
        (ProtocolParams, "flat_slope_threshold_rad"),
        (ProtocolParams, "push_off_max"),
    ]:
        shared = declaration(cls, name)
        assert (shared.owner, shared.field) == ("DclfParams", name)  # not its own declaration
        assert shared == declaration(DclfParams, name)


def test_shipped_parameters_files_do_not_copy_declared_defaults():
    """config/*.yaml set a core-declared parameter only to a value other than its declaration's
    (a copy of the default would be a second place to change it)."""
    by_name = {s.name: s for _, s in ALL_SPECS if s.core is not None}
    checked = 0
    for path in sorted((ROOT / "config").glob("*.yaml")):
        for section in (yaml.safe_load(path.read_text()) or {}).values():
            for name, value in ((section or {}).get("ros__parameters") or {}).items():
                checked += 1
                spec = by_name.get(name)
                if spec is not None:
                    assert value != spec.default, f"{path.name}: {name} copies the declaration"
    assert checked > 10


# -- every reader of lambda refuses the same values -------------------------------------------
OUTSIDE = [LAMBDA.range[0] / 2, (1 + LAMBDA.range[1]) / 2, 0.0, 1.0]


@pytest.mark.parametrize("value", OUTSIDE)
def test_every_lambda_reader_refuses_outside_the_declared_range(value, tmp_path):
    import numpy as np

    from walker_ros.cli import stack_params
    from walker_ros.core.sim import batch
    from walker_ros.core.sim.scenario import ScenarioError, parse_scenario

    spec = next(s for s in node_params.DCLF_CONTROLLER if s.name == "lambda")
    with pytest.raises(params.ConfigError, match=r"'lambda'.*0\.001 \.\. 0\.999"):
        spec.check(value)
    with pytest.raises(ValueError, match=r"lambda_: expected 0\.001 \.\. 0\.999"):
        DclfParams(lambda_=value)
    with pytest.raises(ScenarioError, match=r"'lambda'.*0\.001 \.\. 0\.999"):
        parse_scenario({"steps": 1, "lambda": value})
    with pytest.raises(ValueError, match="lambda must be in"):
        batch.walk_downhill(np.array([-0.06]), -0.06, -0.4, 0.009, value, 1)
    with pytest.raises(SystemExit):
        stack_params.build_parser().parse_args(["--lambda", repr(value)])


def test_every_lambda_reader_takes_the_declared_bounds():
    from walker_ros.cli import stack_params
    from walker_ros.core.sim.scenario import parse_scenario

    spec = next(s for s in node_params.DCLF_CONTROLLER if s.name == "lambda")
    for value in LAMBDA.range:
        assert spec.check(value) == value
        assert DclfParams(lambda_=value).lambda_ == value
        assert parse_scenario({"steps": 1, "lambda": value}).lambda_ == value
        assert stack_params.build_parser().parse_args(["--lambda", repr(value)]).lambda_ == value
    assert parse_scenario({"steps": 1}).lambda_ == LAMBDA.default


def test_a_bad_lambda_stops_the_node_naming_the_parameter_and_the_range():
    out = subprocess.run(
        [
            PYTHON,
            "-m",
            "walker_ros.ros.nodes.dclf_controller_node",
            "--ros-args",
            "-p",
            "lambda:=0.9995",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == exit_codes.BAD_INPUT, out.stderr
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert "'lambda' = 0.9995" in lines[0] and "0.001 .. 0.999" in lines[0], lines[0]


# -- no module types lambda's range or default -------------------------------------------------
HOME = ROOT / "walker_ros/core/control/dclf.py"
SOURCES = ["walker_ros/**/*.py", "scripts/*.py", "launch/*.py"]
#: lambda's default or range written out in code (strings and comments are not code: a label
#: "lambda = 0.5" naming the paper's value is text)
TYPED = [
    re.compile(r"lambda\w*\s*(?::\s*float\s*)?=\s*0?\.50*\b", re.I),  # a default or keyword
    re.compile(r"['\"]lambda['\"]\s*[:,]\s*0?\.50*\b"),  # {"lambda": 0.5}, get("lambda", 0.5)
    re.compile(r"0?\.0010*\s*,\s*0?\.9990*\b"),  # the range
    re.compile(r"\blam\w*\s*[<>]=?\s*[01](\.0*)?\b", re.I),  # 0 < lambda, lambda < 1
    re.compile(r"\b[01](\.0*)?\s*<=?\s*(self\.|p\.|params\.)?lam\w*", re.I),
    # an argument type of the open interval (0, 1): float_in(0.0, 1.0, ...), grid_in(...)
    re.compile(r"(float|grid)_in\(\s*0(\.0*)?\s*,\s*1(\.0*)?\s*,\s*lo_open=True,\s*hi_open=True"),
]


def _code(text: str) -> str:
    """``text`` without comments and with every string emptied but the name 'lambda'."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.COMMENT:
            continue
        if tok.type == tokenize.STRING and tok.string.strip("'\"") != "lambda":
            tok = tok._replace(string='""')
        out.append(tok)
    return tokenize.untokenize(out)


def typed_lambda(text: str) -> list[str]:
    code = _code(text)
    return [m.group(0) for rx in TYPED for m in rx.finditer(code)]


def test_the_lambda_scan_finds_what_it_looks_for():
    """The scan can fail: each way of typing lambda's default or range is found, text is not."""
    for line in (
        "def f(lambda_: float = 0.5): pass\n",
        "x = g(lambda_=0.5)\n",
        "LAMBDA_DEFAULT = 0.5\n",
        'd = {"lambda": 0.5}\n',
        'v = data.get("lambda", 0.5)\n',
        "R = (0.001, 0.999)\n",
        "ok = 0.0 < lam < 1.0\n",
        "ok = 0 < self.lambda_ < 1\n",
        "t = float_in(0.0, 1.0, lo_open=True, hi_open=True)\n",
        "g = grid_in(0.0, 1.0, lo_open=True, hi_open=True)\n",
    ):
        assert typed_lambda(line), line
    for line in (
        'label = r"$\\lambda = 0.5$"  # the paper\'s\n',
        "LAMBDAS = (0.2, 0.5, 0.7)\n",
        "x = LAMBDA.default\n",
        '"""lambda: 0.5 in a docstring"""\n',
    ):
        assert not typed_lambda(line), line


def test_no_module_but_the_home_types_lambdas_range_or_default():
    files = sorted({p for pattern in SOURCES for p in ROOT.glob(pattern)} - {HOME})
    assert len(files) > 50
    found = {str(p.relative_to(ROOT)): typed_lambda(p.read_text()) for p in files}
    found = {k: v for k, v in found.items() if v}
    assert not found, f"lambda's default or range typed outside {HOME.name}: {found}"
    assert typed_lambda(HOME.read_text())  # ... and the home does type them (the scan sees it)


def test_the_docs_page_names_the_declaration():
    page = (Path(ROOT) / "docs/nodes.md").read_text()
    assert f"| `lambda` | double |  | `from the scenario (else {LAMBDA.default!r})` |" in page
    assert "`DclfParams.lambda_`" in page


def test_the_step_command_carries_the_lambda_it_was_computed_with():
    """The DCLF node fills walker_msgs/StepCommand.dclf_lambda with the rate of that command's
    law, also after lambda is changed while running."""
    import math

    import rclpy
    from rclpy.parameter import Parameter
    from walker_msgs.msg import GaitReference, MidStance, SlopeEstimate

    from walker_ros.core.control.dclf import target_velocity
    from walker_ros.ros.nodes.dclf_controller_node import DclfControllerNode

    rclpy.init()
    try:
        node = DclfControllerNode(cli_args=["--ros-args", "-p", "lambda:=0.3"])
        sent = []
        node.pub.publish = sent.append
        ref = GaitReference(theta_dot_ref=-0.06, phi_ref=-0.4, regime="step_length")

        def command(k: int):
            mid = MidStance(step=k, theta_dot=-0.08)
            node.process(
                [(k, {"mid": mid, "reference": ref, "estimate": SlopeEstimate(slope=0.009)})]
            )
            return sent[-1]

        first = command(0)
        node.set_parameters([Parameter("lambda", Parameter.Type.DOUBLE, 0.7)])
        second = command(1)
        node.destroy_node()
    finally:
        rclpy.shutdown()
    for msg, lam in ((first, 0.3), (second, 0.7)):
        assert msg.dclf_lambda == lam
        assert math.isclose(msg.theta_dot_target, target_velocity(-0.08, -0.06, lam))
