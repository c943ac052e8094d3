"""Batched Kalman filtering against closed-form constant-velocity solutions."""

from __future__ import annotations

import numpy as np

from trackers.kalman import (
    CV_H,
    cv_initiate,
    cv_measurement_noise,
    cv_predict,
    cv_predict_inplace,
    cv_process_noise,
    cv_transition,
    cv_update,
    kf_predict,
    kf_project,
    kf_update,
    mahalanobis_sq,
)


def test_noise_free_prediction_is_straight_line() -> None:
    x0 = np.array([10.0, 2.0, -5.0, 0.5, 40.0, 90.0])  # x, vx, y, vy, w, h
    x, P = x0.copy(), np.eye(6)
    for _ in range(7):
        x, P = kf_predict(x, P, cv_transition(0.25), np.zeros((6, 6)))
    t = 7 * 0.25
    np.testing.assert_allclose(x, [10 + 2 * t, 2, -5 + 0.5 * t, 0.5, 40, 90])


def test_transition_is_identity_plus_dt_couplings() -> None:
    F = cv_transition(0.1)
    expected = np.eye(6)
    expected[0, 1] = expected[2, 3] = 0.1
    np.testing.assert_array_equal(F, expected)
    np.testing.assert_array_equal(CV_H @ np.arange(6.0), [0, 2, 4, 5])


