"""Batched linear Kalman filtering as pure functions (filterpy style, numpy broadcast).

Every function accepts stacked states: ``x`` of shape ``(..., n)`` and covariances ``P`` of
shape ``(..., n, n)``, so all tracks of all particles predict and update in one call. Model
matrices may be shared ``(n, n)`` or batched ``(..., n, n)``.

The constant-velocity (CV) pedestrian model of the paper lives here too: state
``[x, ẋ, y, ẏ, w, h]`` (box centre in pixels, its velocity in px/s, box width and height in
pixels), transition ``x_t = x_{t-1} + δt·ẋ`` with sizes carried over, and measurement matrix
``C`` picking ``(x, y, w, h)``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: Measurement matrix ``C`` of the CV model: picks ``(x, y, w, h)`` from ``[x, ẋ, y, ẏ, w, h]``.
CV_H: np.ndarray = np.array(
    [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ]
)
CV_H.setflags(write=False)

#: Indices of the measured components ``(x, y, w, h)`` in the CV state (``C`` as a selection).
CV_MEASURED: np.ndarray = np.array([0, 2, 4, 5])
CV_MEASURED.setflags(write=False)


def kf_predict(
    x: np.ndarray, P: np.ndarray, F: np.ndarray, Q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Time update ``x' = F x``, ``P' = F P Fᵀ + Q``.

    Parameters
    ----------
    x : ndarray, shape (..., n)
    P : ndarray, shape (..., n, n)
    F : ndarray, shape (n, n) or (..., n, n)
    Q : ndarray, shape (n, n) or (..., n, n)

    Returns
    -------
    x_pred : ndarray, shape (..., n)
    P_pred : ndarray, shape (..., n, n)
    """
    x_pred = np.einsum("...ij,...j->...i", F, x)
    P_pred = F @ P @ np.swapaxes(F, -1, -2) + Q
    return x_pred, P_pred


