"""Estimated platform poses: the true pose plus a navigation-error model (GNSS + IMU).

A real drone or robot knows its pose only through its navigation filter. The model here is
the usual one for a consumer GNSS receiver fused with an IMU/AHRS:

- **position**: white noise of std ``gnss_sigma`` per horizontal axis and ``gnss_sigma_z``
  vertically, plus a slowly varying bias per axis (multipath, atmosphere, ephemeris), a
  first-order Gauss–Markov process of stationary std ``bias_sigma`` (horizontal),
  ``bias_sigma_z`` (vertical) and time constant ``bias_tau`` s, drawn on knots ``τ/10``
  apart and interpolated (:class:`GaussMarkovKnots`);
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
class data sheets give 1.5-2.5 m CEP), almost all of it slowly varying once the navigation
filter has fused it with the IMU (the published solution is smooth: a few cm of
frame-to-frame jitter), more vertically before barometric fusion, and a consumer AHRS
holds pitch and roll to about 0.5° and heading to 1-2° (magnetometer-aided), errors that
wander over tens of seconds (a 20 s time constant). Ground robots:
the same receiver fused with wheel odometry (smaller jitter) and a heading of about 1°; but
a robot's camera is bolted to a chassis that stands on the ground, so its height and tilt
*relative to the ground plane* — what back-projection needs — are those of the mount
calibration (about 1 cm and 0.1°), not the navigation filter's vertical and pitch/roll
errors (at a 1.2 m camera height a 0.5 m height error or a 0.5° pitch error moves a person
20 m away by 8 m or 3 m along the ray).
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
        "gnss_sigma": 0.05,
        "gnss_sigma_z": 0.1,
        "bias_sigma": 1.2,
        "bias_sigma_z": 1.5,
        "bias_tau": 60.0,
        "yaw_sigma": 1.5,
        "pitch_sigma": 0.5,
        "roll_sigma": 0.5,
        "attitude_tau": 20.0,
    },
    "robot": {
        "gnss_sigma": 0.03,
        "gnss_sigma_z": 0.01,
        "bias_sigma": 1.2,
        "bias_sigma_z": 0.0,
        "bias_tau": 60.0,
        "yaw_sigma": 1.0,
        "pitch_sigma": 0.1,
        "roll_sigma": 0.1,
        "attitude_tau": 20.0,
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


class _Growable:
    """Rows appended in amortised O(1) (capacity doubles), read as one ``(n, c)`` view.

    An error history is extended a frame at a time over a run; ``np.concatenate`` per
    extension copied the whole history each time (quadratic in run length).
    """

    def __init__(self, c: int) -> None:
        self._data = np.zeros((16, c))
        self._n = 0

    def __len__(self) -> int:
        return self._n

    def view(self) -> np.ndarray:
        """The rows so far, ``(n, c)`` (a view: valid until the next ``extend``)."""
        return self._data[: self._n]

    def extend(self, rows: np.ndarray) -> None:
        """Append ``rows`` ``(m, c)``."""
        need = self._n + len(rows)
        if need > len(self._data):
            grown = np.zeros((max(need, 2 * len(self._data)), self._data.shape[1]))
            grown[: self._n] = self._data[: self._n]
            self._data = grown
        self._data[self._n : need] = rows
        self._n = need


class GaussMarkovKnots:
    """A first-order Gauss–Markov process on knots, linearly interpolated in between.

    Knots are ``step`` s apart, ``x_{j+1} = φ x_j + σ √(1 - φ²) w_j`` with ``φ = e^(-step/τ)``,
    so the process is stationary with std ``σ`` and correlation time ``τ``; between knots it
    is interpolated, which keeps a navigation error smooth from frame to frame (a real
    filter's output has no white jumps in its slowly varying part).

    Parameters
    ----------
    sigma : ndarray, shape (c,)
        Stationary std of each component.
    tau : float
        Time constant, s (> 0).
    step : float
        Knot spacing, s.
    rng : numpy.random.Generator
        This process's own stream; knots are drawn in index order whatever the queries.
    """

    def __init__(self, sigma: np.ndarray, tau: float, step: float, rng: np.random.Generator):
        self.sigma = np.asarray(sigma, dtype=np.float64)
        self.step = float(step)
        self.phi = math.exp(-self.step / tau)
        self.rng = rng
        self._buf = _Growable(len(self.sigma))

    @property
    def _knots(self) -> np.ndarray:
        return self._buf.view()

    def _extend(self, j: int) -> None:
        n_old = len(self._buf)
        z = self.rng.standard_normal((j + 1 - n_old, len(self.sigma)))
        out = np.empty_like(z)
        prev = self._buf.view()[-1] if n_old else None
        drive = self.sigma * math.sqrt(1.0 - self.phi**2)
        for i in range(len(z)):
            prev = self.sigma * z[i] if prev is None else self.phi * prev + drive * z[i]
            out[i] = prev
        self._buf.extend(out)

    def value(self, t: float) -> np.ndarray:
        """The process at ``t >= 0`` s, ``(c,)``."""
        u = max(t, 0.0) / self.step
        j = math.floor(u)
        if j + 1 >= len(self._buf):
            self._extend(j + 1)
        f = u - j
        knots = self._buf.view()
        return (1.0 - f) * knots[j] + f * knots[j + 1]


class PoseErrorProcess:
    """The error of one platform's pose estimate over time.

    The error held at grid index ``k`` (time ``k / rate``) is the white part drawn for that
    index plus the two Gauss–Markov parts (position bias, attitude; knots ``τ / 10`` apart,
    at most one grid step) evaluated at ``k / rate``. With ``attitude_tau: 0`` the attitude
    error is white. Each part draws from its own generator derived from ``rng``.

    Parameters
    ----------
    cfg : PoseErrorConfig
    rng : numpy.random.Generator
        The platform's pose-error stream (used only when the error is not zero).
    """

    def __init__(self, cfg: PoseErrorConfig, rng: np.random.Generator | None) -> None:
        self.cfg = cfg
        self.zero = cfg.is_zero()
        self._dt = 1.0 / cfg.rate
        att = np.radians([cfg.yaw_sigma, cfg.pitch_sigma, cfg.roll_sigma])
        white_att = att if cfg.attitude_tau == 0 else np.zeros(3)
        self._white = np.array([cfg.gnss_sigma, cfg.gnss_sigma, cfg.gnss_sigma_z, *white_att])
        self._total = _Growable(6)
        self._white_rng: np.random.Generator | None = None
        self._bias: GaussMarkovKnots | None = None
        self._att: GaussMarkovKnots | None = None
        if rng is None or not cfg.has_noise():
            return
        seeds = rng.integers(0, 2**63 - 1, 3)
        gens = [np.random.Generator(np.random.PCG64(int(x))) for x in seeds]
        self._white_rng = gens[0]
        pos = np.array([cfg.bias_sigma, cfg.bias_sigma, cfg.bias_sigma_z])
        if pos.any():
            self._bias = GaussMarkovKnots(pos, cfg.bias_tau, self._knot(cfg.bias_tau), gens[1])
        if cfg.attitude_tau > 0 and att.any():
            self._att = GaussMarkovKnots(
                att, cfg.attitude_tau, self._knot(cfg.attitude_tau), gens[2]
            )

    def _knot(self, tau: float) -> float:
        return max(self._dt, tau / 10.0)

    def _extend(self, k: int) -> None:
        """Error samples up to grid index ``k`` inclusive."""
        assert self._white_rng is not None
        n_old = len(self._total)
        z = self._white_rng.standard_normal((k + 1 - n_old, 6))
        out = self._white * z
        for i in range(len(out)):
            t = (n_old + i) * self._dt
            if self._bias is not None:
                out[i, :3] += self._bias.value(t)
            if self._att is not None:
                out[i, 3:] += self._att.value(t)
        self._total.extend(out)

    def error(self, t: float) -> np.ndarray:
        """Error ``(6,)`` (x, y, z m; yaw, pitch, roll rad) held at camera time ``t`` s."""
        if not self.cfg.has_noise():
            return np.zeros(6)
        k = max(0, math.floor(t / self._dt + 1e-9))
        if k >= len(self._total):
            self._extend(k)
        return self._total.view()[k]
