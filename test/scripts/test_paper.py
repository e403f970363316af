"""`make paper` (scripts/paper.py) writes every paper figure (Fig. 5-15) under its number and the
beyond-paper figures, each as PNG and PDF and each passing the figure check (style.save refuses a
faulty figure), and paper.md as a filled table. The test runs the script's --quick grids (the same
figure functions on small inputs); `make paper` runs the full ones."""

from __future__ import annotations

import os
import re
import subprocess

from conftest import PYTHON, ROOT

FIGURES = [
    "fig05_steps_to_converge",
    "fig05_lambda_impulse_map",
    "fig06_lyapunov_decay",
    "fig07_step_angle_map",
    "fig08_theta_dot_vs_phi",
    "fig09_passive_walker",
    "fig10_dclf_push_pull",
    "fig11_lyapunov_three_lambdas",
    "fig12_changing_slope",
    "fig13_foot_clearance",
    "fig14_stick_figure",
    "scenario3_uneven_ground",
    "fig15_stick_figures",
    "beyond_basin_slope_impulse",
    "beyond_state_basin",
    "beyond_floquet_multipliers",
    "beyond_first_passage",
    "beyond_cost_of_transport",
    "bifurcation",
]


def test_make_paper_writes_every_figure_and_the_comparison(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    res = subprocess.run(
        [PYTHON, "scripts/paper.py", "--quick", "--out", str(tmp_path)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    md = (tmp_path / "paper.md").read_text()
    assert "V_(k+1)/V_k = 0.50000" in md and "times wider" in md and "transition on vs off" in md
    for name in FIGURES:
        assert (tmp_path / f"{name}.png").stat().st_size > 20000, name
        assert (tmp_path / f"{name}.pdf").read_bytes()[:4] == b"%PDF", name
        assert f"{name}.png" in md, name  # every figure has its row
    for n in range(5, 16):  # every paper figure 5-15 is named in the table
        assert re.search(rf"\| Fig\. (\d+-)?{n}\b", md) or re.search(rf"Fig\. {n - 1}-{n}", md), n
    lines = md.splitlines()
    first = next(i for i, r in enumerate(lines) if r.startswith("| paper figure or claim"))
    table = lines[first : next(i for i in range(first, len(lines)) if not lines[i].strip())]
    rows = [r for r in table if r.startswith("| ") and not r.startswith("| ---")][1:]
    assert len(rows) >= 30
    for r in rows:  # every cell filled
        cells = [c.strip() for c in r.strip("|").split("|")]
        assert len(cells) == 5 and all(cells), r
    assert (tmp_path / "paper_2_changing_slope" / "velocity.png").stat().st_size > 20000
    assert (tmp_path / "paper_2_changing_slope" / "velocity.pdf").exists()
    assert (tmp_path / "bifurcation.png").stat().st_size > 20000
    assert (tmp_path / "bifurcation.pdf").read_bytes()[:4] == b"%PDF"
    assert "ratios of successive period-doubling gaps" in md and "reference: long orbit" in md
    assert (tmp_path / "robustness" / "survival_lambda_0.5.png").stat().st_size > 20000
    assert not (tmp_path / "robustness" / "terrain.png").exists()  # make robustness's
    # the robustness section (quick: a coarse map): the default walker never falls after a
    # change in the band, the paper's does
    assert "## Robust walking on ground not yet measured" in md
    said = res.stdout + res.stderr  # the long runs show their progress
    assert "robustness: survival map, 30 of 30 chunks done" in said
    assert "random terrain" not in said
    rows = [line.split("|") for line in md.splitlines() if line.startswith("| robust | 0.5 |")]
    assert len(rows) == 2 and all(r[5].strip() == "0" for r in rows)
    eq21 = [line.split("|") for line in md.splitlines() if line.startswith("| eq21 | 0.5 |")]
    assert any(int(r[5]) > 0 for r in eq21)


def test_make_robustness_writes_the_terrain_statistics_and_their_section(tmp_path):
    """``make robustness`` (``--robustness``): the random terrains and the price in energy, in
    robustness.md and its own results file, apart from the paper's."""
    from walker_ros.analysis.paper.results import ROBUSTNESS_FILE, read_results

    env = dict(os.environ, MPLBACKEND="Agg")
    res = subprocess.run(
        [PYTHON, "scripts/paper.py", "--robustness", "--quick", "--out", str(tmp_path)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    for name in ("terrain.png", "energy.png", "control_rate.png"):
        assert (tmp_path / "robustness" / name).stat().st_size > 20000, name
        assert (tmp_path / "robustness" / name.replace(".png", ".pdf")).exists(), name
    assert (
        not (tmp_path / "paper.md").exists()
        and not (tmp_path / "fig05_steps_to_converge.png").exists()
    )
    md = (tmp_path / "robustness.md").read_text()
    assert "## Random terrain and the price in energy" in md
    assert "| 0 | robust | 2 |" in md and "Cost of transport on the paper scenarios" in md
    # the trips at the default control rate and at five times it, on the same terrains
    assert "## Trips and the control rate" in md
    assert re.search(r"^\| 200 \| 2 \| 80 \| 0 \|", md, re.M), md
    assert re.search(r"^\| 1000 \| 2 \| 80 \| 0 \|", md, re.M), md
    rows, sections, quick = read_results(tmp_path / ROBUSTNESS_FILE)
    assert quick and not rows and any("## Random terrain" in s for s in sections)
    said = res.stdout + res.stderr
    assert "robustness: random terrain, 4 of 4 chunks done" in said
    assert "robustness: control rate, 4 of 4 chunks done" in said
    assert "make robustness: wrote" in said


#: the figures whose rows do not depend on the grids (scenario runs and closed forms): cheap to
#: recompute at full size
GRID_FREE = "fig06,fig09,fig10,fig11,eq17"


def test_the_committed_results_are_what_the_code_computes(tmp_path):
    """docs/results/paper_results.json (what docs/paper.md and docs/results.md are generated from)
    holds the numbers the code gives now: the grid-free figures are run again at full size and
    each of their rows must be in the committed file verbatim. A change of physics that moves a
    number fails here until `make paper` and `make docs` are run again."""
    from walker_ros.analysis.paper.results import RESULTS_FILE, read_results

    committed, _, quick = read_results(ROOT / "docs" / "results" / RESULTS_FILE)
    assert not quick, "the committed results file is of a --quick run"
    env = dict(os.environ, MPLBACKEND="Agg")
    res = subprocess.run(
        [PYTHON, "scripts/paper.py", "--only", GRID_FREE, "--out", str(tmp_path)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    fresh, _, _ = read_results(tmp_path / RESULTS_FILE)
    assert len(fresh) >= 10
    by_item = {r.item: r for r in committed}
    for row in fresh:
        assert row.item in by_item, f"{row.item!r} is not in the committed results: run make paper"
        assert row == by_item[row.item], f"{row.item!r} changed:\n{row}\n{by_item[row.item]}"


def test_bad_arguments_get_one_line_and_bad_input(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    for args in (["--only", "nosuchfigure"], ["--out", str(f)], ["--quick", "--docs"]):
        res = subprocess.run([PYTHON, "scripts/paper.py", *args], cwd=ROOT, capture_output=True,
                             text=True, timeout=120)  # fmt: skip
        assert res.returncode == 2, (args, res.stderr)
        assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr, res.stderr
