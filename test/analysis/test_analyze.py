"""walker_analyze: the same steps.csv from a stack bag and from walker_sim, a cut bag analysed up to
the cut, and figures that are not empty."""

from __future__ import annotations

import csv
import os
import shutil
import subprocess

import numpy as np
import pytest
from conftest import PYTHON, ROOT
from helpers.bags import chunk_spans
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


def analyze(src, out, *extra) -> subprocess.CompletedProcess:
    res = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.analyze", str(src), "--out", str(out), *extra],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return res


def rows(path):
    return list(csv.DictReader((path / "steps.csv").open()))


def _image_has_content(path) -> None:
    from PIL import Image

    img = np.asarray(Image.open(path).convert("L"), dtype=float)
    assert img.shape[0] > 200 and img.shape[1] > 200
    dark = np.mean(img < 128)  # lines, text and markers
    assert 0.005 < dark < 0.6, (path, dark)
    assert img.std() > 10, path


def test_bag_and_walker_sim_give_the_same_table(runs):
    analyze(runs / "bag", runs / "a_bag", "--no-gif")
    analyze(runs / "sim", runs / "a_sim", "--no-gif")
    a, b = rows(runs / "a_bag"), rows(runs / "a_sim")
    assert len(a) == len(b) == STEPS + 1
    assert list(a[0]) == list(b[0])
    for ra, rb in zip(a, b, strict=True):
        for key in ra:
            x, y = ra[key], rb[key]
            if key in ("hip_work_positive", "hip_work_negative"):
                # the MidStance message carries only the absolute hip work (run_data.py)
                assert x == "nan" and float(y) == float(y), key
                continue
            try:
                fx, fy = float(x), float(y)
            except ValueError:
                assert x == y, key
                continue
            assert (np.isnan(fx) and np.isnan(fy)) or abs(fx - fy) <= 1e-9, (ra["step"], key)
    # and both equal walker_sim's own file
    assert rows(runs / "sim") == b


def test_a_cut_bag_is_analysed_up_to_the_cut(runs, tmp_path):
    bag = tmp_path / "cut"
    shutil.copytree(runs / "bag", bag)
    mcap = next(bag.glob("*.mcap"))
    os.truncate(mcap, mcap.stat().st_size // 2)
    res = analyze(bag, tmp_path / "out", "--no-gif")
    assert "incomplete" in res.stderr
    cut = rows(tmp_path / "out")
    full = rows(runs / "sim")
    assert 2 <= len(cut) < len(full)
    for rc, rf in zip(cut[:-1], full, strict=False):  # every step before the cut is intact
        assert float(rc["theta_dot_mid"]) == float(rf["theta_dot_mid"])
    assert "Warning" in (tmp_path / "out" / "report.md").read_text()


def test_a_damaged_bag_is_analysed_without_the_damaged_chunk_and_says_so(runs, tmp_path):
    """16 bytes flipped in the middle of a bag: the analysis said nothing. Now it uses every chunk
    whose CRC checks, warns with what was lost, marks the report, and exits 5."""
    from walker_ros import exit_codes

    bag = tmp_path / "damaged"
    shutil.copytree(runs / "bag", bag)
    mcap = next(bag.glob("*.mcap"))
    spans = chunk_spans(mcap)
    start, length, _, _ = spans[len(spans) // 2]  # a chunk in the middle of the run
    data = bytearray(mcap.read_bytes())
    at = start + length // 2
    data[at : at + 16] = bytes(b ^ 0xFF for b in data[at : at + 16])
    mcap.write_bytes(bytes(data))
    res = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.analyze", str(bag), "--out", str(tmp_path / "out"),
         "--no-gif"],
        capture_output=True, text=True, cwd=ROOT, timeout=300,
    )  # fmt: skip
    assert res.returncode == exit_codes.DATA_DAMAGED, res.stdout + res.stderr
    assert "the bag is DAMAGED" in res.stderr and "chunk CRC mismatch" in res.stderr
    assert "/walker/joint_states" in res.stderr.split("lost:")[1]
    assert "DAMAGED" in (tmp_path / "out" / "report.md").read_text()
    full = {r["step"]: r for r in rows(runs / "sim")}
    for r in rows(tmp_path / "out"):  # what is left is exactly what was run
        assert float(r["theta_dot_mid"]) == float(full[r["step"]]["theta_dot_mid"])


def test_figures_and_report_have_content(runs):
    out = runs / "a_full"
    analyze(runs / "bag", out)
    for name in ("velocity.png", "steps.png", "clearance.png", "energy.png", "walk.png"):
        _image_has_content(out / name)
    from PIL import Image

    gif = Image.open(out / "walk.gif")
    assert gif.n_frames > 20
    frames = []
    for i in (0, gif.n_frames // 2):
        gif.seek(i)
        frames.append(np.asarray(gif.convert("L"), dtype=float))
    assert np.abs(frames[0] - frames[1]).mean() > 0.5  # the walker moves
    report = (out / "report.md").read_text()
    assert "![" in report and "cost of transport" in report


def test_report_gives_the_hip_actuator_in_physical_units(runs):
    """For the run's robot (the defaults: l = 1 m, m = 0.01 kg = 0.01 M, g = 9.81) one torque
    unit of eq. 4 is m g l = 0.0981 N m; each step's peak torque is the largest |tau| of
    walker_sim's ticks.csv between its mid-stance and the next, its hip work steps.csv's times
    m g l."""
    out = runs / "a_units"
    analyze(runs / "sim", out, "--no-gif")
    report = (out / "report.md").read_text()
    assert "0.0981 N m" in report
    table = [
        line.strip("|").split("|")
        for line in report.splitlines()
        if line.startswith("| ") and line.count("|") == 6 and line[2].isdigit()
    ]
    ticks = np.loadtxt(runs / "sim" / "ticks.csv", delimiter=",", skiprows=1)
    steps = rows(runs / "sim")
    assert len(table) == STEPS
    unit = 0.01 * 9.81
    for cells, a, b in zip(table, steps, steps[1:], strict=False):
        k, peak, _power, work, work_positive = (float(c) for c in cells)
        assert work_positive == pytest.approx(float(a["hip_work_positive"]) * unit, rel=1e-5)
        assert k == int(a["step"])
        sel = (ticks[:, 1] >= float(a["time"])) & (ticks[:, 1] < float(b["time"]))
        assert peak == pytest.approx(np.abs(ticks[sel, 6]).max() * unit, rel=1e-5)
        assert work == pytest.approx(float(a["hip_work"]) * unit, rel=1e-5)
    assert max(float(c[1]) for c in table) > 0.1  # a real torque, not zeros
