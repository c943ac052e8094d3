"""The ground trackers' fast paths give the same values as the plain formulas they replace."""

from __future__ import annotations

import numpy as np
import pytest

from trackers.ground_camera import CameraView
from trackers.kalman import ground_cv_matrices, ground_predict, inv2, kf_predict


@pytest.mark.parametrize("k", [0, 1, 31, 32, 33, 257])
def test_ground_predict_equals_kf_predict_bit_for_bit(k: int) -> None:
    rng = np.random.default_rng(k)
    A = rng.normal(size=(k, 4, 4)) * 3.0
    P = A @ np.swapaxes(A, 1, 2)
    x = rng.normal(size=(k, 4)) * 20.0
    F, Q = ground_cv_matrices(0.2, 0.5)
    x1, P1 = ground_predict(x, P, F, Q)
    x2, P2 = kf_predict(x, P, F, Q)
    assert x1.tobytes() == x2.tobytes() and P1.tobytes() == P2.tobytes()
    assert P1.shape == (k, 4, 4) and P1.flags["C_CONTIGUOUS"]


def test_inv2_is_the_adjugate_over_the_determinant() -> None:
    rng = np.random.default_rng(0)
    S = rng.normal(size=(7, 3, 2, 2))
    inv, det = inv2(S)
    a, b, c, d = S[..., 0, 0], S[..., 0, 1], S[..., 1, 0], S[..., 1, 1]
    expected = np.stack([np.stack([d, -b], -1), np.stack([-c, a], -1)], -2) / det[..., None, None]
    assert inv.tobytes() == np.ascontiguousarray(expected).tobytes()
    assert det.tobytes() == (a * d - b * c).tobytes()
    np.testing.assert_allclose(inv @ S, np.broadcast_to(np.eye(2), S.shape), atol=1e-9)


def test_rotation_derivative_matrix_holds_the_three_derivatives_side_by_side() -> None:
    view = CameraView(np.array([1.0, 2.0, 18.0]), 0.7, -0.9, 0.05, 600.0, 480.0, 360.0, 960, 720)
    dRt = view.rotation_derivatives
    M = view.rotation_derivative_matrix
    assert M.shape == (3, 9) and M.flags["F_CONTIGUOUS"]  # the layout of the transposes
    for i in range(3):
        assert M[:, 3 * i : 3 * i + 3].tobytes() == np.ascontiguousarray(dRt[i].T).tobytes()
    dc = np.random.default_rng(1).normal(size=(5, 3))
    separate = np.stack([dc @ dRt[i].T for i in range(3)], axis=2)
    together = (dc @ M).reshape(5, 3, 3).transpose(0, 2, 1)
    np.testing.assert_array_equal(separate, together)
    Rt = view.rotation.T
    np.testing.assert_array_equal(view.pixel_ray_derivatives, Rt[:, :2] / view.focal)


def test_one_contested_detection_takes_its_cheapest_allowed_track() -> None:
    """Detection 1 may take track 0 or 2 (track 1 is cheaper but outside its gate);
    detection 0 is alone on track 3; detection 2 is cheaper as a birth than on track 2."""
    from trackers.ground_sort import gated_assignment

    inf = np.inf
    cost = np.array([[inf, inf, inf, 2.0], [6.0, 1.0, 5.0, inf], [inf, inf, 12.0, inf]])
    gated = np.array([[0, 0, 0, 1], [1, 0, 1, 0], [0, 0, 1, 0]], bool)
    pairs, free_d, free_t = gated_assignment(cost, gated, unmatched_cost=10.0)
    assert pairs.tolist() == [[0, 3], [1, 2]]
    assert free_d.tolist() == [2] and free_t.tolist() == [0, 1]
