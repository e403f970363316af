"""The package's one root finder (Illinois regula falsi, core/dynamics/roots.py) against roots
known in closed form and scipy's brentq."""

from __future__ import annotations

import math

import pytest
from scipy.optimize import brentq

from walker_ros.core.dynamics.roots import illinois, narrow, trial


@pytest.mark.parametrize(
    ("f", "lo", "hi"),
    [
        (lambda x: math.cos(x) - x, 0.0, 1.0),
        (lambda x: x**3 - 2.0, 0.0, 3.0),  # 2 ** (1 / 3)
        (lambda x: math.exp(x) - 10.0, -5.0, 5.0),  # ln 10: a secant that keeps one end
        (lambda x: math.tanh(50.0 * (x - 0.3)), -1.0, 2.0),  # nearly a step
    ],
)
def test_illinois_finds_the_zero_in_few_evaluations(f, lo, hi):
    calls = []

    def g(x):
        calls.append(x)
        return f(x), x

    x, payload = illinois(g, lo, hi, f(lo), f(hi), None, 80, 1e-15, 0.0)
    assert payload == x == calls[-1]
    assert x == pytest.approx(brentq(f, lo, hi, xtol=1e-15, rtol=1e-15), abs=4e-15)
    assert len(calls) < 40  # plain regula falsi never closes the bracket of the one-sided ones


def test_narrow_keeps_a_bracket_and_halves_the_end_kept_twice():
    b = (0.0, 1.0, -1.0, 1.0, 0)
    x = trial(b)
    assert x == 0.5
    b, done = narrow(b, 0.5, -0.5, 0.0, 0.0)  # same sign as lo: lo moves
    assert b == (0.5, 1.0, -0.5, 1.0, -1) and not done
    b, done = narrow(b, 0.7, -0.1, 0.0, 0.0)  # lo moves again: hi's value is halved
    assert b == (0.7, 1.0, -0.1, 0.5, -1) and not done
    assert narrow(b, 0.8, 0.0, 0.0, 0.0)[1]  # an exact zero stops
    assert narrow(b, 0.8, 1e-3, 0.0, 1e-2)[1]  # a value below f_tol stops
    assert narrow((0.0, 1e-16, -1.0, 1.0, 0), 5e-17, 0.3, 1e-15, 0.0)[1]  # a narrow bracket
