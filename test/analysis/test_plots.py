"""walker_analyze's figures on a short run: every one passes the figure check (text inside the
canvas, no label over another panel, no legend over data, log axes within the data), as PNG and
PDF, and the disturbance marks come from the data."""

from __future__ import annotations

import matplotlib
import numpy as np

matplotlib.use("Agg")

from conftest import ROOT

from walker_ros.analysis import figcheck, plots, style
from walker_ros.analysis.report import analyze
from walker_ros.analysis.run_data import load_run
from walker_ros.analysis.sim_output import write_run
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.scenario import load_scenario

SCN = ROOT / "config" / "scenarios"


def _run(tmp_path, name, steps):
    scn = load_scenario(SCN / f"{name}.yaml").with_overrides(steps=steps)
    log = []
    res = run_scenario(scn, on_tick=lambda n, t, s, tau: log.append((n, t, s, tau)))
    write_run(res, tmp_path / name, log)
    return load_run(tmp_path / name)


def test_every_walker_analyze_figure_passes_the_check(tmp_path, monkeypatch):
    checked: dict[str, list[str]] = {}
    save = style.save

    def checking_save(fig, path, check=True):
        checked[f"{path}"] = figcheck.check_figure(fig)
        return save(fig, path, check=False)

    monkeypatch.setattr(style, "save", checking_save)
    for name, steps in (("paper_1_push", 8), ("paper_3_uneven", 22)):
        run = _run(tmp_path, name, steps)
        out = tmp_path / f"a_{name}"
        files = analyze(run, out, gif=False)
        for key in ("velocity", "steps_plot", "clearance", "energy", "walk"):
            assert files[key].exists() and files[key].with_suffix(".pdf").exists(), key
    assert len(checked) == 10
    assert {k: v for k, v in checked.items() if v} == {}


def test_marks_come_from_the_impulse_column(tmp_path):
    run = _run(tmp_path, "paper_1_push", 6)
    assert plots.disturbance_steps(run) == [0]
    run.rows[3].impulse = -0.01  # what a bag with a push at step 3 records
    assert plots.disturbance_steps(run) == [0, 3]
    assert plots.slope_change_steps(run) == []
    assert [w[0] for w in plots.walk_windows(run)] == [0, 1]


def test_stick_figure_panels_are_drawn_the_same_size():
    """Equal-aspect panels of different extents (a steep window beside a flat one) come out with
    the same spans and, once drawn, the same box size (Fig. 14 and 15)."""
    fig, axes = style.figure("two", 0.36, 1, 3)
    for ax, (w, h) in zip(axes, ((1.2, 1.0), (2.5, 1.0), (1.2, 1.6)), strict=True):
        ax.plot([0, w], [0, h])
        ax.set_xlim(0, w)
        ax.set_ylim(0, h)
        ax.set_aspect("equal", adjustable="box")
    plots.same_window_size(axes)
    spans = {(round(np.ptp(a.get_xlim()), 9), round(np.ptp(a.get_ylim()), 9)) for a in axes}
    assert spans == {(2.5, 1.6)}
    fig.canvas.draw()
    sizes = {(round(a.get_position().width, 4), round(a.get_position().height, 4)) for a in axes}
    assert len(sizes) == 1, sizes