def test_filter_without_process_noise_equals_least_squares_line() -> None:
    # With Q = 0 and a diffuse prior, the filtered state at the last time is the weighted
    # least-squares fit of x(t) = x_T + v (t - T) to the measurements (closed form).
    rng = np.random.default_rng(3)
    dt, n = 0.2, 12
    times = dt * np.arange(n)
    truth_x = 3.0 + 1.5 * times
    z = np.stack(
        [truth_x, -2.0 - 0.7 * times, np.full(n, 30.0), np.full(n, 60.0)], axis=1
    ) + rng.normal(0, 0.3, (n, 4))
    R = np.diag([0.09, 0.09, 0.09, 0.09])
    x, P = np.zeros(6), np.eye(6) * 1e10
    x, P = kf_update(x, P, z[0], CV_H, R)
    for k in range(1, n):
        x, P = kf_predict(x, P, cv_transition(dt), np.zeros((6, 6)))
        x, P = kf_update(x, P, z[k], CV_H, R)
    A = np.stack([np.ones(n), times - times[-1]], axis=1)
    fit_x = np.linalg.lstsq(A, z[:, 0], rcond=None)[0]
    fit_y = np.linalg.lstsq(A, z[:, 1], rcond=None)[0]
    np.testing.assert_allclose(x[[0, 1]], fit_x, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(x[[2, 3]], fit_y, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(x[4], z[:, 2].mean(), atol=1e-6)
    # Posterior covariance of (x_T, v) = σ² (AᵀA)⁻¹.
    np.testing.assert_allclose(P[:2, :2], 0.09 * np.linalg.inv(A.T @ A), rtol=1e-5)


def test_batched_equals_one_by_one() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(3, 5, 6))
    L = rng.normal(size=(3, 5, 6, 6))
    P = L @ np.swapaxes(L, -1, -2) + np.eye(6)
    z = rng.normal(size=(3, 5, 4))
    Q = cv_process_noise(0.1, rng.uniform(1, 2, (3, 5)), rng.uniform(0.1, 0.2, (3, 5)))
    R = cv_measurement_noise(rng.uniform(1, 2, (3, 5)), rng.uniform(1, 2, (3, 5)))
    xb, Pb = kf_update(*kf_predict(x, P, cv_transition(0.1), Q), z, CV_H, R)
    for i in range(3):
        for j in range(5):
            xi, Pi = kf_predict(x[i, j], P[i, j], cv_transition(0.1), Q[i, j])
            xi, Pi = kf_update(xi, Pi, z[i, j], CV_H, R[i, j])
            np.testing.assert_allclose(xb[i, j], xi, rtol=1e-10)
            np.testing.assert_allclose(Pb[i, j], Pi, rtol=1e-9)


def test_update_matches_textbook_gain() -> None:
    rng = np.random.default_rng(1)
    L = rng.normal(size=(6, 6))
    P = L @ L.T + np.eye(6)
    x, z, R = rng.normal(size=6), rng.normal(size=4), np.diag([1.0, 2.0, 3.0, 4.0])
    S = CV_H @ P @ CV_H.T + R
    K = P @ CV_H.T @ np.linalg.inv(S)
    xu, Pu = kf_update(x, P, z, CV_H, R)
    np.testing.assert_allclose(xu, x + K @ (z - CV_H @ x))
    np.testing.assert_allclose(Pu, (np.eye(6) - K @ CV_H) @ P, atol=1e-10)


def test_mahalanobis_matches_direct_formula() -> None:
    rng = np.random.default_rng(2)
    zp = rng.normal(size=(2, 3, 4))
    L = rng.normal(size=(2, 3, 4, 4))
    S = L @ np.swapaxes(L, -1, -2) + np.eye(4)
    z = rng.normal(size=(5, 4))
    d2 = mahalanobis_sq(z, zp, S)
    assert d2.shape == (2, 3, 5)
    for a in range(2):
        for t in range(3):
            for j in range(5):
                diff = z[j] - zp[a, t]
                assert np.isclose(d2[a, t, j], diff @ np.linalg.solve(S[a, t], diff))


def test_process_noise_and_initiation_shapes() -> None:
    Q = cv_process_noise(0.5, np.array([2.0]), np.array([3.0]))
    np.testing.assert_allclose(
        Q[0, :2, :2], 4.0 * np.array([[0.5**4 / 4, 0.5**3 / 2], [0.5**3 / 2, 0.25]])
    )
    assert Q[0, 4, 4] == 9.0 * 0.5 and Q[0, 0, 2] == 0.0
    x, P = cv_initiate(
        np.array([[1.0, 2.0, 3.0, 4.0]]), np.array([1.0]), np.array([2.0]), np.array([3.0])
    )
    np.testing.assert_array_equal(x, [[1, 0, 2, 0, 3, 4]])
    np.testing.assert_array_equal(np.diag(P[0]), [1, 4, 1, 4, 9, 9])
    z_pred, S = kf_project(x, P, CV_H, cv_measurement_noise(np.ones(1), np.ones(1)))
    np.testing.assert_array_equal(z_pred, [[1, 2, 3, 4]])
    np.testing.assert_array_equal(np.diag(S[0]), [2, 2, 10, 10])


def _block_diagonal_covariances(rng: np.random.Generator, k: int) -> np.ndarray:
    """Random SPD covariances with the CV block structure ``(x, ẋ)``, ``(y, ẏ)``, w, h."""
    P = np.zeros((k, 6, 6))
    for lo in (0, 2):
        L = rng.normal(size=(k, 2, 2))
        P[:, lo : lo + 2, lo : lo + 2] = L @ np.swapaxes(L, 1, 2) * 50.0 + np.eye(2)
    P[:, 4, 4], P[:, 5, 5] = rng.uniform(1, 9, k), rng.uniform(1, 9, k)
    return P


def test_cv_predict_is_kf_predict_with_cv_matrices() -> None:
    rng = np.random.default_rng(5)
    x = rng.normal(size=(7, 6)) * 50
    P = _block_diagonal_covariances(rng, 7)
    sigma = rng.uniform(0.5, 5.0, (7, 2))
    dt = 0.04
    Q = cv_process_noise(dt, sigma[:, 0], sigma[:, 1])
    x_ref, P_ref = kf_predict(x, P, cv_transition(dt), Q)
    x_new, P_new = cv_predict(x, P, dt, sigma)
    # Same operations on the same numbers (Q's two templates never overlap): exact.
    np.testing.assert_array_equal(x_new, x_ref)
    np.testing.assert_array_equal(P_new, P_ref)
    cv_predict_inplace(x, P, dt, sigma)
    np.testing.assert_array_equal(x, x_ref)
    np.testing.assert_array_equal(P, P_ref)


def test_cv_update_is_kf_update_and_keeps_the_block_structure() -> None:
    rng = np.random.default_rng(6)
    x = rng.normal(size=(9, 6)) * 50
    P = _block_diagonal_covariances(rng, 9)
    z = x[:, [0, 2, 4, 5]] + rng.normal(size=(9, 4))
    r = rng.uniform(1, 4, (9, 4))
    R = cv_measurement_noise(np.sqrt(r[:, 0]), np.sqrt(r[:, 2]))
    r[:, 1], r[:, 3] = r[:, 0], r[:, 2]  # cv_measurement_noise's layout: (σp, σp, σs, σs)
    x_ref, P_ref = kf_update(x, P, z, CV_H, R)
    x_new, P_new = cv_update(x, P, z, r)
    np.testing.assert_allclose(x_new, x_ref, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(P_new, P_ref, rtol=1e-12, atol=1e-12)
    block = np.zeros((6, 6), bool)
    block[:2, :2] = block[2:4, 2:4] = True
    block[4, 4] = block[5, 5] = True
    assert (P_new[:, ~block] == 0.0).all()
    _, P2 = cv_predict(x_new, P_new, 0.1, np.ones((9, 2)))
    assert (P2[:, ~block] == 0.0).all()
