"""Passive gaits on their continued branches, against Garcia et al. (1998) and an independent
DOP853 computation (``test/reference_dop853.py``, written in this test suite from the equations).

What is checked independently: the fixed points and eigenvalues at slopes along both period-one
branches and the period-2/-4 gaits (DOP853 Newton started from ours), the branch identity
(a separate natural continuation in small slope steps, and the published fixed points), the flip
onsets (the DOP853 eigenvalue crossing -1 bracketed), the stability of each kind of gait (the
passive walker simulated from near it settles on it), and where the period-one branches end
(the DOP853 orbit touches the edge of eq. 9 there)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import reference_dop853 as ref

from walker_ros.core.gait import poincare
from walker_ros.core.gait.poincare import (
    GARCIA_1998,
    SLOPE_MIN_RAD,
    NoGait,
    branch_data,
    branch_summary,
    first_flip,
    gait_table,
    passive_gait,
    periodic_gait,
)
from walker_ros.core.gait.stride import stride_map

# Garcia 1998 (model notes), slope 0.009, state just after heel strike.
GARCIA = {
    "long": {
        "theta": 0.20031090049483,
        "theta_dot": -0.19983247291764,
        "step_time": 3.8825,
        "phi_dot": -0.01582299994903,
        "eig": -0.19120868949940 + 0.55633363687106j,
    },
    "short": {
        "theta": 0.19393736960624,
        "theta_dot": -0.20386692731962,
        "step_time": 3.096,
        "eig_real": (4.00, 0.46),
    },
}


def _flip(gait: str) -> float:
    flip = first_flip(gait)
    assert flip is not None
    return flip.slope_rad


def _end(gait: str):
    return next(e for e in branch_data(gait).events if e.kind == "end")


# -- the published gaits at slope 0.009 --------------------------------------------------------


@pytest.mark.parametrize("gait", ["long", "short"])
def test_fixed_point_matches_garcia(gait):
    g = passive_gait(0.009, gait)
    assert g.gait == gait
    assert abs(g.theta - GARCIA[gait]["theta"]) < 1e-9
    assert abs(g.theta_dot - GARCIA[gait]["theta_dot"]) < 1e-9
    assert abs(g.phi - 2 * g.theta) < 1e-15
    # Garcia's step times are printed to 4-5 digits only.
    assert abs(g.step_time - GARCIA[gait]["step_time"]) < 1e-3


def test_long_gait_phi_dot_and_midstance_velocity():
    g = passive_gait(0.009, "long")
    assert abs(g.phi_dot - GARCIA["long"]["phi_dot"]) < 1e-9
    assert abs(g.theta_dot_mid - (-0.05938)) < 1e-5  # notes: about -0.05938
    assert abs(g.step_length - 0.398) < 1e-3


def test_eigenvalues_against_published():
    """Long gait: |lambda| ~ 0.59, complex pair; short gait: about 4.00 and 0.46.

    The notes print -0.19120868949940 +- 0.55633363687106i for the long gait. Both this package
    and the independent DOP853 computation give -0.190100 +- 0.557599i, 1.1e-3 away; the printed
    digits do not belong to this model's stride map, so the published value is checked to 2e-3
    and the 1e-6 comparison is made against the independent integration (below).
    """
    long = passive_gait(0.009, "long")
    e = max(long.eigenvalues, key=lambda z: z.imag)
    assert abs(e - GARCIA["long"]["eig"]) < 2e-3
    assert abs(abs(e) - 0.59) < 0.005
    assert long.stable
    short = passive_gait(0.009, "short")
    mags = sorted((abs(z) for z in short.eigenvalues), reverse=True)
    assert abs(mags[0] - 4.00) < 0.01 and abs(mags[1] - 0.46) < 0.01
    assert not short.stable


# -- both period-one branches against DOP853 --------------------------------------------------

BRANCH_SLOPES = [1e-4, 0.003, 0.009, 0.012, 0.018, 0.022, 0.03, 0.1, 0.2]


@pytest.mark.parametrize("slope", BRANCH_SLOPES)
@pytest.mark.parametrize("gait", ["long", "short"])
def test_branch_points_are_dop853_fixed_points(gait, slope):
    g = passive_gait(slope, gait)
    x, eig = ref.fixed_point_n(slope, [g.theta, g.theta_dot])
    assert abs(g.theta - x[0]) < 1e-10 and abs(g.theta_dot - x[1]) < 1e-10
    _, step_time, td_mid = ref.stride(x, slope)
    assert abs(g.step_time - step_time) < 1e-8
    assert abs(g.theta_dot_mid - td_mid) < 1e-9
    ours = sorted(g.eigenvalues, key=lambda z: (z.real, z.imag))
    theirs = sorted(eig, key=lambda z: (z.real, z.imag))
    for a, b in zip(ours, theirs, strict=True):
        assert abs(a - b) < 1e-6 * max(1.0, abs(b))


def test_branch_identity_by_an_independent_natural_continuation():
    """Newton at fixed slope, each from the last solution, in slope steps of 0.0005 from Garcia's
    fixed points up to 0.03 (through the flip of the long gait): both walks stay on the branch of
    their name, and the short gait at 0.03 is the one a fixed-guess Newton solve used to return
    as 'long'."""
    for gait in ("long", "short"):
        x = np.array(GARCIA_1998[gait])
        for slope in np.arange(0.0095, 0.03 + 1e-12, 0.0005):
            for _ in range(12):
                r = stride_map(x, slope) - x
                jac = np.empty((2, 2))
                for j in range(2):
                    d = np.zeros(2)
                    d[j] = 1e-6
                    jac[:, j] = (stride_map(x + d, slope) - stride_map(x - d, slope)) / 2e-6
                dx = np.linalg.solve(jac - np.eye(2), -r)
                x = x + dx
                if np.max(np.abs(dx)) < 1e-13:
                    break
            g = passive_gait(float(slope), gait)
            assert abs(g.theta - x[0]) < 1e-10 and abs(g.theta_dot - x[1]) < 1e-10
    long, short = passive_gait(0.03, "long"), passive_gait(0.03, "short")
    assert abs(long.theta_dot_mid - (-0.0878)) < 1e-4
    assert abs(short.theta_dot_mid - (-0.1348)) < 1e-4  # |eigenvalue| 6.5: the gait
    assert abs(short.eigenvalues[0] - 6.5488) < 1e-3
    assert long.eigenvalues[0].real < -1.0  # beyond the flip: an eigenvalue below -1


def test_branches_are_continuous_monotonic_and_distinct():
    for gait in ("long", "short"):
        d = branch_data(gait)
        assert np.all(np.diff(d.slope_rad) > 0)  # no fold: one gait of the branch per slope
        steps = np.hypot(np.diff(d.theta[:, 0]), np.diff(d.theta_dot[:, 0]))
        assert np.max(np.hypot(steps, np.diff(d.slope_rad))) < 2 * poincare._SETTINGS.h_max
        assert d.slope_rad[0] == pytest.approx(SLOPE_MIN_RAD)
    for slope in BRANCH_SLOPES:
        long, short = passive_gait(slope, "long"), passive_gait(slope, "short")
        assert long.theta - short.theta > 0.02 * long.theta  # the long gait takes longer steps
        assert long.step_time > short.step_time


def test_both_branches_tend_to_zero_as_the_cube_root_of_slope():
    """Garcia et al.: theta* ~ 0.970 slope^(1/3) for the long gait as slope -> 0."""
    g = passive_gait(SLOPE_MIN_RAD, "long")
    assert abs(g.theta / SLOPE_MIN_RAD ** (1 / 3) - 0.970) < 0.002
    s = passive_gait(SLOPE_MIN_RAD, "short")
    assert 0.9 < s.theta / SLOPE_MIN_RAD ** (1 / 3) < g.theta / SLOPE_MIN_RAD ** (1 / 3)


def test_stability_along_the_branches():
    long = branch_data("long")
    flip = _flip("long")
    assert np.all(long.stable[long.slope_rad < flip - 1e-9])
    assert not np.any(long.stable[long.slope_rad > flip + 1e-9])
    assert not np.any(branch_data("short").stable)  # the short gait is unstable everywhere
    assert branch_summary("long")["stable_on"] == [pytest.approx((SLOPE_MIN_RAD, flip), abs=1e-12)]


# -- where the period-one branches end ---------------------------------------------------------


@pytest.mark.parametrize("gait", ["long", "short"])
def test_branches_end_where_the_stance_foot_would_leave_the_ground(gait):
    end = _end(gait)
    assert 0.2 < end.slope_rad < 0.3
    assert "leave the ground" in end.note
    x = [end.theta, end.theta_dot]
    # the branch end is a fixed point of the independent map with eq. 9's flight margin zero
    xr, _ = ref.fixed_point_n(end.slope_rad, x)
    assert np.max(np.abs(xr - x)) < 1e-9
    assert abs(ref.flight_margin_at_strike(xr, end.slope_rad)) < 1e-9
    inside = passive_gait(end.slope_rad - 0.005, gait)
    assert ref.flight_margin_at_strike([inside.theta, inside.theta_dot], inside.slope_rad) > 0
    with pytest.raises(NoGait, match=r"exists for .* leave the ground"):
        passive_gait(end.slope_rad + 0.001, gait)


def test_no_gait_on_flat_uphill_or_below_the_continued_range():
    for slope in (0.0, -0.01):
        with pytest.raises(NoGait, match="downhill"):
            passive_gait(slope)
    with pytest.raises(NoGait, match="exists for"):
        passive_gait(0.5 * SLOPE_MIN_RAD)
    with pytest.raises(ValueError):
        passive_gait(0.009, "period2")


# -- the period-doubling cascade ---------------------------------------------------------------


def test_flip_of_the_long_gait_is_bracketed_by_the_dop853_eigenvalue():
    flip = _flip("long")
    assert 0.0150 < flip < 0.0152  # Garcia et al.: stable up to about 0.015
    flips = [e for e in branch_data("long").events if e.kind == "flip"]
    assert len(flips) == 1 and flips[0].slope_rad == flip  # one flip on the whole branch
    ev = flips[0].eigenvalues
    assert abs(min(z.real for z in ev) + 1.0) < 1e-6
    below, above = passive_gait(flip - 2e-5), passive_gait(flip + 2e-5)
    lo = min(ref.fixed_point_n(flip - 2e-5, [below.theta, below.theta_dot])[1].real)
    hi = min(ref.fixed_point_n(flip + 2e-5, [above.theta, above.theta_dot])[1].real)
    assert -1.0 < lo < -0.99 and -1.01 < hi < -1.0


@pytest.mark.parametrize("slope", [0.0155, 0.0165, 0.0175])
def test_period2_gait_against_dop853(slope):
    g = periodic_gait(slope, "period2")
    assert g.period == 2 and g.stable
    x = np.array([g.theta[0], g.theta_dot[0]])
    xr, eig = ref.fixed_point_n(slope, x, 2)
    assert np.max(np.abs(xr - x)) < 1e-10
    second = ref.stride_n(xr, slope, 1)  # the other stride of the orbit
    assert np.max(np.abs(second - [g.theta[1], g.theta_dot[1]])) < 1e-10
    assert np.max(np.abs(second - xr)) > 1e-3  # a true period-2 gait: the strides differ
    for a, b in zip(sorted(g.eigenvalues, key=abs), sorted(eig, key=abs), strict=True):
        assert abs(a - b) < 1e-6
    assert g.theta[0] > g.theta[1]  # listed from the longer step


def test_period4_onset_bracketed_and_period4_gait_against_dop853():
    onset = _flip("period2")
    assert _flip("long") < onset < 0.0180
    for slope, inside in ((onset - 2e-5, True), (onset + 2e-5, False)):
        g = periodic_gait(slope, "period2")
        _, eig = ref.fixed_point_n(slope, [g.theta[0], g.theta_dot[0]], 2)
        assert (min(eig.real) > -1.0) == inside
    g = periodic_gait(0.018, "period4")
    assert g.period == 4 and g.stable
    x = np.array([g.theta[0], g.theta_dot[0]])
    xr, _ = ref.fixed_point_n(0.018, x, 4)
    assert np.max(np.abs(xr - x)) < 1e-9
    assert np.max(np.abs(ref.stride_n(xr, 0.018, 2) - xr)) > 1e-3  # not a period-2 orbit


def test_onsets_follow_feigenbaum_scaling():
    """The flips of the period-1, -2, -4 and -8 branches: successive ratios of the gaps approach
    Feigenbaum's 4.669 (a check that the onsets are the cascade's)."""
    g1, g2, g3, g4 = (_flip(b) for b in ("long", "period2", "period4", "period8"))
    assert g1 < g2 < g3 < g4 < 0.0185
    d1, d2 = (g2 - g1) / (g3 - g2), (g3 - g2) / (g4 - g3)
    assert 4.0 < d2 < 5.0 and abs(d2 - 4.669) < abs(d1 - 4.669)


@pytest.mark.parametrize(
    ("slope", "gait", "period"),
    [(0.012, "long", 1), (0.0165, "period2", 2), (0.0180, "period4", 4)],
)
def test_passive_walker_settles_on_the_stable_gait_of_its_slope(slope, gait, period):
    """Simulated stride by stride from near the (unstable, beyond the flip) long gait, the passive
    walker ends on the gait the branches call stable there."""
    start = passive_gait(slope, "long")
    x = np.array([start.theta + 1e-4, start.theta_dot])
    for _ in range(600):
        x = stride_map(x, slope)
    orbit = [x]
    for _ in range(period - 1):
        orbit.append(stride_map(orbit[-1], slope))
    if period == 1:
        expected = [(start.theta, start.theta_dot)]
    else:
        orbit_gait = periodic_gait(slope, gait)
        expected = list(zip(orbit_gait.theta, orbit_gait.theta_dot, strict=True))
    for p in expected:
        assert min(np.max(np.abs(o - p)) for o in orbit) < 1e-8


def test_lookups_outside_a_doubled_branch_say_where_it_exists():
    with pytest.raises(NoGait, match=r"born at the flip of the long gait at slope 0\.0150"):
        periodic_gait(0.012, "period2")
    with pytest.raises(NoGait, match="exists for"):
        periodic_gait(0.0205, "period4")


def test_gait_table_follows_the_long_branch_until_it_loses_stability():
    slopes = [float(s) for s in np.arange(0.010, 0.0301, 0.002)]
    table = gait_table(slopes, "long")
    assert 2 <= len(table) < len(slopes)
    assert all(g.stable and g.gait == "long" for g in table[:-1])
    assert not table[-1].stable  # the last row is where stability is lost
    assert table[-2].slope_rad < _flip("long") < table[-1].slope_rad
    full = gait_table(slopes, "long", stop_when_unstable=False)
    assert len(full) == len(slopes)


def test_lookups_are_bit_identical_whatever_was_asked_first():
    """The stack's supervisor (which continues the long branch over 1e-5..0.05 at start) and an
    in-process walker_sim (which extends it as asked) must give the same reference bit for bit:
    branches are extended through fixed chunk boundaries. Each order runs in a fresh process,
    with the branch cache off: every process computes (a complete branch read back would answer
    every order alike; the cache has its own test, test_branch_cache.py)."""
    env = dict(os.environ, WALKER_ROS_BRANCH_CACHE="0")
    code = (
        "import sys\n"
        "from walker_ros.core.gait import poincare as P\n"
        "for s in sys.argv[1:]:\n"
        "    P.prepare() if s == 'prepare' else P.passive_gait(float(s))\n"
        "print(repr(P.passive_gait(0.0237).theta_dot_mid), repr(P.passive_gait(0.0031).theta))\n"
    )
    outs = {
        subprocess.run(
            [sys.executable, "-c", code, *order],
            capture_output=True,
            text=True,
            check=True,
            env=env,
        ).stdout
        for order in ([], ["prepare"], ["0.05", "0.0009"], ["0.0031", "0.1"])
    }
    assert len(outs) == 1, outs
