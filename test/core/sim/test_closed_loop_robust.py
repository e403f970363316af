"""The robust default walker (push-off chosen at contact) in the integrated closed loop
(walker_sim's loop): single slope changes in both directions, random terrain with pushes and
pulls, V_{k+1}/V_k = 1 - lambda on the steps whose ground was measured, and the paper's walker
unchanged (numbers computed with main's code before this walker existed)."""

from __future__ import annotations

import itertools
import json
import math
import os
import platform

import numpy as np
import pytest
from conftest import ROOT

from walker_ros.core.sim.closed_loop import LoopConfig, run_scenario
from walker_ros.core.sim.random_terrain import TerrainSpec, random_terrain
from walker_ros.core.sim.scenario import load_scenario, parse_scenario

SCENARIOS = ROOT / "config" / "scenarios"
SLOPES = [round(float(x), 3) for x in np.arange(-0.03, 0.0401, 0.01)]
PAIRS = [(a, b) for a in SLOPES for b in SLOPES if a != b and abs(a - b) <= 0.03 + 1e-9]


def _change(before, after, at, lam, extra=6, reference=None):
    data = {
        "steps": at + extra,
        "lambda": lam,
        "slope_profile": [{"from_step": 0, "slope": before}, {"from_step": at, "slope": after}],
    }
    if reference is not None:
        data["reference"] = reference
    return run_scenario(parse_scenario(data))


@pytest.mark.parametrize("lam", [0.2, 0.7])
@pytest.mark.parametrize("at", [1, 6])
def test_every_single_slope_change_is_walked_by_the_default_walker(lam, at):
    # (before, after) on a 0.01 grid of [-0.03, 0.04], |change| <= 0.03, up and down; the walk
    # goes on six steps past the change (the fall the issue reports comes on the step after it).
    falls = [(a, b) for a, b in PAIRS if _change(a, b, at, lam).fell]
    assert falls == []
    assert len(PAIRS) == 36


@pytest.mark.parametrize("before", [0.005, 0.01, 0.02, 0.03])
@pytest.mark.parametrize("impulse", [-0.05, -0.03, 0.03, 0.05])
def test_downhill_onto_exactly_level_ground_takes_the_push_off_gait_and_rejects_a_push(
    before, impulse
):
    # Level ground is estimated as 0 up to rounding of either sign (1e-17). The regime must not
    # follow that sign: the step-length law kept on level ground aims at the passive gait there,
    # a standstill, and a pull then ends the walk (config/scenarios/robust_profile.yaml did).
    at = 7
    data = {
        "steps": at + 14,
        "lambda": 0.5,
        "slope_profile": [{"from_step": 0, "slope": before}, {"from_step": at, "slope": 0.0}],
        "disturbances": [{"step": at + 3, "impulse": impulse}],
    }
    res = run_scenario(parse_scenario(data))
    assert not res.fell, res.fall_reason
    assert res.rows[-1].step == at + 14
    assert {r.regime for r in res.rows[at + 1 :]} == {"push_off"}


# Drops the issue lists as falls of the paper's walker. Since the smooth swing torque (#14) that
# walker gets through 0.02 -> 0.015 (the issue's list was measured with the ringing torque); it
# still falls on the others, so 0.02 -> 0.01 (also in the issue's list) stands in for it here.
ISSUE_FALLS = [(0.009, 0.0), (0.02, 0.01), (0.03, 0.0), (0.03, -0.03), (0.005, -0.01)]


@pytest.mark.parametrize("before, after", ISSUE_FALLS)
def test_the_drops_of_the_issue_felled_the_paper_walker_and_not_the_default(before, after):
    paper = _change(before, after, 12, 0.5, extra=18, reference="eq21")
    assert paper.fell and paper.fall_reason == "fell_backward"
    assert paper.rows[-1].step == 12  # on the step after the change, as the issue says
    robust = _change(before, after, 12, 0.5, extra=18)
    assert not robust.fell and robust.rows[-1].step == 30
    # the step onto the new ground: the push-off came at its contact, not from the plan
    row = robust.rows[12]
    assert row.push_off > 0.0 and row.push_off_planned == 0.0


def test_after_a_drop_the_next_mid_stance_is_the_one_the_law_planned():
    # Push-off at contact (eq. R1) restores the planned theta'_{k+1} on the new ground.
    res = _change(0.03, 0.0, 12, 0.5, extra=4)
    a, b = res.rows[12], res.rows[13]
    planned = a.theta_dot_ref + math.sqrt(0.5) * (a.theta_dot_mid - a.theta_dot_ref)
    assert b.theta_dot_mid == pytest.approx(planned, abs=1e-8)


def _measured_steps(rows):
    """Pairs (k, k+1) whose ratio V_{k+1}/V_k must be 1 - lambda: the command was exact, the
    strike landed on the ground it was made for (measured), mid-stance k + 1 is on that ground too
    (theta = 0 is measured from the slope normal, so a new slope moves the point where theta'_{k+1}
    is taken), the push-off was not changed at the
    contact and no push at mid-stance k + 1 (V_{k+1} is taken against the reference of step k,
    the one the law aimed at). Returns (checked pairs, excluded pairs by reason)."""
    ok: list = []
    excluded = {"unmeasured ground": 0, "changed at contact": 0, "strike missed": 0, "other": 0}
    for a, b in itertools.pairwise(rows):
        if not math.isfinite(a.phi_strike):
            continue
        if abs(a.slope_true - a.slope_est) > 1e-9 or b.slope_true != a.slope_true:
            excluded["unmeasured ground"] += 1
        elif a.push_off != a.push_off_planned:
            excluded["changed at contact"] += 1
        elif abs(a.phi_strike - a.phi_command) > 1e-9:
            excluded["strike missed"] += 1  # the swing controller did not place it (swing_control)
        elif a.saturated or b.impulse != 0.0:
            excluded["other"] += 1
        elif a.v_k > 1e-10:
            ok.append((a, b))
    return ok, excluded


