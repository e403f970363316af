"""The compiled integrator and torque refinement against their pure-Python references."""

from __future__ import annotations

import numpy as np
import pytest

from walker_ros.core import events as ev
from walker_ros.core import rk4_kernel, swing_control
from walker_ros.core.integrator import integrate, integrate_python, integrate_traced
from walker_ros.core.model import WalkerState

pytestmark = pytest.mark.skipif(not rk4_kernel.AVAILABLE, reason="numba not installed")


def _random_cases(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        s = WalkerState(
            rng.uniform(-0.35, 0.35),
            rng.uniform(-0.7, -0.05),
            rng.uniform(-0.7, 0.7),
            rng.uniform(-1.5, 1.5),
        )
        yield s, rng.uniform(-0.03, 0.03), rng.uniform(-3.0, 3.0), rng.uniform(1e-3, 3.0)


def _appender(rows: list):
    return lambda t, x: rows.append((t, *x))


def test_theta_fall_constant_is_the_events_one():
    assert rk4_kernel.THETA_FALL_RAD == ev.THETA_FALL_RAD


@pytest.mark.parametrize("phase", ["to_strike", "to_mid_stance"])
def test_compiled_integration_is_bit_identical_to_the_python_loop(phase):
    hits = 0
    for s, slope, tau, duration in _random_cases(1500, 7 if phase == "to_strike" else 8):
        first = (
            ev.watch("strike", ev.swing_foot_contact)
            if phase == "to_strike"
            else ev.watch("mid", ev.mid_stance)
        )
        events = (
            first,
            ev.watch("back", ev.fell_backward),
            ev.watch_flight("flight", slope),
            ev.watch("down", ev.hip_down),
        )
        assert all(e.code is not None for e in events)
        seen_c: list[tuple] = []
        seen_p: list[tuple] = []
        c = integrate(s, duration, slope, tau, events, observer=_appender(seen_c))
        p = integrate_python(s, duration, slope, tau, events, observer=_appender(seen_p))
        assert c.event == p.event
        assert (*c.state, c.elapsed) == (*p.state, p.elapsed)  # exactly, not approximately
        assert seen_c == seen_p
        hits += c.event is not None
    assert hits > 300  # the event location was exercised, not only whole segments


def test_traced_rows_are_what_an_observer_sees():
    s, slope = WalkerState(0.0, -0.4, 0.3, -0.6), 0.009
    events = (ev.watch("strike", ev.swing_foot_contact),)
    rows: list[tuple] = []
    res = integrate(s, 0.05, slope, 0.2, events, observer=lambda t, x: rows.append((t, *x)))
    res2, trace = integrate_traced(s, 0.05, slope, 0.2, events)
    assert res == res2 and trace.tolist() == [list(r) for r in rows] and len(rows) == 13


def test_uncoded_event_functions_still_integrate_in_python():
    s = WalkerState(0.1, -0.4, 0.2, 0.0)
    custom = (ev.Event("tilt", lambda x: -x.theta - 0.05, +1),)
    assert custom[0].code is None
    res = integrate(s, 2.0, 0.0, 0.0, custom)
    assert res.event == "tilt" and abs(res.state.theta + 0.05) < 1e-12


def test_compiled_refinement_equals_its_interpreted_source():
    """refine_torque run as compiled code and as the Python function it was compiled from (whose
    inner calls go to the same compiled integrator) returns the same torque."""
    dt = 0.015662
    rng = np.random.default_rng(3)
    struck = 0
    for _ in range(300):
        th = rng.uniform(-0.2, 0.0)
        args = (th, rng.uniform(-0.45, -0.3), rng.uniform(-0.4, 0.2), rng.uniform(-1.0, 0.5))
        phi_end = args[2] + rng.uniform(-0.02, 0.02)
        phi_strike = 2.0 * th + rng.uniform(-0.05, 0.0)
        tau0 = rng.uniform(-2.0, 2.0)
        rest = (dt, 0.009, tau0, phi_end, phi_strike, 500.0, 1 / 256)
        compiled = swing_control.refine_torque(*args, *rest)
        interpreted = swing_control.refine_torque.py_func(*args, *rest)
        assert compiled == interpreted
        struck += args[2] - 2.0 * args[0] > -0.05
    assert struck > 10
