"""walker_gait and walker_sim from the command line."""

import csv
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _run(*args):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=ROOT)


def test_walker_gait_fixed_point_json():
    p = _run("walker_ros.cli.gait", "fixed-point", "--slope", "0.009", "--json")
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    for key in (
        "theta",
        "theta_dot",
        "phi",
        "phi_dot",
        "step_time",
        "eigenvalues",
        "theta_dot_mid",
    ):
        assert key in data
    assert abs(data["theta"] - 0.20031090049483) < 1e-9
    assert len(data["eigenvalues"]) == 2 and len(data["eigenvalues"][0]) == 2


def test_walker_gait_short_and_nominal():
    p = _run("walker_ros.cli.gait", "fixed-point", "--slope", "0.009", "--gait", "short", "--json")
    assert abs(json.loads(p.stdout)["theta"] - 0.19393736960624) < 1e-9
    p = _run("walker_ros.cli.gait", "nominal", "--slope", "0", "--json")
    data = json.loads(p.stdout)
    assert set(data) >= {"theta_dot_ideal", "phi_ideal", "push_off", "period"}
    assert abs(data["period"] - 1.783) < 1e-3


def test_walker_gait_explains_missing_gait():
    p = _run("walker_ros.cli.gait", "fixed-point", "--slope", "-0.01")
    assert p.returncode == 2 and "downhill" in p.stderr


def test_walker_sim_writes_steps_and_summary(tmp_path):
    scn = ROOT / "config/scenarios/paper_1_push.yaml"
    p = _run("walker_ros.cli.sim", "--scenario", str(scn), "--out", str(tmp_path), "--steps", "8")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "steps.csv").open()))
    assert len(rows) == 9
    for col in (
        "step",
        "time",
        "slope_true",
        "slope_est",
        "theta_dot_mid",
        "theta_dot_ref",
        "phi_strike",
        "push_off",
        "hip_work",
        "min_foot_clearance",
        "fell",
    ):
        assert col in rows[0]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["steps_walked"] == 8 and summary["fell"] is False
    assert summary["steps_to_converge"] is not None
    assert "cost_of_transport" in summary


def test_walker_sim_rejects_bad_scenario(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("steps: 5\nlambda: 2\n")
    p = _run("walker_ros.cli.sim", "--scenario", str(bad), "--out", str(tmp_path / "o"))
    assert p.returncode == 2 and "lambda" in p.stderr


def test_readme_commands_work_in_a_shell_that_sourced_env_sh():
    p = subprocess.run(
        ["bash", "-c", "set -u; source scripts/env.sh && walker_gait --help && walker_sim --help"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr
    assert "walker_gait" in p.stdout and "walker_sim" in p.stdout
