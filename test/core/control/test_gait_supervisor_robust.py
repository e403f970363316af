"""The robust supervisor's regime hysteresis at the flat threshold, and the DCLF law taking the
reference's regime (the robust walker), against the paper's rules."""

from __future__ import annotations

import pytest

from walker_ros.core.control.dclf import DclfParams, dclf_step_command
from walker_ros.core.control.gait_supervisor import GaitSupervisor, SupervisorParams
from walker_ros.core.gait.nominal_gait import nominal_gait
from walker_ros.core.gait.step_map import next_theta_dot_mid, push_off_for


def _regimes(mode, estimates, td=-0.37):
    sup = GaitSupervisor(SupervisorParams(reference_mode=mode))
    return [sup.update(k, td, est, -0.75).regime for k, est in enumerate(estimates)]


def test_noise_at_the_flat_threshold_does_not_flip_the_robust_gait():
    # ground at the flat threshold (0.0005) seen through a noisy estimate (its spread at 1e-3 rad
    # sensor noise: about 1.2e-4 rad); the band is 0.0001 .. 0.0009
    noisy = [0.0, 0.0004, 0.0006, 0.00085, 0.0003, 0.00015, 0.00055, 0.0008]
    assert set(_regimes("robust", noisy)) == {"push_off"}
    # ... leaving the band is a regime change, even though the estimate moved less than the
    # slope-change threshold (0.002) from the slope the reference was made for
    assert _regimes("robust", [0.0, 0.0008, 0.0016]) == ["push_off", "push_off", "step_length"]
    assert _regimes("robust", [0.0016, 0.0008, -0.0002]) == ["step_length"] * 2 + ["push_off"]


@pytest.mark.parametrize("downhill", [0.0016, 0.005, 0.02, 0.05])
@pytest.mark.parametrize("level", [0.0, 5e-17, -5e-17, 3e-20])
def test_level_ground_after_downhill_is_the_push_off_regime_whatever_the_rounding(downhill, level):
    # an estimate of exactly level ground carries rounding of either sign; the band around the
    # flat threshold must not reach it, or the step-length law (whose passive reference on
    # level ground is a standstill) is kept after downhill -> flat
    assert (
        _regimes("robust", [downhill, downhill, level, level])
        == ["step_length"] * 2 + ["push_off"] * 2
    )


def test_a_hysteresis_band_reaching_level_ground_is_refused_with_its_bounds():
    p = SupervisorParams()
    assert p.regime_hysteresis_rad < p.flat_slope_threshold_rad
    with pytest.raises(ValueError, match=r"regime_hysteresis_rad: 0\.0005 must be below"):
        SupervisorParams(regime_hysteresis_rad=0.0005, flat_slope_threshold_rad=0.0005)
    # the paper's modes do not use the band
    SupervisorParams(reference_mode="eq21", regime_hysteresis_rad=0.0005)


def test_the_paper_supervisor_keeps_its_rules():
    assert _regimes("eq21", [0.0, 0.0008, 0.0016]) == ["push_off"] * 3  # moved < 0.002
    assert _regimes("eq21", [0.0016, 0.0004]) == ["step_length"] * 2


def test_the_law_takes_the_reference_regime_when_given():
    p = DclfParams(lambda_=0.5)
    nom = nominal_gait(0.0)
    # a noisy estimate just above the flat threshold under a push-off reference
    cmd = dclf_step_command(3, -0.30, nom.theta_dot_ideal, 0.0007, nom.phi_ideal, p, "push_off")
    assert cmd.regime == "push_off" and not cmd.saturated
    assert cmd.push_off == pytest.approx(
        push_off_for(-0.30, nom.phi_ideal, cmd.theta_dot_target, 0.0007), abs=1e-15
    )
    assert next_theta_dot_mid(-0.30, cmd.phi_strike, cmd.push_off, 0.0007) == pytest.approx(
        cmd.theta_dot_target, abs=1e-12
    )
    # the paper's rule decides on the estimate alone: the step-length law, which cannot speed
    # the walker up on nearly flat ground and saturates
    paper = dclf_step_command(3, -0.30, nom.theta_dot_ideal, 0.0007, nom.phi_ideal, p)
    assert paper.regime == "step_length" and paper.saturated
    with pytest.raises(ValueError, match="regime"):
        dclf_step_command(3, -0.30, -0.37, 0.0, -0.75, p, "hover")
