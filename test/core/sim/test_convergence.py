"""Steps to converge are counted from the last disturbance (or the start), and "never" is said as
a sentence; the survival map's early slope changes meet a start transient."""

from __future__ import annotations

import math
import subprocess
import sys

from conftest import ROOT

from walker_ros.analysis.robustness import SURVIVAL_START, SurvivalChunk, survival_chunk
from walker_ros.core.sim.closed_loop import LoopConfig, run_scenario
from walker_ros.core.sim.scenario import parse_scenario

TOL = LoopConfig().converge_tolerance


def _pushed(at: int, steps: int, impulse: float = 0.03, **extra):
    data = {
        "steps": steps,
        "lambda": 0.5,
        "slope": 0.009,
        "reference": "fixed",
        "disturbances": [{"step": at, "impulse": impulse}],
        **extra,
    }
    return run_scenario(parse_scenario(data))


def _settled_from(rows, start: int) -> int | None:
    """Independent count: the steps from ``start`` to the first k from which every later error is
    below TOL."""
    errs = [(r.step, abs(r.theta_dot_mid - r.theta_dot_ref)) for r in rows if r.step >= start]
    for i, (k, _) in enumerate(errs):
        if all(e < TOL for _, e in errs[i:]):
            return k - start
    return None


def test_a_push_is_counted_from_its_own_step():
    early, late = _pushed(2, 16), _pushed(9, 23)
    s_early, s_late = early.summary, late.summary
    assert s_early["converged_from_step"] == 2 and s_late["converged_from_step"] == 9
    assert s_early["converged_from"] == s_late["converged_from"] == "push"
    # the same push on the same gait needs the same steps, wherever it happens
    assert s_early["steps_to_converge"] == s_late["steps_to_converge"] > 0
    assert s_late["steps_to_converge"] == _settled_from(late.rows, 9)
    assert "steps after the push at step 9" in s_late["convergence"]


def test_the_last_slope_change_is_what_counts():
    res = run_scenario(
        parse_scenario(
            {
                "steps": 26,
                "lambda": 0.5,
                "reference": "eq21",
                "initial": {"theta_dot_mid": -0.1},
                "slope_profile": [
                    {"from_step": 0, "slope": 0.009},
                    {"from_step": 8, "slope": 0.02},
                ],
            }
        )
    )
    s = res.summary
    assert (s["converged_from"], s["converged_from_step"]) == ("slope change", 8)
    assert s["steps_to_converge"] == _settled_from(res.rows, 8)


def test_no_disturbance_counts_from_the_start():
    res = run_scenario(
        parse_scenario(
            {"steps": 20, "lambda": 0.5, "slope": 0.009, "initial": {"theta_dot_mid": -0.1}}
        )
    )
    s = res.summary
    assert (s["converged_from"], s["converged_from_step"]) == ("start", 0)
    assert s["steps_to_converge"] == _settled_from(res.rows, 0) > 0


def test_never_is_a_sentence_in_the_summary_and_on_the_command_line(tmp_path):
    res = _pushed(3, 5, impulse=0.06)
    s = res.summary
    assert s["steps_to_converge"] is None
    assert s["convergence"] == (
        f"did not converge to |error| < {TOL:g} within 2 steps of the push at step 3"
    )
    scn = tmp_path / "short.yaml"
    scn.write_text(
        "steps: 5\nlambda: 0.5\nslope: 0.009\nreference: fixed\n"
        "disturbances: [{step: 3, impulse: 0.06}]\n"
    )
    p = subprocess.run(
        [sys.executable, "-m", "walker_ros.cli.sim", "--scenario", str(scn), "--out",
         str(tmp_path / "o")],
        capture_output=True, text=True, cwd=ROOT,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert "did not converge to |error| < 0.005 within 2 steps of the push at step 3" in p.stdout
    assert "never steps" not in p.stdout


def test_the_survival_map_start_is_off_the_gait_so_early_changes_differ():
    assert SURVIVAL_START is not None and SURVIVAL_START < -0.09  # the paper's slow start

    def cells(step, start):
        return survival_chunk(SurvivalChunk("robust", 0.5, step, -0.01, (0.02,), 8, start))

    # from the gait a change at step 1 and at step 12 give one and the same run, shifted
    assert cells(1, None)[0][5:9] == cells(12, None)[0][5:9]
    early, late = cells(1, SURVIVAL_START)[0], cells(12, SURVIVAL_START)[0]
    assert early[9] == late[9] == SURVIVAL_START
    assert not math.isclose(early[8], late[8], rel_tol=1e-6)  # the largest push-off walked
