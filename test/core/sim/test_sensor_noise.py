"""Sensor noise as a scenario key and a walker_sim option, the stance fit that makes the default
walker robust to it (against an independent DOP853 integration), and random terrain at 1e-3 rad
(5 seeds x 1,000 steps: before the stance fit every one of them fell)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from scipy.integrate import solve_ivp

from walker_ros.core.control.stance_speed import HalfStanceSamples
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.random_terrain import TerrainSpec, random_terrain
from walker_ros.core.sim.scenario import ScenarioError, parse_scenario

TICK = math.sqrt(9.81) / 200.0  # 200 Hz in units of sqrt(l / g)


def test_noise_is_a_scenario_key_with_a_range():
    scn = parse_scenario({"steps": 3, "sensor_noise_std_rad": 0.001, "sensor_noise_seed": 4})
    assert (scn.sensor_noise_std_rad, scn.sensor_noise_seed) == (0.001, 4)
    assert parse_scenario({"steps": 3}).sensor_noise_std_rad is None
    for bad in ({"sensor_noise_std_rad": -1e-3}, {"sensor_noise_std_rad": 0.2},
                {"sensor_noise_std_rad": "a"}, {"sensor_noise_seed": -1},
                {"sensor_noise_seed": 1.5}, {"sensor_noise_seed": 2**31}):  # fmt: skip
        with pytest.raises(ScenarioError, match="sensor_noise"):
            parse_scenario({"steps": 3, **bad})
    res = run_scenario(parse_scenario({"steps": 2, "sensor_noise_std_rad": 2e-4}))
    assert res.summary["sensor_noise_std_rad"] == 2e-4


def _sim(*args, cwd=ROOT):
    return subprocess.run(
        [sys.executable, "-m", "walker_ros.cli.sim", *args], capture_output=True, text=True,
        cwd=cwd,
    )  # fmt: skip


def test_walker_sim_takes_noise_and_seed_and_refuses_a_bad_one_in_one_line(tmp_path):
    scn = ROOT / "config/scenarios/paper_1_push.yaml"
    p = _sim("--scenario", str(scn), "--out", str(tmp_path / "a"), "--steps", "3",
             "--sensor-noise", "0.0005", "--seed", "3")  # fmt: skip
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert (s["sensor_noise_std_rad"], s["sensor_noise_seed"]) == (0.0005, 3)
    assert "sensor_noise_std_rad: 0.0005" in (tmp_path / "a" / "scenario.yaml").read_text()
    for bad in (("--sensor-noise", "0.5"), ("--sensor-noise", "-0.1"), ("--seed", "-2")):
        p = _sim("--scenario", str(scn), "--out", str(tmp_path / "b"), *bad)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and "Traceback" not in p.stderr, p.stderr


def _stance(theta_0: float, theta_dot_0: float, slope: float, n: int):
    """Tick times and the exact stance angle and rate (DOP853 on theta'' = sin(theta - slope))."""
    sol = solve_ivp(lambda t, y: [y[1], math.sin(y[0] - slope)], (0.0, n * TICK + 0.1),
                    [theta_0, theta_dot_0], method="DOP853", rtol=1e-12, atol=1e-14,
                    dense_output=True)  # fmt: skip
    t = 0.004 + TICK * np.arange(n)
    return t, sol.sol


@pytest.mark.parametrize(
    ("slope", "theta_0", "theta_dot_0"),
    [(0.019, 0.26, -0.22), (-0.02, 0.37, -0.45), (0.0, 0.3, -0.3)],
)
def test_the_half_stance_fit_against_dop853(slope, theta_0, theta_dot_0):
    t, sol = _stance(theta_0, theta_dot_0, slope, 100)
    t_eval = t[-1] + 0.006
    exact = HalfStanceSamples(1e-3)
    for ti in t:
        exact.add(ti, sol(ti)[0])
    f = exact.fit(t_eval, slope + 0.003)  # a slope guess 0.003 off: only cos(slope) uses it
    assert abs(f.slope_rad - slope) < 2e-5 and abs(f.theta_dot - sol(t_eval)[1]) < 2e-5
    # with noise of 1e-3 rad on every angle, errors within the stated standard deviations
    z_slope, z_rate = [], []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        h = HalfStanceSamples(1e-3)
        for ti in t:
            h.add(ti, sol(ti)[0] + 1e-3 * rng.normal())
        f = h.fit(t_eval, slope)
        z_slope.append((f.slope_rad - slope) / math.sqrt(f.slope_variance))
        z_rate.append((f.theta_dot - sol(t_eval)[1]) / math.sqrt(f.theta_dot_variance))
    for z in (np.array(z_slope), np.array(z_rate)):
        assert abs(z.mean()) < 0.6 and 0.6 < z.std() < 1.5
    # far more precise than one rate sample (noise 1e-2)
    assert math.sqrt(f.theta_dot_variance) < 3e-3 and math.sqrt(f.slope_variance) < 2e-3


# Before the stance fit each of these fell within 1,000 steps (at steps 490, 7, 573, 533, 821);
# the in-process loop now reads the state filter (stance_filter.py), and this holds the same five
# seeds against a fall. Trips are not asserted here: at 1e-3 rad some seeds still dip past the
# allowance at valleys (walker_sweep --sweeps noise counts them).
@pytest.mark.parametrize("seed", [0, 1, 3, 5, 8])
def test_random_terrain_at_1e3_rad_walks_1000_steps(seed):
    data = random_terrain(seed, TerrainSpec(steps=1000))
    data["sensor_noise_std_rad"], data["sensor_noise_seed"] = 1e-3, seed
    res = run_scenario(parse_scenario(data))
    assert not res.fell, (res.summary["steps_walked"], res.fall_reason)
    assert res.summary["steps_walked"] == 1000