def kf_project(
    x: np.ndarray, P: np.ndarray, H: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Predicted measurement mean ``H x`` and innovation covariance ``S = H P Hᵀ + R``.

    Parameters
    ----------
    x : ndarray, shape (..., n)
    P : ndarray, shape (..., n, n)
    H : ndarray, shape (m, n) or (..., m, n)
    R : ndarray, shape (m, m) or (..., m, m)

    Returns
    -------
    z_pred : ndarray, shape (..., m)
    S : ndarray, shape (..., m, m)
    """
    z_pred = np.einsum("...ij,...j->...i", H, x)
    S = H @ P @ np.swapaxes(H, -1, -2) + R
    return z_pred, S


def kf_update(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, H: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Measurement update with the Joseph-form covariance (numerically symmetric, PSD).

    Parameters
    ----------
    x : ndarray, shape (..., n)
    P : ndarray, shape (..., n, n)
    z : ndarray, shape (..., m)
        Measurements, one per stacked state.
    H : ndarray, shape (m, n) or (..., m, n)
    R : ndarray, shape (m, m) or (..., m, m)

    Returns
    -------
    x_post : ndarray, shape (..., n)
    P_post : ndarray, shape (..., n, n)
    """
    z_pred, S = kf_project(x, P, H, R)
    PHt = P @ np.swapaxes(H, -1, -2)  # (..., n, m)
    # K = P Hᵀ S⁻¹, solved as Sᵀ Kᵀ = (P Hᵀ)ᵀ (S is symmetric).
    K = np.swapaxes(np.linalg.solve(S, np.swapaxes(PHt, -1, -2)), -1, -2)
    x_post = x + np.einsum("...ij,...j->...i", K, z - z_pred)
    n = x.shape[-1]
    I_KH = np.eye(n) - K @ H
    P_post = I_KH @ P @ np.swapaxes(I_KH, -1, -2) + K @ R @ np.swapaxes(K, -1, -2)
    return x_post, P_post


def mahalanobis_sq(z: np.ndarray, z_pred: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Pairwise squared Mahalanobis distances between measurements and predicted tracks.

    Parameters
    ----------
    z : ndarray, shape (N, m)
        Measurements (e.g. detection ``(x, y, w, h)``).
    z_pred : ndarray, shape (..., T, m)
        Predicted measurement means of T tracks.
    S : ndarray, shape (..., T, m, m)
        Their innovation covariances.

    Returns
    -------
    ndarray, shape (..., T, N)
        ``d²[..., t, j] = (z_j - ẑ_t)ᵀ S_t⁻¹ (z_j - ẑ_t)``; compare against a chi-square
        quantile with ``m`` degrees of freedom to gate.
    """
    diff = z[..., None, :, :] - z_pred[..., :, None, :]  # (..., T, N, m)
    L = np.linalg.cholesky(S)  # (..., T, m, m)
    # Solve L y = diffᵀ for every track; ‖y‖² is the squared distance.
    y = np.linalg.solve(L, np.swapaxes(diff, -1, -2))  # (..., T, m, N)
    return np.einsum("...mn,...mn->...n", y, y)


def cv_transition(dt: float) -> np.ndarray:
    """Transition matrix ``A`` of the CV model for a step of ``dt`` seconds.

    Returns
    -------
    ndarray, shape (6, 6)
        The identity plus ``dt`` in the ``x ← ẋ`` and ``y ← ẏ`` couplings.
    """
    F = np.eye(6)
    F[0, 1] = dt
    F[2, 3] = dt
    return F


def cv_process_noise(dt: float, sigma_acc: np.ndarray, sigma_size: np.ndarray) -> np.ndarray:
    """Process noise of the CV model, batched over tracks.

    Position/velocity pairs follow the piecewise-constant white-acceleration model
    (``σ_a² [[dt⁴/4, dt³/2], [dt³/2, dt²]]``); width and height are random walks with
    variance ``σ_s² dt`` per step.

    Parameters
    ----------
    dt : float
        Step in seconds.
    sigma_acc : ndarray, shape (...,)
        Acceleration standard deviation in px/s² (e.g. proportional to box height).
    sigma_size : ndarray, shape (...,)
        Size random-walk standard deviation in px/√s.

    Returns
    -------
    ndarray, shape (..., 6, 6)
    """
    sa2 = np.asarray(sigma_acc, dtype=np.float64) ** 2
    ss2 = np.asarray(sigma_size, dtype=np.float64) ** 2
    shape = np.broadcast_shapes(sa2.shape, ss2.shape)
    Q = np.zeros((*shape, 6, 6))
    block = np.array([[dt**4 / 4.0, dt**3 / 2.0], [dt**3 / 2.0, dt**2]])
    for i in (0, 2):
        Q[..., i : i + 2, i : i + 2] = sa2[..., None, None] * block
    Q[..., 4, 4] = ss2 * dt
    Q[..., 5, 5] = ss2 * dt
    return Q


def cv_initiate(
    z: np.ndarray, sigma_pos: np.ndarray, sigma_vel: np.ndarray, sigma_size: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Initial CV states from first measurements, with zero velocity.

    Parameters
    ----------
    z : ndarray, shape (..., 4)
        ``(x, y, w, h)`` measurements in pixels (box centre and size).
    sigma_pos, sigma_vel, sigma_size : ndarray, shape (...,)
        Initial standard deviations of centre (px), velocity (px/s) and size (px).

    Returns
    -------
    x : ndarray, shape (..., 6)
    P : ndarray, shape (..., 6, 6)
    """
    z = np.asarray(z, dtype=np.float64)
    x = np.zeros((*z.shape[:-1], 6))
    x[..., 0] = z[..., 0]
    x[..., 2] = z[..., 1]
    x[..., 4] = z[..., 2]
    x[..., 5] = z[..., 3]
    var = np.stack(
        np.broadcast_arrays(
            sigma_pos**2, sigma_vel**2, sigma_pos**2, sigma_vel**2, sigma_size**2, sigma_size**2
        ),
        axis=-1,
    )
    P = np.zeros((*z.shape[:-1], 6, 6))
    idx = np.arange(6)
    P[..., idx, idx] = var
    return x, P


def cv_measurement_noise(sigma_pos: np.ndarray, sigma_size: np.ndarray) -> np.ndarray:
    """Measurement noise ``R`` of ``(x, y, w, h)``, batched.

    Parameters
    ----------
    sigma_pos, sigma_size : ndarray, shape (...,)
        Standard deviations in pixels of the box centre and of its size.

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    sp2, ss2 = np.broadcast_arrays(
        np.asarray(sigma_pos, dtype=np.float64) ** 2, np.asarray(sigma_size, dtype=np.float64) ** 2
    )
    R = np.zeros((*sp2.shape, 4, 4))
    R[..., 0, 0] = sp2
    R[..., 1, 1] = sp2
    R[..., 2, 2] = ss2
    R[..., 3, 3] = ss2
    return R


@lru_cache(maxsize=32)
def _cv_matrices(dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A``, ``Aᵀ`` and the unit process-noise templates ``(2, 36)`` of a ``dt``-second CV
    step (row 0: white acceleration, row 1: size random walk; flattened 6×6)."""
    F = cv_transition(dt)
    block = np.array([[dt**4 / 4.0, dt**3 / 2.0], [dt**3 / 2.0, dt**2]])
    q = np.zeros((2, 6, 6))
    q[0, 0:2, 0:2] = block
    q[0, 2:4, 2:4] = block
    q[1, 4, 4] = q[1, 5, 5] = dt
    out = (F, np.swapaxes(F, -1, -2), q.reshape(2, 36))
    for a in out:
        a.setflags(write=False)
    return out


def cv_predict(
    x: np.ndarray, P: np.ndarray, dt: float, sigma: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """CV time update; the same numbers as :func:`kf_predict` with :func:`cv_transition` and
    :func:`cv_process_noise`, in fewer operations (matrices cached per ``dt``).

    Parameters
    ----------
    x : ndarray, shape (..., 6)
    P : ndarray, shape (..., 6, 6)
    dt : float
        Step in seconds.
    sigma : ndarray, shape (..., 2)
        Per track, ``σ_a`` (px/s²) and ``σ_s`` (px/√s) of :func:`cv_process_noise`.

    Returns
    -------
    x_pred : ndarray, shape (..., 6)
    P_pred : ndarray, shape (..., 6, 6)
    """
    x_pred, P_pred = x.copy(), P.copy()
    cv_predict_inplace(x_pred, P_pred, dt, sigma)
    return x_pred, P_pred


def cv_predict_inplace(x: np.ndarray, P: np.ndarray, dt: float, sigma: np.ndarray) -> None:
    """:func:`cv_predict` overwriting ``x`` and ``P`` (C-contiguous) with the prediction."""
    F, FT, q = _cv_matrices(float(dt))
    x[..., 0:4:2] += dt * x[..., 1:4:2]
    np.matmul(F @ P, FT, out=P)
    # Q = σ_a² q_acc + σ_s² q_size: the templates do not overlap, so every entry is a
    # single product and the matrix product is exact.
    P += (sigma**2 @ q).reshape(P.shape)


def cv_update(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """CV measurement update (Joseph form) for covariances that keep the CV block structure.

    The CV model with a diagonal ``R`` keeps ``P`` block-diagonal over ``(x, ẋ)``,
    ``(y, ẏ)``, ``w`` and ``h`` (:func:`cv_initiate` starts it diagonal, the transition
    and process noise couple only position with velocity), so ``S = C P Cᵀ + R`` is
    diagonal and the gain is ``K = P Cᵀ S⁻¹`` column by column. Results equal
    :func:`kf_update` with ``H = CV_H`` and ``R = diag(r)`` for such ``P``.

    Parameters
    ----------
    x : ndarray, shape (k, 6)
    P : ndarray, shape (k, 6, 6)
        Block-diagonal as above (not checked).
    z : ndarray, shape (k, 4)
        Measurements ``(x, y, w, h)`` in pixels.
    r : ndarray, shape (k, 4)
        Diagonal of the measurement noise ``R`` (px²).

    Returns
    -------
    x_post : ndarray, shape (k, 6)
    P_post : ndarray, shape (k, 6, 6)
    """
    sel = CV_MEASURED
    PCt = P[:, :, sel]  # (k, 6, 4)
    s = PCt.reshape(-1, 24)[:, _PCT_DIAG] + r  # diag(S), (k, 4)
    Kt = np.multiply(PCt.swapaxes(1, 2), (1.0 / s)[:, :, None], order="C")  # (k, 4, 6)
    K = Kt.swapaxes(1, 2)  # (k, 6, 4)
    # Each state component is corrected by its own measured component only (K is
    # block-structured), so K (z - C x) is one product per component, exactly.
    gain = Kt.reshape(-1, 24)[:, _GAIN]  # K[i, m(i)], the only non-zero entry of row i
    x_post = x + gain * (z - x[:, sel])[:, _MEASURED_BY]
    I_KC = np.empty(P.shape)
    I_KC[...] = _EYE6
    I_KC.reshape(-1, 36)[:, _KC] = _EYE6.reshape(36)[_KC] - gain  # I - K C: K C is non-zero
    # only at (i, C column of m(i))
    KR = np.multiply(K, r[:, None, :], order="C")
    P_post = I_KC @ P @ I_KC.swapaxes(1, 2) + KR @ Kt
    return x_post, P_post


_EYE6 = np.eye(6)
_EYE6.setflags(write=False)
_PCT_DIAG = np.array([0, 9, 18, 23])  # (C P Cᵀ)_ii inside a flat (6, 4) P Cᵀ
_MEASURED_BY = np.array([0, 0, 1, 1, 2, 3])  # measured component correcting each state one
_GAIN = _MEASURED_BY * 6 + np.arange(6)  # K[i, m(i)] inside a flat (4, 6) Kᵀ
_KC = np.arange(6) * 6 + CV_MEASURED[_MEASURED_BY]  # (i, C column of m(i)) in a flat 6×6


# --- ground-plane constant velocity: state [x, y, ẋ, ẏ] in metres and m/s ------------------

#: Measurement matrix of the ground CV model: picks ``(x, y)`` from ``[x, y, ẋ, ẏ]``.
GROUND_H: np.ndarray = np.eye(2, 4)
GROUND_H.setflags(write=False)


@lru_cache(maxsize=32)
def ground_cv_matrices(dt: float, sigma_acc: float) -> tuple[np.ndarray, np.ndarray]:
    """Transition ``F (4, 4)`` and white-acceleration process noise ``Q (4, 4)`` of the ground
    CV model ``[x, y, ẋ, ẏ]`` over ``dt`` s with acceleration std ``sigma_acc`` m/s²."""
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    q = sigma_acc**2
    Q = np.zeros((4, 4))
    Q[0, 0] = Q[1, 1] = q * dt**4 / 4.0
    Q[2, 2] = Q[3, 3] = q * dt**2
    Q[0, 2] = Q[2, 0] = Q[1, 3] = Q[3, 1] = q * dt**3 / 2.0
    for a in (F, Q):
        a.setflags(write=False)
    return F, Q


def ground_predict(
    x: np.ndarray, P: np.ndarray, F: np.ndarray, Q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`kf_predict` of ``k`` ground CV states ``x (k, 4)``, ``P (k, 4, 4)``, the same
    values: with many tracks ``F P Fᵀ`` is computed as two single matrix products over all
    tracks side by side (one BLAS call each instead of one per track; the products per
    element are the same, and so are the results, bit for bit)."""
    k = len(P)
    if k < _ONE_PRODUCT_FROM:
        return kf_predict(x, P, F, Q)
    x_pred = np.einsum("...ij,...j->...i", F, x)
    FP = (F @ P.transpose(1, 0, 2).reshape(4, 4 * k)).reshape(4, k, 4).transpose(1, 0, 2)
    P_pred = (FP.reshape(4 * k, 4) @ np.swapaxes(F, -1, -2)).reshape(k, 4, 4) + Q
    return x_pred, P_pred


_ONE_PRODUCT_FROM = 32  # tracks; below, the per-track products are as fast


def inv2(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses and determinants of stacked 2×2 matrices ``S (..., 2, 2)`` in closed form."""
    a, b, c, d = S[..., 0, 0], S[..., 0, 1], S[..., 1, 0], S[..., 1, 1]
    det = a * d - b * c
    # [[d, -b], [-c, a]] / det in two array operations (negation is exact, so each
    # element is the same division as written out); C order for the products after.
    inv = np.multiply(np.swapaxes(S[..., ::-1, ::-1], -1, -2), _ADJ_SIGN, order="C")
    inv /= det[..., None, None]
    return inv, det


_ADJ_SIGN = np.array([[1.0, -1.0], [-1.0, 1.0]])
_ADJ_SIGN.setflags(write=False)


def ground_update(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Measurement update of ground CV states by positions, in closed form.

    Parameters
    ----------
    x : ndarray, shape (k, 4)
    P : ndarray, shape (k, 4, 4)
    z : ndarray, shape (k, 2)
        Measured positions, m.
    R : ndarray, shape (k, 2, 2)
        Their covariances, m².

    Returns
    -------
    x_post, P_post
        The :func:`kf_update` result with ``H = GROUND_H`` (``P - K S Kᵀ`` symmetrized,
        the 2×2 innovation covariance inverted in closed form).
    """
    Sinv, _ = inv2(P[:, :2, :2] + R)
    PHt = P[:, :, :2]  # (k, 4, 2)
    K = PHt @ Sinv
    x_post = x + np.einsum("kij,kj->ki", K, z - x[:, :2])
    P_post = P - K @ np.swapaxes(PHt, 1, 2)
    P_post = 0.5 * (P_post + np.swapaxes(P_post, 1, 2))
    return x_post, P_post
