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


def test_poses_at_a_few_ticks_are_those_of_every_tick(tmp_path):
    """The walk figure places only the poses it draws (``tick_poses(at=...)``): the same poses
    as placing every tick and picking those."""
    from walker_ros.analysis.geometry import tick_poses

    run = _run(tmp_path, "paper_1_push", 4)
    pick = [0, 7, 150, len(run.ticks) // 2, len(run.ticks) - 1]
    every = tick_poses(run)
    assert tick_poses(run, at=pick) == [every[i] for i in pick]


def test_many_bars_and_a_long_tick_curve_draw_the_same_data(monkeypatch):
    """Over MAX_BAR_PATCHES bars are one collection of the same rectangles as ax.bar's; a tick
    curve over MAX_TICK_POINTS is the band of its least and largest value per bin: its extremes
    and its time span are the curve's."""
    import matplotlib.pyplot as plt
    import numpy as np

    rng = np.random.default_rng(3)
    x, h = np.arange(400.0), rng.normal(size=400)
    fig, (a, b) = plt.subplots(2)
    plots.bars(a, x, h, 0.7, color="C0")
    b.bar(x, h, width=0.7)
    mine = [p.vertices[:4] for p in a.collections[0].get_paths()]
    ref = [r.get_path().transformed(r.get_patch_transform()).vertices[:4] for r in b.patches]
    assert len(mine) == len(ref) == 400
    for m, r in zip(mine, ref, strict=True):
        assert sorted(map(tuple, m.round(12))) == sorted(map(tuple, r.round(12)))
    plt.close(fig)

    t = np.linspace(0.0, 50.0, 3 * plots.MAX_TICK_POINTS)
    y = np.sin(t) + 0.01 * rng.normal(size=len(t))
    y[12345] = 7.0  # one tick's spike must survive
    fig, ax = plt.subplots()
    plots.tick_curve(ax, t, y, "C0")
    band = np.concatenate([p.vertices for p in ax.collections[0].get_paths()])
    assert band[:, 1].max() == 7.0 and band[:, 1].min() == y.min()
    assert band[:, 0].min() == t[0] and band[:, 0].max() == t[-1]
    assert len(band) <= 2 * plots.MAX_TICK_POINTS + 8  # not the 2 x 60,000 of a step curve
    plt.close(fig)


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
