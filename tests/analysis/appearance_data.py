"""Features drawn by the simulator's appearance model for the fit-recovery tests (helper)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simnet.sensing.appearance import AppearanceModel

TRUE = {
    "separability": 1.0,
    "orientation_strength": 0.5,
    "drift": 1.2,
    "drift_time": 3.0,
    "noise": 0.7,
    "identity_dim": 6.0,
    "effective_dim": 15.0,
}
"""Known parameters (of the order of the PETS09-S2L1 calibration)."""


@dataclass(frozen=True)
class Observations:
    features: np.ndarray
    ids: np.ndarray
    times: np.ndarray
    view_angle: np.ndarray


def walk_observations(
    seed: int,
    n_people: int = 30,
    duration: float = 25.0,
    fps: float = 7.0,
    dim: int = 128,
    **params: float | None,
) -> Observations:
    """People tracked for ``duration`` s at ``fps``, headings turning as a random walk.

    Each person starts at a random time in [0, 60) s with a random heading that changes by
    N(0, 0.25²) rad per frame (so every view is seen, and views persist for seconds); the
    camera's bearing is fixed, so the relative viewing angle is the heading.
    """
    p: dict[str, float | None] = dict(TRUE)
    p.update(params)
    model = AppearanceModel(
        dim=dim,
        n_facets=8,
        mirror_symmetric=True,
        camera_shift=0.0,
        rng=np.random.default_rng(seed),
        seed=seed,
        **p,  # type: ignore[arg-type]
    )
    g = np.random.default_rng(seed + 1000)
    n = int(duration * fps)
    ids = np.repeat(np.arange(n_people), n)
    start = g.uniform(0.0, 60.0, n_people)
    times = np.repeat(start, n) + np.tile(np.arange(n) / fps, n_people)
    heading = g.uniform(-np.pi, np.pi, (n_people, 1)) + np.cumsum(
        g.normal(0.0, 0.25, (n_people, n)), axis=1
    )
    angle = heading.reshape(-1)
    return Observations(model.features(ids, angle, 0, time=times), ids, times, angle)
