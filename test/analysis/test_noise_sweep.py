"""walker_sweep --sweeps noise: one row per (noise level, seed) of the default walker on the
standard random terrain, and a summary per level that counts what the rows say."""

from __future__ import annotations

import csv
import json
import subprocess

from conftest import PYTHON, ROOT

from walker_ros.analysis.robustness import NOISE_COLUMNS, noise_summary


def _sweep(out, *args):
    return subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.sweep", "--out", str(out), "--sweeps", "noise", "--quiet",
         "--workers", "1", *args],
        capture_output=True, text=True, cwd=ROOT, timeout=600,
    )  # fmt: skip


def test_the_noise_sweep_writes_a_row_per_run_and_a_summary(tmp_path):
    res = _sweep(tmp_path, "--noise-seeds", "2", "--noise-steps", "2", "--noise-levels",
                 "0,0.001")  # fmt: skip
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader((tmp_path / "noise.csv").open()))
    assert [(r["noise_std_rad"], r["seed"]) for r in rows] == [
        ("0.0", "0"), ("0.0", "1"), ("0.001", "0"), ("0.001", "1")
    ]  # fmt: skip
    assert all(r["steps"] == "2" and r["steps_walked"] == "2" for r in rows)
    summary = json.loads((tmp_path / "noise_summary.json").read_text())
    assert [(s["noise_std_rad"], s["seeds"], s["failed"]) for s in summary] == [
        (0.0, 2, 0), (0.001, 2, 0)
    ]  # fmt: skip


def test_a_bad_noise_level_is_refused_in_one_line(tmp_path):
    res = _sweep(tmp_path, "--noise-levels", "0,0.5")
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "noise-levels" in lines[-1]


def test_the_summary_counts_failures_falls_and_trips():
    def row(seed, noise, walked, failed, reason, fell, trips):
        return (seed, noise, 100, walked, failed, reason, fell, 100 if not fell else walked,
                trips, 0.0, 1.0)  # fmt: skip

    rows = [
        row(0, 1e-3, 100, False, "", False, 0),
        row(1, 1e-3, 40, True, "trip", False, 3),
        row(2, 1e-3, 70, True, "fell_backward", True, 0),
        row(0, 0.0, 100, False, "", False, 0),
    ]
    assert len(rows[0]) == len(NOISE_COLUMNS)
    by = {s["noise_std_rad"]: s for s in noise_summary(rows)}
    s = by[1e-3]
    assert (s["seeds"], s["failed"], s["fell"], s["runs_with_trips"], s["trips"]) == (3, 2, 1, 1, 3)
    assert (s["steps_walked_to_failure"], s["least_steps_walked"]) == (210, 40)
    assert by[0.0]["failed"] == 0
