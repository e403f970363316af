"""Gait-transition supervisor (paper sec. 3.5): disturbance rejection versus gait transition.

At each mid-stance it looks at the slope estimate and the velocity error:

- a slope change (the estimate moved by more than ``slope_change_threshold_rad`` from the slope the
  reference was made for) is a *transition*: the reference becomes the gait of the new slope;
- a large velocity error on an unchanged slope is a *disturbance*: the reference is held and the
  DCLF law rejects it;
- otherwise the walker is *tracking*.

The reference mid-stance velocity on downhill ground comes from ``reference_mode``:
``eq21`` theta'_ideal = -(0.144 |phi_k-| + 0.0017) (a fit to passive gaits, using the last strike
angle); ``exact`` the mid-stance velocity of the passive long-period gait at the estimated slope,
from its continued branch (``poincare.passive_gait``); ``fixed`` the value chosen at the start.
Flat and uphill ground (estimate <= ``flat_slope_threshold_rad``) use the human-like nominal gait
with push-off.

Where no stable period-one passive gait exists (beyond the flip at slope 0.01509, where period-2
gaits take over) ``exact`` keeps the long-period orbit, now unstable, as the reference: it is still
the passive period-one orbit of that slope (in steady state the stance motion and the step angle
are the passive ones), the DCLF law holds it (the step-to-step map is controlled, the passive
instability does not enter), and it joins the stable branch continuously. Measured in the closed
loop (README, "Passive gaits over slope"): the same convergence as eq. 21 and the same hip work
within the step-to-step spread, where the short-period orbit an uncontinued Newton solve returned
cost 5-10 times more. Beyond the end of the long branch (slope 0.2598, where its stance foot would
leave the ground) it falls back to eq. 21, and says so in the reason.
``robust`` (the default walker, whose push-off is chosen at contact) is eq. 21 with one change:
it keeps its regime while the estimate is within ``regime_hysteresis_rad`` of the flat threshold,
and a regime change outside that band is a transition even when the estimate moved less than
``slope_change_threshold_rad`` (sensor noise at the threshold must not flip the gait).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from walker_ros.core.control.dclf import DclfParams
from walker_ros.core.declared import check_fields, declared, declared_as
from walker_ros.core.gait.nominal_gait import nominal_gait

REFERENCE_MODES = ("robust", "eq21", "exact", "fixed")


class GaitMode(Enum):
    TRACKING = "tracking"
    REJECTING = "rejecting_disturbance"
    TRANSITION = "gait_transition"


@dataclass(frozen=True)
class SupervisorParams:
    reference_mode: str = declared(
        "robust",
        "robust: eq. 21 with the regime held near the flat threshold (the default walker); "
        "eq21: fit of eq. 21; exact: passive fixed point of the estimated slope; fixed",
        choices=REFERENCE_MODES,
    )
    theta_dot_ref_fixed: float = math.nan  # used by "fixed"; nan: the passive gait of the start
    slope_change_threshold_rad: float = declared(
        0.002, "estimate change that is a transition", unit="rad", range=(1e-6, 0.3)
    )
    disturbance_threshold: float = declared(
        0.005, "|theta' - ref| that is a disturbance", unit="sqrt(g/l)", range=(1e-6, 1.0)
    )
    flat_slope_threshold_rad: float = declared_as(DclfParams, "flat_slope_threshold_rad")
    regime_hysteresis_rad: float = declared(
        0.0004,
        "robust: keep the current regime while the estimate is this close to the flat threshold "
        "(below flat_slope_threshold_rad, so that level ground is outside the band)",
        unit="rad",
        range=(0.0, 0.3),
    )

    def __post_init__(self) -> None:
        check_fields(self)
        if self.reference_mode == "robust" and not (
            self.regime_hysteresis_rad < self.flat_slope_threshold_rad
        ):
            # A band reaching slope 0 puts level ground on its edge, where the regime follows
            # the sign of the estimate's rounding (1e-17): downhill -> flat then kept the
            # step-length law, whose passive reference on level ground is a standstill.
            raise ValueError(
                f"regime_hysteresis_rad: {self.regime_hysteresis_rad} must be below "
                f"flat_slope_threshold_rad ({self.flat_slope_threshold_rad}), so that level "
                "ground (slope 0) lies outside the hysteresis band; lower it or raise the "
                "threshold"
            )


@dataclass(frozen=True)
class GaitReference:
    step: int
    mode: GaitMode
    theta_dot_ref: float
    phi_ref: float  # the reference gait's step angle (branch choice / push-off step angle)
    slope_ref_rad: float  # slope the reference was made for
    regime: str  # "step_length" (downhill, passive-like) or "push_off" (flat/uphill, nominal)
    reason: str


def eq21_reference(phi_strike: float) -> float:
    """theta'_ideal = -(0.144 |phi_k-| + 0.0017) (eq. 21)."""
    return -(0.144 * abs(phi_strike) + 0.0017)


