"""The Kalman filter of the walker state (stance_filter.py) against the true state of an
independent DOP853 integration of eq. 4 with a held torque per tick, through a heel strike onto a
new slope (eq. 6-8 applied here by hand) and a push at mid-stance; and no filter without noise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import walker_ros.core.sim.closed_loop as closed_loop
from walker_ros.core.control.stance_filter import FilterParams, StanceSwingFilter
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.sim.scenario import parse_scenario

TICK = math.sqrt(9.81) / 200.0  # 200 Hz in units of sqrt(l / g)
SIGMA = 1e-3


def _eq4(slope: float, tau: float):
    def f(_t, y):
        th, thd, ph, phd = y
        return [
            thd,
            math.sin(th - slope),
            phd,
            math.sin(ph) * (thd * thd - math.cos(th - slope)) + math.sin(th - slope) - tau,
        ]

    return f


def _tick(y, slope: float, tau: float, h: float = TICK):
    sol = solve_ivp(_eq4(slope, tau), (0.0, h), y, method="DOP853", rtol=1e-12, atol=1e-14)
    return list(sol.y[:, -1])


def _torque(n: int) -> float:
    return 0.4 * math.sin(0.07 * n) - 0.1


def _truth(
    n_ticks: int,
    slope: float,
    strike_at: int | None = None,
    push_off: float = 0.0,
    new_slope: float = 0.0,
):
    """True states at the tick starts (and the strike: tick index, time offset, new slope)."""
    y = [0.2, -0.27, 0.4, -0.3]
    out = []
    for n in range(n_ticks):
        out.append(WalkerState(*y))
        if strike_at is not None and n == strike_at:
            # part of the tick with the torque, the strike (eq. 6-8), the rest without torque
            # (the simulator's torque program ends at the strike)
            y = _tick(y, slope, _torque(n), 0.4 * TICK)
            th, thd, ph, _ = y
            thd_p = thd * math.cos(ph) + push_off * math.sin(ph)
            y = [th - ph + (new_slope - slope), thd_p, -ph, (1.0 - math.cos(ph)) * thd_p]
            slope = new_slope
            y = _tick(y, slope, 0.0, 0.6 * TICK)
        else:
            y = _tick(y, slope, _torque(n))
    return out


def _run(truth, seed: int, slope_prior: float, strike=None):
    rng = np.random.default_rng(seed)
    f = StanceSwingFilter(FilterParams(SIGMA))
    errs, sds = [], []
    for n, s in enumerate(truth):
        z = WalkerState(
            s.theta + SIGMA * rng.normal(),
            s.theta_dot + 10 * SIGMA * rng.normal(),
            s.phi + SIGMA * rng.normal(),
            s.phi_dot + 10 * SIGMA * rng.normal(),
        )
        t = n * TICK
        if n == 0:
            f.start(t, z, slope_prior, 1e-4)
        else:
            e = f.tick(t, z)
            errs.append(np.array(e) - np.array(s))
            sds.append(np.sqrt(np.diag(f.cov))[[0, 1, 2, 3]])
        f.hold(_torque(n))
        if strike is not None and n == strike[0]:
            f.strike(t + 0.4 * TICK, strike[1], strike[2], 1e-6)
    return np.array(errs), np.array(sds), f


def test_the_filter_tracks_the_true_state_within_its_stated_deviations():
    truth = _truth(180, 0.01)
    rms, z_end = [], []
    for seed in range(12):
        errs, sds, f = _run(truth, seed, 0.013)  # slope prior 0.003 off (std 0.01)
        rms.append(np.sqrt((errs[60:] ** 2).mean(axis=0)))
        z_end.append(errs[-1] / sds[-1])
        assert abs(f.slope_rad - 0.01) < 5.0 * math.sqrt(f.slope_variance)
    rms = np.mean(rms, axis=0)
    z = np.array(z_end)
    # theta, phi well below one sample's 1e-3; the rates some 20 times below their 1e-2
    assert rms[0] < 5e-4 and rms[2] < 5e-4, rms
    assert rms[1] < 1e-3 and rms[3] < 1e-3, rms
    assert np.all(np.abs(z.mean(axis=0)) < 1.0) and np.all(z.std(axis=0) < 1.6), z


def test_the_filter_follows_a_strike_onto_a_new_slope():
    # strike at tick 90 with push-off 0.05 onto slope 0.025; the filter is told the old slope
    # (a strike's chord measurement can miss the change) and must learn it from the motion
    truth = _truth(200, 0.01, strike_at=90, push_off=0.05, new_slope=0.025)
    for seed in range(4):
        errs, sds, f = _run(truth, seed, 0.01, strike=(90, 0.05, 0.01))
        after = errs[150:]
        assert np.all(np.abs(after) < 5.0 * sds[150:] + 1e-12), np.max(np.abs(after) / sds[150:])
        assert abs(f.slope_rad - 0.025) < 2e-3


def test_a_push_at_mid_stance_is_taken_up():
    truth = _truth(60, 0.01)
    rng = np.random.default_rng(3)
    f = StanceSwingFilter(FilterParams(SIGMA))
    s0 = truth[0]
    f.start(0.0, s0, 0.01, 1e-6)
    for n in range(1, 40):
        s = truth[n]
        f.tick(
            n * TICK,
            WalkerState(
                s.theta + SIGMA * rng.normal(),
                s.theta_dot + 10 * SIGMA * rng.normal(),
                s.phi,
                s.phi_dot,
            ),
        )
        f.hold(_torque(n))
    # a push the single rate sample cannot show (0.012 < 3 x 1e-2): afterwards the angles do
    t = 40 * TICK
    y = _tick(list(truth[39]), 0.01, _torque(39))
    impulse = 0.012
    d = -impulse * math.cos(y[0] - 0.01)
    y = [y[0], y[1] + d, y[2], y[3] + d * (1.0 - math.cos(y[2]))]
    speed = f.mid_stance(t, WalkerState(y[0], y[1] + 10 * SIGMA * rng.normal(), y[2], y[3]))
    assert abs(speed - (y[1] - d)) < 3e-3  # not seen at the instant: the prediction
    for n in range(41, 100):
        y = _tick(y, 0.01, _torque(n - 1))  # the true state at tick n
        f.tick(
            n * TICK,
            WalkerState(y[0] + SIGMA * rng.normal(), y[1] + 10 * SIGMA * rng.normal(), y[2], y[3]),
        )
        f.hold(_torque(n))
    assert abs(f.state().theta_dot - y[1]) < 4.0 * math.sqrt(f.theta_dot_variance)
    assert math.sqrt(f.theta_dot_variance) < 2e-3


def test_no_noise_no_filter(monkeypatch):
    def refuse(*_a, **_k):
        raise AssertionError("a filter was made for a noise-free run")

    monkeypatch.setattr(closed_loop, "StanceSwingFilter", refuse)
    res = closed_loop.run_scenario(parse_scenario({"steps": 2}))
    assert not res.fell
    with pytest.raises(ValueError):
        StanceSwingFilter(FilterParams(0.0))


def test_the_compiled_update_is_the_textbook_kalman_update():
    """``update_kernel`` (Cholesky gain, Joseph form) against the Kalman update written out here
    with numpy's dense algebra (Simon 2006, eq. 5.19): K = P H^T (H P H^T + R)^-1,
    x + K (z - H x), (I - K H) P (I - K H)^T + K R K^T, and the innovation's log-likelihood
    -(y^T S^-1 y + ln det S) / 2, over random states, covariances and measurements."""
    from walker_ros.core.control.stance_filter import update_kernel

    h = np.array([[1.0, 0, 0, 0, 1], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, 1, 0]])
    rng = np.random.default_rng(11)
    for _ in range(500):
        a = rng.normal(size=(5, 5)) * 10 ** rng.uniform(-4, -1, size=5)
        p = a @ a.T + 1e-10 * np.eye(5)
        x = rng.normal(size=5) * 0.3
        s_ang = 10 ** rng.uniform(-4, -2)
        r = np.array([s_ang**2, (10 * s_ang) ** 2, s_ang**2, (10 * s_ang) ** 2])
        z = h @ x + rng.normal(size=4) * np.sqrt(r) * 3
        xk, pk, llk = update_kernel(x, p, z, r)
        s = h @ p @ h.T + np.diag(r)
        k = p @ h.T @ np.linalg.inv(s)
        y = z - h @ x
        ikh = np.eye(5) - k @ h
        p_ref = ikh @ p @ ikh.T + k @ np.diag(r) @ k.T
        ll_ref = -0.5 * (y @ np.linalg.solve(s, y) + np.log(np.linalg.det(s)))
        scale = np.sqrt(np.outer(np.diag(p), np.diag(p)))
        assert np.max(np.abs(xk - (x + k @ y))) < 1e-12
        assert np.max(np.abs(pk - p_ref) / scale) < 1e-9
        assert llk == pytest.approx(ll_ref, rel=1e-9, abs=1e-9)
