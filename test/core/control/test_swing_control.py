"""The swing controller's hip torque: smooth from tick to tick, the plan's continuous computed
torque in work, independent of the control rate, and the strike still where the DCLF law put it.

Every paper scenario is walked in the integrated closed loop at 200 Hz and 1 kHz; each step's
plan is integrated again with its continuous computed torque by DOP853 at 1e-12
(``helpers.continuous_torque``, not the package's integrator). Compared are the steps on which
the controller's model is the plant (slope estimate = true slope); on the step after a slope
change, before a strike has measured it, the plan is made for the wrong slope and the continuous
reference does not strike where commanded, so it is not the same experiment.
"""

from __future__ import annotations

import math
from functools import cache
from typing import ClassVar

import numpy as np
import pytest
from conftest import ROOT
from helpers.continuous_torque import continuous_swing

from walker_ros.core.control import swing_control
from walker_ros.core.control.swing_control import SwingController, horizon_correction
from walker_ros.core.dynamics.jit import AVAILABLE
from walker_ros.core.sim import closed_loop
from walker_ros.core.sim.closed_loop import LoopConfig, run_scenario
from walker_ros.core.sim.scenario import load_scenario

SCENARIOS = sorted((ROOT / "config" / "scenarios").glob("paper_*.yaml"))
RATES = (200.0, 1000.0)


class _RecordingController(SwingController):
    plans: ClassVar[list] = []

    def plan_step(self, step, phi_strike, theta_dot_mid, slope_est_rad, t_mid, phi, phi_dot):
        plan = super().plan_step(
            step, phi_strike, theta_dot_mid, slope_est_rad, t_mid, phi, phi_dot
        )
        self.plans.append((plan, phi, phi_dot))
        return plan


@cache
def walk(name: str, rate: float):
    """The run, its ticks (time, tau) and, per step with an exact model, (row, plan, ticks of
    the swing, continuous reference)."""
    ticks: list[tuple[float, float]] = []
    _RecordingController.plans = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(closed_loop, "SwingController", _RecordingController)
        res = run_scenario(
            load_scenario(ROOT / "config" / "scenarios" / f"{name}.yaml"),
            LoopConfig(control_rate_hz=rate),
            on_tick=lambda _k, t, _s, tau: ticks.append((t, tau)),
        )
    plans = list(_RecordingController.plans)
    assert not res.fell and len(plans) == len(res.rows) - 1
    t_all, tau_all = np.array(ticks).T
    steps = []
    for row, (plan, phi, phi_dot) in zip(res.rows[:-1], plans, strict=True):
        if abs(row.slope_est - row.slope_true) > 1e-9:
            continue
        swing = (t_all >= row.time) & (t_all < row.strike_time)
        ref = continuous_swing(plan, row.theta_dot_mid, phi, phi_dot, row.slope_true)
        steps.append((row, plan, t_all[swing] - row.time, tau_all[swing], ref))
    return res, steps


def _sign_changes(x: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.sign(x[1:]) * np.sign(x[:-1]) < 0)


@pytest.mark.parametrize("rate", RATES)
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_torque_changes_sign_only_where_the_continuous_computed_torque_does(path, rate):
    _, steps = walk(path.stem, rate)
    assert len(steps) >= 20
    for row, plan, t, tau, ref in steps:
        tau_ct = np.array([ref.torque(plan, x) for x in t])
        ours, theirs = _sign_changes(tau), _sign_changes(tau_ct)
        assert len(ours) == len(theirs), (row.step, ours, theirs)
        assert np.all(np.abs(ours - theirs) <= 1), (row.step, ours, theirs)


@pytest.mark.parametrize("rate", RATES)
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_torque_change_per_tick_is_of_the_order_of_the_continuous_torques(path, rate):
    """Over each swing (first controlled tick to the strike) the largest tick-to-tick change of
    the held torque is at most 3 times the largest change of the continuous computed torque over
    a tick (measured: at most 2.35 at 200 Hz, where the error the passive part of mid-stance's
    tick leaves is removed, 1.6 at 1 kHz; the torque that pinned phi every tick: ~150), and the
    torque stays within a few units of the continuous one."""
    _, steps = walk(path.stem, rate)
    for row, plan, t, tau, ref in steps:
        tau_ct = np.array([ref.torque(plan, x) for x in t])
        scale = np.abs(np.diff(tau_ct)).max()
        assert np.abs(np.diff(tau)).max() <= 3.0 * scale, row.step
        # away from the first ticks the held torque is the continuous one to a fraction of it
        later = t > 0.3
        if later.any():
            assert np.abs(tau - tau_ct)[later].max() <= 0.05 * np.abs(tau_ct).max() + 1e-3