class GaitSupervisor:
    def __init__(self, params: SupervisorParams) -> None:
        self.params = params
        self.current: GaitReference | None = None

    def _downhill_reference(self, slope: float, last_phi: float | None) -> tuple[float, float, str]:
        mode = self.params.reference_mode
        gait = None
        if mode in ("exact", "fixed") or last_phi is None:  # eq. 21 needs no fixed point
            # (imported here: the compiled continuation is not needed by the processes that
            # only read a scenario, the recorder and the launcher; the supervisor node loads it
            # at its start, ``prepare``)
            from walker_ros.core.gait.poincare import NoGait, passive_gait

            try:
                gait = passive_gait(round(slope, 12))
            except NoGait:
                gait = None
        if mode in ("exact", "fixed") and gait is not None:
            if gait.stable:
                return gait.theta_dot_mid, gait.phi_strike, "passive fixed point"
            return gait.theta_dot_mid, gait.phi_strike, "passive fixed point (unstable; DCLF-held)"
        if last_phi is not None:
            phi = last_phi
        else:
            phi = gait.phi_strike if gait is not None else -0.4
        if mode == "exact":
            return eq21_reference(phi), phi, "eq. 21 (no passive gait at this slope)"
        return eq21_reference(phi), phi, "eq. 21"

    def _fresh(
        self, step: int, slope: float, last_phi: float | None, mode: GaitMode, why: str
    ) -> GaitReference:
        p = self.params
        if self._flat(slope):
            nom = nominal_gait(round(slope, 12))
            return GaitReference(
                step,
                mode,
                nom.theta_dot_ideal,
                nom.phi_ideal,
                slope,
                "push_off",
                f"{why}; nominal gait with push-off",
            )
        if p.reference_mode == "fixed" and self.current is not None:
            ref = self.current
            return GaitReference(
                step, mode, ref.theta_dot_ref, ref.phi_ref, slope, "step_length", f"{why}; fixed"
            )
        td, phi, src = self._downhill_reference(slope, last_phi)
        if p.reference_mode == "fixed" and not math.isnan(p.theta_dot_ref_fixed):
            td, src = p.theta_dot_ref_fixed, "fixed theta_dot_ref"
        return GaitReference(step, mode, td, phi, slope, "step_length", f"{why}; {src}")

    def _flat(self, slope: float) -> bool:
        """The push-off regime (nominal gait) on this slope estimate. The robust walker keeps its
        current regime while the estimate is within ``regime_hysteresis_rad`` of the threshold,
        so that sensor noise at the threshold cannot flip the gait every step."""
        p = self.params
        if p.reference_mode != "robust" or self.current is None:
            return slope <= p.flat_slope_threshold_rad
        if abs(slope - p.flat_slope_threshold_rad) <= p.regime_hysteresis_rad:
            return self.current.regime == "push_off"
        return slope <= p.flat_slope_threshold_rad

    def _regime_changed(self, slope: float) -> bool:
        cur = self.current
        if self.params.reference_mode != "robust" or cur is None:
            return False
        return self._flat(slope) != (cur.regime == "push_off")

    def update(
        self, step: int, theta_dot_mid: float, slope_est_rad: float, last_phi_strike: float | None
    ) -> GaitReference:
        """Reference for step ``step``. Modes persist: a transition or a disturbance lasts until the
        velocity error is back under ``disturbance_threshold``."""
        p = self.params
        cur = self.current
        if cur is None:
            ref = self._fresh(step, slope_est_rad, last_phi_strike, GaitMode.TRACKING, "start")
            if abs(theta_dot_mid - ref.theta_dot_ref) > p.disturbance_threshold:
                ref = _with(ref, GaitMode.REJECTING, "start: initial velocity error")
        elif abs(
            slope_est_rad - cur.slope_ref_rad
        ) > p.slope_change_threshold_rad or self._regime_changed(slope_est_rad):
            why = f"slope change {cur.slope_ref_rad:.4f} -> {slope_est_rad:.4f} rad"
            ref = self._fresh(step, slope_est_rad, last_phi_strike, GaitMode.TRANSITION, why)
        else:
            error = theta_dot_mid - cur.theta_dot_ref
            settled = abs(error) <= p.disturbance_threshold
            if settled:
                mode, why = GaitMode.TRACKING, "tracking"
            elif cur.mode is GaitMode.TRACKING:
                mode, why = GaitMode.REJECTING, f"disturbance: velocity error {error:+.4f}"
            else:
                mode, why = cur.mode, f"{cur.mode.value}: velocity error {error:+.4f}"
            td, phi = cur.theta_dot_ref, cur.phi_ref
            follow = p.reference_mode in ("eq21", "robust") and cur.regime == "step_length"
            if follow and mode is not GaitMode.REJECTING and last_phi_strike is not None:
                # Keep following eq. 21 as the step angle settles (no disturbance, same slope).
                td, phi, why = eq21_reference(last_phi_strike), last_phi_strike, why + "; eq. 21"
            else:
                why += "; reference held"
            ref = GaitReference(step, mode, td, phi, cur.slope_ref_rad, cur.regime, why)
        self.current = ref
        return ref


def _with(ref: GaitReference, mode: GaitMode, reason: str) -> GaitReference:
    return GaitReference(
        ref.step, mode, ref.theta_dot_ref, ref.phi_ref, ref.slope_ref_rad, ref.regime, reason
    )
