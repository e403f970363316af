"""The fast single-walker loop equals the integrated closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.closed_loop_runs import pushed_dclf_rows

from walker_ros.core.gait.poincare import passive_gait
from walker_ros.core.sim import fast_loop


@pytest.mark.parametrize(("impulse", "lam"), [(0.03, 0.5), (-0.025, 0.2), (0.08, 0.7)])
def test_fast_loop_equals_the_integrated_closed_loop(impulse, lam):
    slope = 0.009
    rows = pushed_dclf_rows(impulse, lam, slope)
    g = passive_gait(slope)
    td0 = rows[0].theta_dot_mid + impulse * math.cos(slope)  # before the push
    run = fast_loop.walk(td0, rows[0].theta_dot_ref, g.phi_strike, slope, lam, 8, impulse)
    assert not run.fell
    assert np.max(np.abs(np.array(run.theta_dot_mid) - [r.theta_dot_mid for r in rows])) < 1e-9
    assert np.max(np.abs(np.array(run.phi_strike) - [r.phi_strike for r in rows[:-1]])) < 1e-9


def test_the_rate_has_one_source():
    """``lambda_`` if given, else ``params.lambda_``: the Newton path, the full law and the batch
    all contract V by the same 1 - lambda."""
    from walker_ros.core.control.dclf import DclfParams
    from walker_ros.core.sim import batch

    slope = 0.009
    g = passive_gait(slope)
    ref = g.theta_dot_mid
    for lam_arg, params in [(0.3, DclfParams(lambda_=0.7)), (None, DclfParams(lambda_=0.3))]:
        run = fast_loop.walk(ref, ref, g.phi_strike, slope, lam_arg, 6, 0.03, params)
        e = np.array(run.theta_dot_mid) - ref
        assert np.allclose(e[1:] ** 2 / e[:-1] ** 2, 0.7, rtol=0, atol=1e-9)
        b = batch.walk_downhill(
            np.array([ref]), np.array([ref]), np.array([g.phi_strike]), slope, lam_arg, 6,
            np.array([0.03]), params,
        )  # fmt: skip
        assert np.max(np.abs(b.theta_dot_mid[0] - run.theta_dot_mid)) < 1e-12