@pytest.mark.parametrize("rate", RATES)
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_hip_work_per_step_is_the_continuous_computed_torques(path, rate):
    _, steps = walk(path.stem, rate)
    for row, _plan, _t, _tau, ref in steps:
        assert row.hip_work == pytest.approx(ref.hip_work, rel=0.01, abs=1e-6), row.step
        # and the continuous reference strikes where the step was commanded (same experiment)
        assert abs(ref.phi_strike - row.phi_command) < 1e-9


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_hip_work_and_cost_of_transport_do_not_depend_on_the_control_rate(path):
    slow, _ = walk(path.stem, 200.0)
    fast, _ = walk(path.stem, 1000.0)
    for key in ("hip_work", "cost_of_transport"):
        assert slow.summary[key] == pytest.approx(fast.summary[key], rel=0.01), key


@pytest.mark.parametrize("rate", RATES)
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_strike_lands_on_the_command(path, rate):
    res, _ = walk(path.stem, rate)
    for r in res.rows[:-1]:
        exact = abs(r.slope_est - r.slope_true) < 1e-9
        assert abs(r.phi_strike - r.phi_command) < (1e-9 if exact else 1e-5), r.step


def test_horizon_correction_brings_a_double_integrator_to_rest_at_the_horizon_end():
    """Re-solved every tick for the same end time, the first correction of the least-energy
    program cancels an error of e'' = -u exactly at the end (an independent closed-form ZOH
    simulation), whatever the partial last tick."""
    dt = 0.0157
    for end, e, e_dot in ((0.2, 1e-3, 0.1), (0.137, -2e-3, 0.05), (0.05, 0.0, -0.3)):
        t = 0.0
        while end - t > 1e-12:
            left = end - t
            u = horizon_correction(e + left * e_dot, e_dot, left, dt)
            h = min(dt, left)
            e, e_dot = e + h * e_dot - 0.5 * u * h * h, e_dot - u * h
            t += h
        assert abs(e) < 1e-15 and abs(e_dot) < 1e-13


@pytest.mark.skipif(not AVAILABLE, reason="numba not installed")
def test_compiled_strike_aim_equals_its_interpreted_source():
    """aim_strike run as compiled code and as the Python function it was compiled from (whose
    inner calls go to the same compiled integrator) returns the same torque."""
    dt = 0.015662
    rng = np.random.default_rng(3)
    aimed = 0
    for _ in range(300):
        th = rng.uniform(-0.2, 0.0)
        # the swing foot just ahead of the ground line, closing on it or not
        phi = 2.0 * th - rng.uniform(0.0, 0.03)
        args = (th, rng.uniform(-0.45, -0.3), phi, rng.uniform(-0.5, 0.5))
        phi_strike = phi + rng.uniform(-0.02, 0.0)
        tau0 = rng.uniform(-2.0, 2.0)
        rest = (dt, 0.009, tau0, phi_strike, 500.0, 1 / 256)
        compiled = swing_control.aim_strike(*args, *rest)
        interpreted = swing_control.aim_strike.py_func(*args, *rest)
        assert compiled == interpreted
        aimed += compiled != tau0
    assert 30 < aimed < 290


def test_time_to_strike_is_the_stance_time_of_the_plan():
    """From the mid-stance, the predicted time to the strike is eq. 17's t_mid2strike; from a
    later stance state on the same energy it is what is left of it."""
    from walker_ros.core.gait.step_map import stance_time, time_mid_to_strike

    td, phi, slope = -0.35, -0.7, 0.01
    total = time_mid_to_strike(td, phi, slope)
    assert swing_control.time_to_strike(0.0, td, phi, slope) == pytest.approx(total, rel=1e-12)
    theta = -0.1
    thd = -math.sqrt(td * td + 2.0 * (math.cos(slope) - math.cos(theta - slope)))
    gone = stance_time(td, theta, 0.0, slope)
    assert swing_control.time_to_strike(theta, thd, phi, slope) == pytest.approx(
        total - gone, rel=1e-10
    )


@pytest.mark.skipif(not AVAILABLE, reason="numba not installed: the same functions run interpreted")
def test_the_compiled_stance_prediction_is_the_interpreted_one_bit_for_bit():
    """``_stance_rk4`` and ``_stance_ahead`` (six calls a tick) compiled against their own Python
    bodies, over random stance states, steps and slopes."""
    rk4, ahead = swing_control._stance_rk4, swing_control._stance_ahead
    rng = np.random.default_rng(7)
    for _ in range(20000):
        th, thd = rng.uniform(-0.6, 0.6), rng.uniform(-1.5, 0.2)
        h, slope = rng.uniform(1e-5, 0.6), rng.uniform(-0.1, 0.1)
        assert rk4(th, thd, h, slope) == rk4.py_func(th, thd, h, slope)
        n = max(1, math.ceil(h / 0.05))
        want = (th, thd)
        for _ in range(n):
            want = rk4.py_func(*want, h / n, slope)
        assert ahead(th, thd, h, slope) == want
