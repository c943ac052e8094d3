"""Estimated platform poses: the true pose plus a navigation-error model (GNSS + IMU).

A real drone or robot knows its pose only through its navigation filter. The model here is
the usual one for a consumer GNSS receiver fused with an IMU/AHRS:

- **position**: white noise of std ``gnss_sigma`` per horizontal axis and ``gnss_sigma_z``
  vertically, plus a slowly varying bias per axis (multipath, atmosphere, ephemeris), a
  first-order Gauss–Markov process of stationary std ``bias_sigma`` (horizontal),
  ``bias_sigma_z`` (vertical) and time constant ``bias_tau`` s;
- **attitude**: yaw, pitch and roll errors of std ``yaw_sigma``, ``pitch_sigma``,
  ``roll_sigma`` (degrees), white when ``attitude_tau`` is 0, else Gauss–Markov with that
  time constant (AHRS errors drift slowly rather than jitter);
- **time offset**: the pose given for camera time ``t`` is the (noisy) pose of time
  ``t - time_offset`` (a pose clock lagging the camera clock by ``time_offset`` s).

Errors are drawn on a fixed grid of ``rate`` Hz from the platform's own generator, index by
index, and held between grid points (a navigation solution published at ``rate``), so the
estimate at a time does not depend on who asks for it or in which order.

Defaults (:func:`default_pose_error`): masts are surveyed (zero error). Drones: a
consumer multi-constellation receiver gives about 1-3 m CEP horizontally (u-blox M8/M9
class data sheets give 1.5-2.5 m CEP; most of it is the slowly varying part), about twice
that vertically before barometric fusion, and a consumer AHRS holds pitch and roll to
about 0.5° and heading to 1-2° (magnetometer-aided). Ground robots: the same receiver
fused with wheel odometry (smaller white noise, the same bias) and a heading of about 1°.
RTK receivers reach about 1-2 cm (set ``gnss_sigma``/``bias_sigma`` to 0.01-0.02).
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from simnet.configbase import Section


class PoseErrorConfig(Section):
    """Section ``sensors[i].platform.pose_error``: navigation error of the estimated pose."""

    gnss_sigma: float = Field(0.0, ge=0, description="white position noise per horizontal axis, m")
    gnss_sigma_z: float = Field(0.0, ge=0, description="white vertical position noise, m")
    bias_sigma: float = Field(
        0.0, ge=0, description="stationary std of the Gauss-Markov bias per horizontal axis, m"
    )
    bias_sigma_z: float = Field(0.0, ge=0, description="stationary std of the vertical bias, m")
    bias_tau: float = Field(60.0, gt=0, description="time constant of the position bias, s")
    yaw_sigma: float = Field(0.0, ge=0, description="heading error std, degrees")
    pitch_sigma: float = Field(0.0, ge=0, description="pitch error std, degrees")
    roll_sigma: float = Field(0.0, ge=0, description="roll error std, degrees")
    attitude_tau: float = Field(
        0.0, ge=0, description="time constant of the attitude errors, s (0: white)"
    )
    time_offset: float = Field(0.0, description="pose clock lag behind the camera clock, s")
    rate: float = Field(10.0, gt=0, description="rate of the navigation solution, Hz")

    def is_zero(self) -> bool:
        """True when the estimate equals the truth."""
        return not self.has_noise() and self.time_offset == 0.0

    def has_noise(self) -> bool:
        """True when some error std is positive (the error needs a random stream)."""
        return (
            max(
                self.gnss_sigma,
                self.gnss_sigma_z,
                self.bias_sigma,
                self.bias_sigma_z,
                self.yaw_sigma,
                self.pitch_sigma,
                self.roll_sigma,
            )
            > 0.0
        )


#: Realistic defaults per platform kind (see the module docstring for their sources).
DEFAULT_POSE_ERROR: dict[str, dict[str, float]] = {
    "mast": {},
    "drone": {
        "gnss_sigma": 0.3,
        "gnss_sigma_z": 0.5,
        "bias_sigma": 1.2,
        "bias_sigma_z": 1.5,
        "bias_tau": 60.0,
        "yaw_sigma": 1.5,
        "pitch_sigma": 0.5,
        "roll_sigma": 0.5,
        "attitude_tau": 5.0,
    },
    "robot": {
        "gnss_sigma": 0.1,
        "gnss_sigma_z": 0.1,
        "bias_sigma": 1.2,
        "bias_sigma_z": 0.5,
        "bias_tau": 60.0,
        "yaw_sigma": 1.0,
        "pitch_sigma": 0.5,
        "roll_sigma": 0.5,
        "attitude_tau": 5.0,
    },
}


def default_pose_error(kind: str) -> PoseErrorConfig:
    """The documented default error of a platform ``kind`` (``mast``, ``drone``, ``robot``)."""
    return PoseErrorConfig(**DEFAULT_POSE_ERROR[kind])


def pose_sigmas(cfg: PoseErrorConfig, dt: float | None = None) -> np.ndarray:
    """Std of each pose component as a filter should assume it.

    Parameters
    ----------
    cfg : PoseErrorConfig
    dt : float, optional
        Without it, the absolute error (white and Gauss-Markov parts combined: what two
        platforms' estimates disagree by). With it, the error *change* over ``dt`` s (white
        part plus the Gauss-Markov increment ``σ √(2 (1 - e^(-dt/τ)))``): what a
        single-camera tracker sees from frame to frame, the slow bias being common to all
        of its measurements.

    Returns
    -------
    ndarray, shape (6,)
        ``x, y, z`` (m) and ``yaw, pitch, roll`` (rad).
    """
    att = np.radians([cfg.yaw_sigma, cfg.pitch_sigma, cfg.roll_sigma])
    if dt is None:
        h = math.hypot(cfg.gnss_sigma, cfg.bias_sigma)
        v = math.hypot(cfg.gnss_sigma_z, cfg.bias_sigma_z)
        return np.array([h, h, v, *att])

    def inc(tau: float) -> float:
        return math.sqrt(2.0 * (1.0 - math.exp(-dt / tau))) if tau > 0 else math.sqrt(2.0)

    h = math.hypot(cfg.gnss_sigma * math.sqrt(2.0), cfg.bias_sigma * inc(cfg.bias_tau))
    v = math.hypot(cfg.gnss_sigma_z * math.sqrt(2.0), cfg.bias_sigma_z * inc(cfg.bias_tau))
    return np.array([h, h, v, *(att * inc(cfg.attitude_tau))])


class PoseErrorProcess:
    """The error of one platform's pose estimate over time.

    Parameters
    ----------
    cfg : PoseErrorConfig
    rng : numpy.random.Generator
        The platform's pose-error stream (used only when the error is not zero).
    """

    def __init__(self, cfg: PoseErrorConfig, rng: np.random.Generator | None) -> None:
        self.cfg = cfg
        self.zero = cfg.is_zero()
        self.rng = rng
        self._dt = 1.0 / cfg.rate
        self._white = np.array(
            [cfg.gnss_sigma, cfg.gnss_sigma, cfg.gnss_sigma_z, 0.0, 0.0, 0.0], np.float64
        )
        att = np.radians([cfg.yaw_sigma, cfg.pitch_sigma, cfg.roll_sigma])
        self._gm_sigma = np.array([cfg.bias_sigma, cfg.bias_sigma, cfg.bias_sigma_z, *att])
        tau = np.array([cfg.bias_tau] * 3 + [cfg.attitude_tau] * 3)
        with np.errstate(divide="ignore"):
            self._phi = np.where(tau > 0, np.exp(-self._dt / np.where(tau > 0, tau, 1.0)), 0.0)
        self._drive = self._gm_sigma * np.sqrt(1.0 - self._phi**2)
        self._gm = np.zeros((0, 6))
        self._total = np.zeros((0, 6))

    def _extend(self, k: int) -> None:
        """Draw grid samples up to index ``k`` inclusive."""
        assert self.rng is not None
        n_old = len(self._total)
        n_new = k + 1 - n_old
        z = self.rng.standard_normal((n_new, 12))
        gm = np.empty((n_new, 6))
        prev = self._gm[-1] if n_old else None
        for i in range(n_new):
            if prev is None:
                cur = self._gm_sigma * z[i, :6]
            else:
                cur = self._phi * prev + self._drive * z[i, :6]
            gm[i] = cur
            prev = cur
        total = gm + self._white * z[:, 6:]
        self._gm = np.concatenate([self._gm, gm])
        self._total = np.concatenate([self._total, total])

    def error(self, t: float) -> np.ndarray:
        """Error ``(6,)`` (x, y, z m; yaw, pitch, roll rad) held at camera time ``t`` s."""
        if not self.cfg.has_noise():
            return np.zeros(6)
        k = max(0, math.floor(t / self._dt + 1e-9))
        if k >= len(self._total):
            self._extend(k)
        return self._total[k]