@pytest.mark.parametrize("name", ["paper_2_changing_slope", "paper_3_uneven", "paper_1_pull"])
@pytest.mark.parametrize("lam", [0.2, 0.5, 0.7])
def test_v_contracts_by_one_minus_lambda_on_every_measured_step_of_the_default(name, lam):
    scn = load_scenario(SCENARIOS / f"{name}.yaml").with_overrides(lambda_=lam)
    data = {
        "steps": scn.steps,
        "lambda": lam,
        "slope_profile": [{"from_step": s, "slope": g} for s, g in scn.terrain.changes],
        "disturbances": [{"step": d.step, "impulse": d.impulse} for d in scn.disturbances],
    }
    if scn.theta_dot_mid_0 is not None:
        data["initial"] = {"theta_dot_mid": scn.theta_dot_mid_0}
    res = run_scenario(parse_scenario(data))  # the same ground and pushes, the default walker
    assert not res.fell
    ok, excluded = _measured_steps(res.rows)
    assert len(ok) >= 10
    for a, b in ok:
        assert (b.theta_dot_mid - a.theta_dot_ref) ** 2 / a.v_k == pytest.approx(1 - lam, abs=1e-6)
    # each slope change takes two pairs out: the one whose mid-stance k + 1 is on the new ground
    # and the one whose strike lands on it before a strike has measured it
    assert excluded["unmeasured ground"] == 2 * (len(scn.terrain.changes) - 1)
    assert excluded["changed at contact"] == 0


@pytest.mark.parametrize("seed", [1, 2])
def test_random_terrain_with_pushes_and_pulls_is_walked_without_a_fall(seed):
    # The beginning (1,000 steps) of the 10,000-step terrains of `make paper` / walker_sweep.
    spec = TerrainSpec(steps=1000)
    data = random_terrain(seed, spec)
    assert len(data["slope_profile"]) > 250 and len(data["disturbances"]) > 150
    res = run_scenario(parse_scenario(data))
    assert not res.fell, (res.fall_reason, res.rows[-1].step)
    assert res.rows[-1].step == 1000
    ok, excluded = _measured_steps(res.rows)
    assert len(ok) > 300 and excluded["strike missed"] <= 2
    for a, b in ok:
        assert (b.theta_dot_mid - a.theta_dot_ref) ** 2 / a.v_k == pytest.approx(0.5, abs=1e-6)


def test_random_terrain_with_sensor_noise_is_walked_without_a_fall():
    res = run_scenario(
        parse_scenario(random_terrain(3, TerrainSpec(steps=600))),
        LoopConfig(sensor_noise_std_rad=1e-4, seed=3),
    )
    assert not res.fell, (res.fall_reason, res.rows[-1].step)


REFERENCE = json.loads((ROOT / "test" / "data" / "paper_reference_main.json").read_text())


@pytest.mark.parametrize("key", sorted(REFERENCE["runs"]))
def test_the_paper_walker_gives_the_numbers_main_gave(key):
    # test/data/paper_reference_main.json: every paper scenario at lambda 0.2/0.5/0.7, with and
    # without sensor noise, walked with the code of the commit named in the file
    # (test/data/make_paper_reference.py). The robust walker's merge (22c137c) was checked
    # bit-identical against the commit before it (6e6ebe7); the SI joint states (#16) then changed
    # the swing controller's input in its last bit (noise-free runs moved by <= 5e-15), so the
    # reference was taken again after that merge; the compiled state filter (numba kernels of
    # the same equations) moved the 1e-3 rad runs by <= 2.6e-13 (noise-free runs bit for bit the
    # same, the same falls), and the file was taken again: any later change must leave these alone.
    # Bit for bit across machines needs one OpenBLAS kernel family (scripts/env.sh pins it on
    # x86-64; AVX-512 kernels moved paper_2_changing_slope by up to 1.3e-13).
    if platform.machine() == "x86_64":
        assert os.environ.get("OPENBLAS_CORETYPE") == "Haswell", (
            "the reference was taken with OPENBLAS_CORETYPE=Haswell: run the tests through "
            "scripts/env.sh (make test) or export it"
        )
    name, lam, noise = key.split("|")
    scn = load_scenario(SCENARIOS / f"{name}.yaml").with_overrides(lambda_=float(lam.split("=")[1]))
    res = run_scenario(scn, LoopConfig(sensor_noise_std_rad=float(noise.split("=")[1]), seed=3))
    ref = REFERENCE["runs"][key]
    assert res.fell == ref["fell"] and res.fall_reason == ref["fall_reason"]
    for field in ("theta_dot_mid", "phi_strike", "push_off", "slope_est"):
        got = [getattr(r, field) for r in res.rows]
        want = ref[field]
        assert len(got) == len(want)
        assert all(
            (math.isnan(x) and math.isnan(y)) or x == y for x, y in zip(got, want, strict=True)
        )
