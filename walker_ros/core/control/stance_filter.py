"""A Kalman filter of the whole walker state over every control tick (for noisy sensors).

The model is the one the simulator integrates (eq. 4, swing-leg mass -> 0), with the hip torque the
controller itself held over each tick, so the only unknowns are the sensor noise, the slope and
pushes. The state is

    x = (alpha, theta', phi, phi', gamma),   alpha = theta - gamma (the stance leg's angle to
                                             gravity), gamma the slope under the stance foot,

with the dynamics (eq. 4 written in alpha; gamma is constant over a stance)

    alpha'' = sin(alpha),
    phi''   = sin(phi) (theta'^2 - cos(alpha)) + sin(alpha) - tau,     gamma' = 0,

and the measurement model of ``core/sim/sensors.py``: z = (theta, theta', phi, phi') + noise with
standard deviations (sigma, 10 sigma, sigma, 10 sigma), theta = alpha + gamma. This is the extended
Kalman filter (Jazwinski 1970, ch. 8; Simon, "Optimal State Estimation" 2006, sec. 13.2): the
prediction integrates the model over the tick (RK4 with the held torque), the covariance goes
through the model's Jacobian F = I + A dt + (A dt)^2 / 2 (A = df/dx at the tick start), and each
tick's measurement is the linear update with H = [[1,0,0,0,1], I4 rows of theta', phi, phi'].

The slope is observable within a stance from the curvature of theta(t) (theta'' = sin(theta -
gamma)); the filter estimates it with its variance, as ``stance_speed``'s least-squares fit of a
half stance does, but recursively and across the whole step.

Events the filter is told about:

- **heel strike** (eq. 6-8, with the push-off P the controller commanded; the rest of its tick
  runs without hip torque, as the simulator's step torque program ends at the strike):
  alpha+ = alpha- - phi- (the angle to gravity is continuous across a slope change),
  theta'+ = theta'- cos(phi-) + P sin(phi-), phi+ = -phi-, phi'+ = (1 - cos(phi-)) theta'+;
  the covariance through the map's
  Jacobian, and the new slope from the slope estimator (its estimate, its variance plus that of a
  possible slope change, ``slope_change_std``: the new slope is then learnt from the motion);
- **mid-stance**: a hip impulse may have been applied there (a push: theta' -= I cos(alpha),
  phi' -= I cos(alpha) (1 - cos(phi)), ``impact.hip_impulse``), which changes the rates only. The
  rate sample right after it is the only measurement of the push (std 10 sigma), so the mid-stance
  speed the controller takes is the filter's prediction updated with that sample, unless the sample
  is more than ``gate_sigma`` standard deviations off it (then a push is taken: the sample counts
  with the push variance added to the prior of theta' and phi'). Otherwise a second filter, the
  push hypothesis (the same prior with the push variance), runs beside the no-push one until the
  strike, and the log Bayes factor of the two (the sum of their innovations' log-likelihoods,
  Kass & Raftery 1995) decides: above ``push_log_bayes`` (3: strong evidence) the push hypothesis
  replaces the estimate. A push too small for one rate sample is so seen by the angle samples of
  the following ticks, while without a push the estimate keeps the precision of the whole stance
  (adding the push variance to the one filter would make the next rate samples count as if the
  speed were unknown: errors of 6e-3 right after mid-stance, as much as one sample's noise, in
  the swing's leg pass). Known jump time, two hypotheses: a special case of the multiple-model
  filter (Magill 1965; Bar-Shalom, Li and Kirubarajan 2001, ch. 11).

Without noise the filter is not used (the loop reads the sensors directly): noise-free runs are
unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker_ros.core.dynamics.jit import njit
from walker_ros.core.dynamics.state import WalkerState

RATE_NOISE_FACTOR = 10.0  # rate noise std per angle noise std (sensors.VELOCITY_NOISE_FACTOR)
PUSH_STD = 0.03  # prior std of an unseen hip impulse at mid-stance (M sqrt(g l) units)
GATE_SIGMA = 3.0  # a mid-stance rate sample this far from the prediction: a push
PUSH_LOG_BAYES = 3.0  # log Bayes factor above which the push hypothesis is taken (FilterParams)
SLOPE_CHANGE_STD = 0.02  # rad: prior std of the slope change at a strike (FilterParams)


@njit(cache=True, nogil=True)
def _f(a: float, ad: float, p: float, pd: float, tau: float) -> tuple[float, float, float, float]:
    """(alpha', alpha'', phi', phi'') of eq. 4 in alpha = theta - gamma."""
    sa = math.sin(a)
    return ad, sa, pd, math.sin(p) * (ad * ad - math.cos(a)) + sa - tau


@njit(cache=True, nogil=True)
def propagate(
    a: float, ad: float, p: float, pd: float, tau: float, h: float, substeps: int = 2
) -> tuple[float, float, float, float]:
    """RK4 of the model over ``h`` with ``tau`` held."""
    dt = h / substeps
    for _ in range(substeps):
        k1 = _f(a, ad, p, pd, tau)
        k2 = _f(a + 0.5 * dt * k1[0], ad + 0.5 * dt * k1[1], p + 0.5 * dt * k1[2],
                pd + 0.5 * dt * k1[3], tau)  # fmt: skip
        k3 = _f(a + 0.5 * dt * k2[0], ad + 0.5 * dt * k2[1], p + 0.5 * dt * k2[2],
                pd + 0.5 * dt * k2[3], tau)  # fmt: skip
        k4 = _f(a + dt * k3[0], ad + dt * k3[1], p + dt * k3[2], pd + dt * k3[3], tau)
        a += dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        ad += dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        p += dt / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        pd += dt / 6.0 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
    return a, ad, p, pd


@njit(cache=True, nogil=True)
def _jacobian(a: float, ad: float, p: float) -> np.ndarray:
    """A = df/dx of the model at (alpha, theta', phi) (gamma does not enter: alpha does)."""
    sa, ca, sp = math.sin(a), math.cos(a), math.sin(p)
    j = np.zeros((5, 5))
    j[0, 1] = 1.0
    j[1, 0] = ca
    j[2, 3] = 1.0
    j[3, 0] = sp * sa + ca
    j[3, 1] = 2.0 * sp * ad
    j[3, 2] = math.cos(p) * (ad * ad - ca)
    return j


@njit(cache=True, nogil=True)
def _sandwich(f: np.ndarray, c: np.ndarray) -> np.ndarray:
    """f c f^T for small square matrices (loops: no BLAS call for a 5 x 5)."""
    n = c.shape[0]
    fc = np.zeros((n, n))
    for i in range(n):
        for k in range(n):
            fik = f[i, k]
            if fik != 0.0:
                for j in range(n):
                    fc[i, j] += fik * c[k, j]
    out = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += fc[i, k] * f[j, k]
            out[i, j] = acc
    return out


@njit(cache=True, nogil=True)
def predict_kernel(
    x: np.ndarray, cov: np.ndarray, tau: float, h: float, rate_q_per_time: float
) -> tuple[np.ndarray, np.ndarray]:
    """The EKF prediction over ``h`` with ``tau`` held: the state by RK4 of the model (in
    steps of at most 0.008), the covariance through F = I + A h + (A h)^2 / 2 (A the model's
    Jacobian at the start) plus the rate random walk (``rate_q_per_time`` h on theta', phi')."""
    a, ad, p, pd, g = x[0], x[1], x[2], x[3], x[4]
    big_a = _jacobian(a, ad, p) * h
    f = np.eye(5) + big_a + 0.5 * (big_a @ big_a)
    n = max(1, math.ceil(h / 0.008))
    a, ad, p, pd = propagate(a, ad, p, pd, tau, h, n)
    x_new = np.array([a, ad, p, pd, g])
    cov_new = _sandwich(f, cov)
    q = rate_q_per_time * h
    cov_new[1, 1] += q
    cov_new[3, 3] += q
    return x_new, cov_new


@njit(cache=True, nogil=True)
def update_kernel(
    x: np.ndarray, cov: np.ndarray, z: np.ndarray, r_diag: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float]:
    """The EKF measurement update with z = (theta, theta', phi, phi') = H x + noise, H the
    module docstring's H (theta = alpha + gamma) and the noise variances ``r_diag``: the gain
    K = P H^T S^-1 (S = H P H^T + R, solved by Cholesky), the covariance in Joseph form
    (I - K H) P (I - K H)^T + K R K^T; returns (x, P, the log-likelihood of z under the
    prediction without its constant, -(y^T S^-1 y + ln det S) / 2)."""
    y = np.empty(4)
    y[0] = z[0] - (x[0] + x[4])
    for i in range(1, 4):
        y[i] = z[i] - x[i]
    ph = np.empty((5, 4))  # P H^T
    for i in range(5):
        ph[i, 0] = cov[i, 0] + cov[i, 4]
        for j in range(1, 4):
            ph[i, j] = cov[i, j]
    s = np.empty((4, 4))  # H P H^T + R
    for j in range(4):
        s[0, j] = ph[0, j] + ph[4, j]
        for i in range(1, 4):
            s[i, j] = ph[i, j]
    for i in range(4):
        s[i, i] += r_diag[i]
    low = np.zeros((4, 4))  # Cholesky factor of s (s is symmetric positive definite)
    for i in range(4):
        for j in range(i + 1):
            acc = 0.5 * (s[i, j] + s[j, i])
            for m in range(j):
                acc -= low[i, m] * low[j, m]
            if i == j:
                low[i, i] = math.sqrt(acc)
            else:
                low[i, j] = acc / low[j, j]
    # gain: K^T = S^-1 (P H^T)^T, by the two triangular solves per column of P H^T
    gain = np.empty((5, 4))
    for r in range(5):
        w = np.empty(4)
        for i in range(4):
            acc = ph[r, i]
            for m in range(i):
                acc -= low[i, m] * w[m]
            w[i] = acc / low[i, i]
        for i in range(3, -1, -1):
            acc = w[i]
            for m in range(i + 1, 4):
                acc -= low[m, i] * gain[r, m]
            gain[r, i] = acc / low[i, i]
    # log-likelihood: y^T S^-1 y = |L^-1 y|^2, ln det S = 2 sum ln L_ii
    w = np.empty(4)
    quad, logdet = 0.0, 0.0
    for i in range(4):
        acc = y[i]
        for m in range(i):
            acc -= low[i, m] * w[m]
        w[i] = acc / low[i, i]
        quad += w[i] * w[i]
        logdet += 2.0 * math.log(low[i, i])
    x_new = x.copy()
    for r in range(5):
        acc = 0.0
        for i in range(4):
            acc += gain[r, i] * y[i]
        x_new[r] += acc
    ikh = np.eye(5)  # I - K H; the columns of K H: K's four, and K's first again for gamma
    for r in range(5):
        for c in range(4):
            ikh[r, c] -= gain[r, c]
        ikh[r, 4] -= gain[r, 0]
    cov_new = _sandwich(ikh, cov)
    for i in range(5):
        for j in range(5):
            acc = 0.0
            for m in range(4):
                acc += gain[i, m] * r_diag[m] * gain[j, m]
            cov_new[i, j] += acc
    return x_new, cov_new, -0.5 * (quad + logdet)


@dataclass(frozen=True)
class FilterParams:
    angle_noise_std: float  # sigma of one angle sample (rad); rates 10 sigma
    push_std: float = PUSH_STD
    gate_sigma: float = GATE_SIGMA
    push_log_bayes: float = PUSH_LOG_BAYES
    # model error per unit time (torque timing, the integrator): a small random walk on the rates
    rate_process_std: float = 1e-5
    # prior std of a slope change at a strike: the strike's geometric slope (slope_estimator.py)
    # measures the chord between the feet, which misses a change of slope under the new stance
    # foot, so the new stance's slope is learnt from its own motion
    slope_change_std: float = SLOPE_CHANGE_STD


class StanceSwingFilter:
    """The extended Kalman filter of the module docstring. Time runs with the simulator's; call
    ``tick`` at each control tick with the measured state (before choosing its torque), then
    ``hold`` with the torque chosen; ``mid_stance``, ``contact`` and ``strike`` at those reports."""

    def __init__(self, params: FilterParams) -> None:
        if not params.angle_noise_std > 0.0:
            raise ValueError("the filter needs a sensor noise > 0")
        self.params = params
        s = params.angle_noise_std
        r = RATE_NOISE_FACTOR * s
        self._r_diag = np.array([s * s, r * r, s * s, r * r])  # R, the measurement noise
        self.x: np.ndarray | None = None  # (alpha, theta', phi, phi', gamma)
        self.cov = np.zeros((5, 5))
        self.time = 0.0
        self.tau = 0.0  # the torque held from ``time`` on
        self._slope_prior = (0.0, math.inf)  # the slope prior the stance started with
        self._pushed: StanceSwingFilter | None = None  # the push hypothesis since mid-stance
        self._log_bayes = 0.0  # its log Bayes factor against no push
        # the change of theta' the push hypothesis has, at the tick that took it (else None)
        self.push_seen: float | None = None
        self.last_slope_rad = math.nan  # the last stance's slope, at the last strike

    # -- helpers -------------------------------------------------------------------------------
    @property
    def ready(self) -> bool:
        return self.x is not None

    def state(self) -> WalkerState:
        """The estimate as a measured joint state (theta relative to the estimated slope)."""
        assert self.x is not None
        a, ad, p, pd, g = (float(v) for v in self.x)
        return WalkerState(a + g, ad, p, pd)

    @property
    def slope_rad(self) -> float:
        assert self.x is not None
        return float(self.x[4])

    @property
    def slope_variance(self) -> float:
        return float(self.cov[4, 4])

    def corner(self) -> tuple[float, float]:
        """(vertex, slope) at the stance foot: this stance's slope minus the last one's, both
        the filter's (nan vertex before a strike)."""
        return self.slope_rad - self.last_slope_rad, self.slope_rad

    @property
    def theta_dot_variance(self) -> float:
        return float(self.cov[1, 1])

    def start(self, time: float, z: WalkerState, slope_rad: float, slope_variance: float) -> None:
        """Initialise from one measurement (its noise as the covariance) and a slope prior."""
        self.x = np.array([z.theta - slope_rad, z.theta_dot, z.phi, z.phi_dot, slope_rad])
        cov = np.zeros((5, 5))
        cov[:4, :4] = np.diag(self._r_diag)
        cov[0, 0] += slope_variance  # alpha = theta - gamma
        cov[0, 4] = cov[4, 0] = -slope_variance
        cov[4, 4] = slope_variance
        self.cov = cov
        self.time = time
        self._slope_prior = (slope_rad, slope_variance)

    def slope_measurement(self) -> tuple[float, float] | None:
        """What this stance's motion alone says of its slope, (mean, variance): the filter's
        slope with the prior it started the stance with divided out (Gaussian: the information
        1 / variance adds), so that the slope estimator can fuse it as an independent
        measurement; None while the motion has added (almost) nothing."""
        m0, v0 = self._slope_prior
        v = self.slope_variance
        info = 1.0 / v - (1.0 / v0 if math.isfinite(v0) and v0 > 0.0 else 0.0)
        if not info > 1e-6 / v:
            return None
        var = 1.0 / info
        prior_info = 1.0 / v0 if math.isfinite(v0) and v0 > 0.0 else 0.0
        return var * (self.slope_rad / v - m0 * prior_info), var

    def predict(self, time: float) -> None:
        """Propagate to ``time`` with the held torque."""
        assert self.x is not None
        h = time - self.time
        if h <= 0.0:
            return
        self.x, self.cov = predict_kernel(
            self.x, self.cov, self.tau, h, self.params.rate_process_std**2
        )
        self.time = time

    def _update(self, z: WalkerState) -> float:
        """The measurement update; returns the log-likelihood of ``z`` under the prediction
        (Gaussian innovation, without the constant)."""
        assert self.x is not None
        zv = np.array([z.theta, z.theta_dot, z.phi, z.phi_dot])
        self.x, self.cov, ll = update_kernel(self.x, self.cov, zv, self._r_diag)
        return ll

    def _copy(self) -> StanceSwingFilter:
        other = StanceSwingFilter(self.params)
        other.x = None if self.x is None else self.x.copy()
        other.cov = self.cov.copy()
        other.time, other.tau, other._slope_prior = self.time, self.tau, self._slope_prior
        return other

    # -- the loop's calls ----------------------------------------------------------------------
    def tick(self, time: float, z: WalkerState) -> WalkerState:
        """The estimate at a control tick from its measurement."""
        self.predict(time)
        ll = self._update(z)
        self.push_seen = None
        alt = self._pushed
        if alt is not None:
            alt.predict(time)
            self._log_bayes += alt._update(z) - ll
            if self._log_bayes > self.params.push_log_bayes:  # the push is seen: take it
                assert self.x is not None and alt.x is not None
                self.push_seen = float(alt.x[1] - self.x[1])
                self.x, self.cov = alt.x, alt.cov
                self._pushed = None
        return self.state()

    def hold(self, tau: float) -> None:
        """The torque held from now to the next tick."""
        self.tau = tau
        if self._pushed is not None:
            self._pushed.tau = tau

    def mid_stance(self, time: float, z: WalkerState) -> float:
        """The mid-stance speed (module docstring: prediction and the sample, gated for a
        push); afterwards theta' and phi' carry the push variance."""
        assert self.x is not None
        self.predict(time)
        push_var = self.params.push_std**2
        innovation = z.theta_dot - float(self.x[1])
        gate = self.params.gate_sigma
        c = math.cos(float(self.x[0]))
        w = 1.0 - math.cos(float(self.x[2]))  # phi' changes by (1 - cos(phi)) of theta'
        inflate = np.zeros((5, 5))
        inflate[1, 1] = push_var * c * c
        inflate[1, 3] = inflate[3, 1] = push_var * c * c * w
        inflate[3, 3] = push_var * c * c * w * w
        self._pushed = None
        if innovation * innovation > gate * gate * (self.cov[1, 1] + self._r_diag[1]):
            self.cov = self.cov + inflate
            self._update(z)
            return float(self.x[1])
        pushed = self._copy()
        pushed.cov = pushed.cov + inflate
        self._log_bayes = pushed._update(z) - self._update(z)
        self._pushed = pushed
        return float(self.x[1])

    def at(self, time: float) -> WalkerState:
        """The prediction at ``time`` (a contact, between ticks), without a measurement."""
        self.predict(time)
        return self.state()

    def strike(
        self, time: float, push_off: float, new_slope_rad: float, new_slope_variance: float
    ) -> None:
        """Through the heel strike (eq. 6-8 in alpha) onto the new stance's slope."""
        assert self.x is not None
        self._pushed = None  # no push seen by the strike: none (or too small to matter)
        self.predict(time)
        a, ad, p, _, _ = (float(v) for v in self.x)
        self.last_slope_rad = float(self.x[4])
        cp, sp = math.cos(p), math.sin(p)
        ad_p = ad * cp + push_off * sp
        dad_dp = -ad * sp + push_off * cp
        # Jacobian of (alpha+, theta'+, phi+, phi'+) in (alpha-, theta'-, phi-, phi'-)
        j = np.array(
            [
                [1.0, 0.0, -1.0, 0.0],
                [0.0, cp, dad_dp, 0.0],
                [0.0, 0.0, -1.0, 0.0],
                [0.0, (1.0 - cp) * cp, sp * ad_p + (1.0 - cp) * dad_dp, 0.0],
            ]
        )
        cov = np.zeros((5, 5))
        cov[:4, :4] = j @ self.cov[:4, :4] @ j.T
        slope_var = new_slope_variance + self.params.slope_change_std**2
        cov[4, 4] = slope_var
        self.cov = cov
        self.x = np.array([a - p, ad_p, -p, (1.0 - cp) * ad_p, new_slope_rad])
        self._slope_prior = (new_slope_rad, slope_var)
        self.tau = 0.0  # the simulator holds no torque for the rest of the strike's tick


def prepare() -> None:
    """Load the compiled prediction and update now (from the cache, compiling if there is
    none), so that the first noisy tick does not pay for it."""
    f = StanceSwingFilter(FilterParams(1e-3))
    f.start(0.0, WalkerState(0.1, -0.3, 0.2, -0.1), 0.0, 1e-4)
    f.tick(0.01, WalkerState(0.1, -0.3, 0.2, -0.1))


if __name__ == "__main__":  # python -m walker_ros.core.control.stance_filter: warm the cache
    prepare()
