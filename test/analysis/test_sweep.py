"""walker_sweep gives the same table on the local cores and on a Dask cluster on loopback; the DCLF
basin is wider than the passive one."""

from __future__ import annotations

import csv
import subprocess

from conftest import PYTHON, ROOT


def _sweep(out, *extra):
    """Small grids: what is tested is that the cluster gives the local table, cell for cell (and
    two facts of the physics that a grid this small still shows)."""
    res = subprocess.run(
        [
            PYTHON,
            "-m",
            "walker_ros.cli.sweep",
            "--out",
            str(out),
            "--lambdas",
            "0.2:0.8:2",
            "--impulses=-0.04:0.08:4",
            "--steps",
            "30",
            "--basin-slopes",
            "0.009",
            "--basin-impulses=-0.05:0.15:5",
            "--basin-steps",
            "10",
            "--sweeps",
            "converge,basin,survival,terrain",
            "--survival-slopes=-0.02:0.03:6",
            "--survival-lambdas",
            "0.5",
            "--survival-steps",
            "12",
            "--terrain-seeds",
            "1",
            "--terrain-steps",
            "60",
            "--terrain-noise",
            "0",
            "--quiet",
            *extra,
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return res


def _table(path):
    return list(csv.reader(path.open()))


def test_sweep_local_and_on_a_loopback_dask_cluster_agree(tmp_path):
    from distributed import LocalCluster

    _sweep(tmp_path / "local", "--workers", "2")
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        _sweep(tmp_path / "dask", "--scheduler", cluster.scheduler_address)
    for name in ("converge.csv", "basin.csv", "survival.csv", "terrain.csv"):
        local, dask = _table(tmp_path / "local" / name), _table(tmp_path / "dask" / name)
        assert len(local) > (1 if name == "terrain.csv" else 5)
        assert local == dask, name
    conv = _table(tmp_path / "local" / "converge.csv")[1:]
    by = {(float(a), float(b)): int(s) for a, b, s, _ in conv}
    # a faster rate converges in fewer steps (same push), and no push needs no steps
    assert by[(0.8, 0.08)] < by[(0.2, 0.08)]
    assert by[(0.2, 0.0)] == 0
    basin = _table(tmp_path / "local" / "basin.csv")[1:]
    passive = sum(r[2] == "True" for r in basin)
    dclf = sum(r[3] == "True" for r in basin)
    assert dclf > passive >= 1
    assert (tmp_path / "local" / "converge.png").stat().st_size > 10000
    # the robustness sweeps: the default walker walks on after every change, the paper's does not
    surv = _table(tmp_path / "local" / "survival.csv")
    col = {c: i for i, c in enumerate(surv[0])}
    rows = [r for r in surv[1:] if r[col["slope_before"]] != r[col["slope_after"]]]
    assert len(rows) == 3 * 30
    robust = [r for r in rows if r[col["walker"]] == "robust"]
    assert all(r[col["survived"]] == "True" for r in robust)
    assert any(r[col["survived"]] == "False" for r in rows if r[col["walker"]] == "eq21")
    terrain = _table(tmp_path / "local" / "terrain.csv")
    tcol = {c: i for i, c in enumerate(terrain[0])}
    assert terrain[1][tcol["robust_steps_walked"]] == "60"
    assert terrain[1][tcol["robust_fell"]] == "False"
    for fig in ("survival_lambda_0.5", "terrain", "energy"):
        for ext in ("png", "pdf"):
            assert (tmp_path / "local" / f"{fig}.{ext}").stat().st_size > 10000, fig
    md = (tmp_path / "local" / "sweep.md").read_text()
    assert "| robust | 0.5 | 12 | 24 | 0 |" in md


def test_chunk_progress_is_said_at_every_nth_chunk_and_at_the_end():
    from walker_ros.analysis.sweep import chunk_progress

    said: list[str] = []
    report = chunk_progress(said.append, "survival map, {done} of {total} chunks done", every=13)
    for done in range(1, 136):
        report(done, 135)
    assert len(said) == 11  # 13, 26, ..., 130 and 135
    assert said[0] == "survival map, 13 of 135 chunks done"
    assert said[-1] == "survival map, 135 of 135 chunks done"
    every: list[str] = []
    for done in range(1, 5):
        chunk_progress(every.append, "  terrain {done}/{total}")(done, 4)
    assert every == [f"  terrain {k}/4" for k in range(1, 5)]
