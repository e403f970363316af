"""walker_ros.analysis.report: the report's table says what the other tables say."""

from __future__ import annotations

import re

from conftest import ROOT

from walker_ros.analysis.report import analyze, steps_to_converge_text
from walker_ros.analysis.run_data import load_run
from walker_ros.analysis.sim_output import write_run
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.scenario import load_scenario


def _row(report: str, label: str) -> list[str]:
    """The cells of the report's table row whose label starts with ``label`` (pipes inside a
    cell are escaped, as markdown needs)."""
    line = next(x for x in report.splitlines() if x.startswith(f"| {label}"))
    cells = [c.strip().replace(r"\|", "|") for c in re.split(r"(?<!\\)\|", line)[1:-1]]
    assert len(cells) == 2, line
    return cells


def test_steps_to_converge_reads_the_same_in_the_report_and_the_demo_table(tmp_path):
    """A run that never converges: "never" in report.md, as ``make demo``'s table prints it
    (scripts/demo.py prints ``steps_to_converge_text`` too), with the sentence that says why;
    one that does converge: its count."""
    scenarios = ROOT / "config" / "scenarios"
    for name in ("paper_2_changing_slope", "paper_1_push"):
        res = run_scenario(load_scenario(scenarios / f"{name}.yaml"))
        write_run(res, tmp_path / name)
        analyze(load_run(tmp_path / name), tmp_path / f"{name}_report", gif=False)
        report = (tmp_path / f"{name}_report" / "report.md").read_text()
        steps = res.summary["steps_to_converge"]
        cell = _row(report, "steps to converge")[1]
        assert cell == steps_to_converge_text(steps)
        if name == "paper_2_changing_slope":
            assert steps is None and cell == "never"
            assert _row(report, "convergence")[1].startswith("did not converge to |error| <")
        else:
            assert isinstance(steps, int) and cell == str(steps)
