"""Fit the pose-estimator error terms of the keypoint model to a real pose estimator's output.

Given real crops — their boxes, the person's heading relative to the camera (from the
ground truth's motion) and the S2T ratio a real estimator (BlazePose) gives them — the
synthetic keypoints (:func:`simnet.sensing.keypoints.synth_keypoints`, the replay's weak
perspective) are drawn on the *same* boxes and headings, and the error terms of
:class:`~simnet.sensing.keypoints.KeypointParams` chosen so that three statistics match:

- the **undefined rate** (no S2T: no pose found), by ``pose_dropout``;
- the **sign agreement** of S2T with the facing direction, separately on clear front views
  (``cos(rel) < -clear``) and clear back views (``cos(rel) > clear``), by the left/right
  swap probabilities ``flip_front`` / ``flip_back``;
- the **S2T distribution per true heading** (bins of ``cos(rel)``), by ``lateral_noise``
  and ``width_scale``: the sum over bins of the Kolmogorov–Smirnov distance between
  synthetic and real S2T.

For each ``(width_scale, lateral_noise)`` on a grid, the swap and dropout probabilities
follow in closed form from the rates the noise alone gives (a swap turns an agreeing sign
into a disagreeing one and back: ``d = e + p (1 - 2e)``); the grid point with the smallest
KS sum wins. All draws use one seed (common random numbers across the grid), so a fit is
deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from simnet.sensing.keypoints import KeypointParams, synth_keypoints
from trackers.orientation import s2t_ratio

DEFAULT_NOISE_GRID = tuple(float(v) for v in np.round(np.linspace(0.0, 0.2, 11), 4))
DEFAULT_SCALE_GRID = (0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2)


@dataclass(frozen=True)
class PoseStatistics:
    """What is compared between a real and a synthetic pose estimator.

    Attributes
    ----------
    defined : float
        Fraction of crops with a defined S2T ratio.
    agreement : float
        Sign agreement of S2T with the facing direction on clear views (S2T defined).
    agreement_front, agreement_back : float
        The same on clear front / back views.
    n_clear : int
        Clear views with a defined S2T.
    """

    defined: float
    agreement: float
    agreement_front: float
    agreement_back: float
    n_clear: int


def _agreement(s2t: np.ndarray, cos: np.ndarray, pick: np.ndarray) -> float:
    ok = pick & np.isfinite(s2t)
    if not ok.any():
        return float("nan")
    return float((np.sign(s2t[ok]) == np.sign(cos[ok])).mean())


def pose_statistics(s2t: np.ndarray, rel_heading: np.ndarray, clear: float = 0.5) -> PoseStatistics:
    """:class:`PoseStatistics` of S2T ratios ``(n,)`` at relative headings ``(n,)`` rad.

    A back view (``cos(rel) > 0``) agrees when S2T > 0, a front view when S2T < 0.
    """
    r = np.asarray(s2t, dtype=np.float64).reshape(-1)
    cos = np.cos(np.asarray(rel_heading, dtype=np.float64).reshape(-1))
    front, back = cos < -clear, cos > clear
    return PoseStatistics(
        defined=float(np.isfinite(r).mean()) if len(r) else float("nan"),
        agreement=_agreement(r, cos, front | back),
        agreement_front=_agreement(r, cos, front),
        agreement_back=_agreement(r, cos, back),
        n_clear=int(((front | back) & np.isfinite(r)).sum()),
    )


def _ks(a: np.ndarray, b: np.ndarray) -> float:
    """Two-sample Kolmogorov–Smirnov distance (1 when one sample is empty)."""
    if len(a) == 0 or len(b) == 0:
        return 1.0
    a, b = np.sort(a), np.sort(b)
    grid = np.concatenate([a, b])
    fa = np.searchsorted(a, grid, side="right") / len(a)
    fb = np.searchsorted(b, grid, side="right") / len(b)
    return float(np.abs(fa - fb).max())


def heading_ks(
    s2t_a: np.ndarray, s2t_b: np.ndarray, rel_heading: np.ndarray, n_bins: int = 4
) -> np.ndarray:
    """KS distance ``(n_bins,)`` between two S2T samples of the same crops, per ``cos(rel)`` bin."""
    cos = np.cos(np.asarray(rel_heading, dtype=np.float64))
    k = np.minimum(((cos + 1.0) * 0.5 * n_bins).astype(np.int64), n_bins - 1)
    out = np.empty(n_bins)
    for b in range(n_bins):
        pa, pb = s2t_a[(k == b) & np.isfinite(s2t_a)], s2t_b[(k == b) & np.isfinite(s2t_b)]
        out[b] = _ks(pa, pb)
    return out


@dataclass(frozen=True)
class PoseFit:
    """Fitted keypoint parameters and the statistics they reproduce.

    Attributes
    ----------
    params : KeypointParams
        The base parameters with the fitted error terms.
    real, synthetic : PoseStatistics
        Of the real S2T and of a synthetic draw with ``params`` on the same crops.
    ks : ndarray, shape (n_bins,)
        Per-heading-bin KS distance of the fitted draw.
    grid_ks : ndarray, shape (n_scales, n_noise)
        KS sum at each ``(width_scale, lateral_noise)`` of the grid.
    """

    params: KeypointParams
    real: PoseStatistics
    synthetic: PoseStatistics
    ks: np.ndarray
    grid_ks: np.ndarray


def _draw(
    boxes: np.ndarray, rel: np.ndarray, vis: np.ndarray, params: KeypointParams, seed: int
) -> np.ndarray:
    return s2t_ratio(synth_keypoints(boxes, rel, vis, np.random.default_rng(seed), params))


def _swap_rates(
    real: PoseStatistics, base: PoseStatistics, cos: np.ndarray, clear: float
) -> tuple[float, float]:
    """``flip_front, flip_back`` that turn ``base``'s agreement into ``real``'s."""

    def needed(d_real: float, d_base: float) -> float:
        e, d = 1.0 - d_base, 1.0 - d_real
        return float(np.clip((d - e) / max(1.0 - 2.0 * e, 1e-6), 0.0, 1.0))

    p_front = needed(real.agreement_front, base.agreement_front)
    p_back = needed(real.agreement_back, base.agreement_back)
    w_front = float(np.mean(0.5 * (1.0 + cos[cos < -clear])))  # weight of flip_back there
    w_back = float(np.mean(0.5 * (1.0 + cos[cos > clear])))
    # p_front = ff (1 - w_front) + fb w_front ; p_back = ff (1 - w_back) + fb w_back
    a = np.array([[1.0 - w_front, w_front], [1.0 - w_back, w_back]])
    ff, fb = np.linalg.solve(a, np.array([p_front, p_back]))
    return float(np.clip(ff, 0.0, 1.0)), float(np.clip(fb, 0.0, 1.0))


def fit_pose_errors(
    boxes: np.ndarray,
    rel_heading: np.ndarray,
    s2t: np.ndarray,
    visibility: np.ndarray | None = None,
    base: KeypointParams | None = None,
    clear: float = 0.5,
    n_bins: int = 4,
    noise_grid: tuple[float, ...] = DEFAULT_NOISE_GRID,
    scale_grid: tuple[float, ...] = DEFAULT_SCALE_GRID,
    seed: int = 0,
) -> PoseFit:
    """Fit ``flip_front``, ``flip_back``, ``pose_dropout``, ``lateral_noise``, ``width_scale``.

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        Crops' boxes ``left, top, width, height`` px.
    rel_heading : ndarray, shape (n,)
        Heading relative to the camera, rad (0 = back view); rows with NaN are left out.
    s2t : ndarray, shape (n,)
        The real estimator's S2T ratios (NaN where undefined).
    visibility : ndarray, shape (n,), optional
        Visible fraction of each crop (default 1).
    base : KeypointParams, optional
        The geometric and confidence parameters the error terms are added to.
    clear : float
        ``|cos(rel)|`` above which a view counts as a clear front / back view.
    n_bins : int
        ``cos(rel)`` bins of the distribution comparison.
    noise_grid : tuple of float
        ``lateral_noise`` values tried (box heights).
    scale_grid : tuple of float
        ``width_scale`` values tried.
    seed : int
        Seed of the synthetic draws.

    Returns
    -------
    PoseFit
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    rel = np.asarray(rel_heading, dtype=np.float64).reshape(-1)
    r = np.asarray(s2t, dtype=np.float64).reshape(-1)
    vis = np.ones(len(b)) if visibility is None else np.asarray(visibility, np.float64)
    keep = np.isfinite(rel)
    b, rel, r, vis = b[keep], rel[keep], r[keep], vis[keep]
    cos = np.cos(rel)
    real = pose_statistics(r, rel, clear)
    base = KeypointParams() if base is None else base
    off = replace(base, flip_front=0.0, flip_back=0.0, pose_dropout=0.0)
    best: tuple[float, KeypointParams] | None = None
    grid_ks = np.empty((len(scale_grid), len(noise_grid)))
    for i, scale in enumerate(scale_grid):
        for g, sigma in enumerate(noise_grid):
            plain = replace(off, lateral_noise=float(sigma), width_scale=float(scale))
            stats = pose_statistics(_draw(b, rel, vis, plain, seed), rel, clear)
            ff, fb = _swap_rates(real, stats, cos, clear)
            drop = float(np.clip((stats.defined - real.defined) / max(stats.defined, 1e-9), 0, 1))
            trial = replace(plain, flip_front=ff, flip_back=fb, pose_dropout=drop)
            grid_ks[i, g] = heading_ks(_draw(b, rel, vis, trial, seed), r, rel, n_bins).sum()
            if best is None or grid_ks[i, g] < best[0]:
                best = (float(grid_ks[i, g]), trial)
    assert best is not None
    params = best[1]
    synth = _draw(b, rel, vis, params, seed)
    return PoseFit(
        params=params,
        real=real,
        synthetic=pose_statistics(synth, rel, clear),
        ks=heading_ks(synth, r, rel, n_bins),
        grid_ks=grid_ks,
    )
