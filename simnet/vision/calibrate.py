"""Calibrate the synthetic appearance to a real re-ID network, and validate it (issue 9).

``python -m simnet.vision.calibrate [--work DIR] [--steps N] [--seeds K] [--orientation s2t]``

1. **Real features.** The ground-truth crops of PETS09-S2L1 are embedded by the project's CNN
   trained on TUD-Campus and TUD-Stadtmitte only (the weights of ``python -m
   simnet.vision.study``: reused from ``--work`` if there, else trained, as that study does);
   orientation from the S2T ratio of BlazePose keypoints (cached in ``--work``), or from the
   motion-derived viewing angle of the ground truth (``--orientation motion``; no pose
   model needed).
2. **Fit.** :func:`analysis.appearance_fit.fit_appearance` decomposes the features into the
   model's identity, orientation, drift and white-noise strengths, the drift's correlation
   time and the effective dimensions, by moment matching. These numbers are the
   calibration; nothing is tuned towards a rank-1.
3. **Validation.** The re-ID rank-1 study (80/20 split, full / mean / random-2 /
   orientation-L galleries) runs on the real features and on synthetic features with the
   fitted parameters on the same real trajectories (:func:`simnet.study.reid_sequence`,
   the path of ``simnet study paper``), over ``--seeds`` seeds each; both are printed side
   by side and written with the fit to ``DIR/calibration.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.appearance_fit import (
    AppearanceFit,
    fit_appearance,
    orientation_from_angle,
    orientation_from_s2t,
)
from simnet.datasets.derive import annotate
from simnet.datasets.mot import load_mot_sequence
from simnet.datasets.root import default_data_root
from simnet.vision.embedders.base import Embedder
from simnet.vision.training.bank import CropBank, collect_crops

SEQUENCE = "PETS09-S2L1"
TRAIN_SEQUENCES = ("TUD-Campus", "TUD-Stadtmitte")
ASSUMED_HFOV = 60.0  # deg, as the replay's default heading estimate


@dataclass(frozen=True)
class RealFeatures:
    """Embedded ground-truth crops of one sequence.

    Attributes
    ----------
    features : ndarray, shape (n, D)
    ids : ndarray, shape (n,), int64
        Ground-truth identities.
    times : ndarray, shape (n,)
        Frame times ``(frame - 1) / fps``, s.
    s2t : ndarray, shape (n,)
        S2T ratios (NaN where undefined, or all NaN without keypoints).
    view_angle : ndarray, shape (n,)
        Motion-derived relative viewing angle of the ground truth, rad (NaN if unknown).
    folder : Path
        The sequence folder.
    """

    features: np.ndarray
    ids: np.ndarray
    times: np.ndarray
    s2t: np.ndarray
    view_angle: np.ndarray
    folder: Path

    def orientation(self, source: str) -> np.ndarray:
        """Orientation coordinate in [0, 1] from ``s2t`` or ``motion``."""
        if source == "s2t":
            return orientation_from_s2t(self.s2t)
        if source == "motion":
            return orientation_from_angle(self.view_angle)
        raise ValueError(f"orientation source must be 's2t' or 'motion', got {source!r}")


def bank_features(
    folder: Path, bank: CropBank, embedder: Embedder, keypoints: np.ndarray | None
) -> RealFeatures:
    """:class:`RealFeatures` of a crop bank of ``folder`` (one sequence)."""
    from trackers.orientation import s2t_ratio

    seq = annotate(load_mot_sequence(folder), float(np.radians(ASSUMED_HFOV)))
    gt = seq.gt
    heading = np.full(int(gt.source_row.max()) + 1, np.nan)
    if gt.rel_heading is not None:
        heading[gt.source_row] = gt.rel_heading
    s2t = s2t_ratio(keypoints) if keypoints is not None else np.full(len(bank), np.nan)
    return RealFeatures(
        features=embedder.embed(bank.crops),
        ids=bank.person.copy(),
        times=(bank.frame - 1) / float(seq.fps),
        s2t=s2t,
        view_angle=heading[bank.row],
        folder=Path(folder),
    )


def embedder_weights(work: Path, steps: int, seed: int, mot: Path) -> Path:
    """The TUD-trained CNN's weights in ``work`` (trained there first if absent)."""
    from simnet.vision.embedders.cnn import CnnConfig
    from simnet.vision.embedders.weights import save_checkpoint
    from simnet.vision.training.loop import TrainConfig, train_embedder

    weights = work / f"tud-reid-s{seed}-{steps}.pt"
    if weights.is_file():
        return weights
    net = CnnConfig()
    train_bank = collect_crops([mot / s for s in TRAIN_SEQUENCES], net.input_size, min_height=30)

    def log(step: int, losses: np.ndarray) -> None:
        if step % 100 == 0 or step == steps - 1:
            print(f"step {step:5d}  loss {losses[0]:.3f}", file=sys.stderr, flush=True)

    rng = np.random.default_rng(seed)
    result = train_embedder(train_bank, net, TrainConfig(steps=steps), rng, log)
    meta = {"sequences": list(TRAIN_SEQUENCES), "seconds": result.seconds}
    work.mkdir(parents=True, exist_ok=True)
    save_checkpoint(weights, result.module, result.config, meta)
    return weights


def rank1_validation(
    real: RealFeatures,
    params: dict[str, Any],
    seeds: Sequence[int],
    max_frames: int | None = None,
) -> pd.DataFrame:
    """Rank-1 (%) of every representation: real features beside the synthetic model.

    Real: :func:`simnet.vision.study.reid_table` with split seeds ``seeds``. Synthetic:
    :func:`simnet.study.reid_sequence` (identity looks, keypoints and split seeded by each
    of ``seeds``) with the fitted ``params`` on the sequence's trajectories.

    Returns
    -------
    pandas.DataFrame
        ``representation``, ``real_mean``, ``real_std``, ``synthetic_mean``,
        ``synthetic_std`` (population std over seeds), ``real_gallery``,
        ``synthetic_gallery`` (stored features).
    """
    from simnet.study import reid_sequence
    from simnet.vision.study import reid_table

    real_runs, synth_runs = [], []
    for seed in seeds:
        real_runs.append(reid_table(real.features, real.s2t, real.ids, seed))
        synth_runs.append(reid_sequence(real.folder, seed, max_frames, appearance=params))
    return _summary(real_runs, synth_runs)


def _summary(real_runs: list[pd.DataFrame], synth_runs: list[pd.DataFrame]) -> pd.DataFrame:
    def stack(runs: list[pd.DataFrame], column: str) -> pd.DataFrame:
        return pd.concat([r.set_index("representation")[column] for r in runs], axis=1)

    real, synth = stack(real_runs, "rank1") * 100, stack(synth_runs, "rank1") * 100
    names = [n for n in synth_runs[0]["representation"] if n in real.index]
    return pd.DataFrame(
        {
            "representation": names,
            "real_mean": real.loc[names].mean(axis=1).to_numpy(),
            "real_std": real.loc[names].std(axis=1, ddof=0).to_numpy(),
            "synthetic_mean": synth.loc[names].mean(axis=1).to_numpy(),
            "synthetic_std": synth.loc[names].std(axis=1, ddof=0).to_numpy(),
            "real_gallery": stack(real_runs, "gallery_size").loc[names].iloc[:, 0].to_numpy(),
            "synthetic_gallery": stack(synth_runs, "gallery_size").loc[names].iloc[:, 0].to_numpy(),
        }
    )


def model_parameters(fit: AppearanceFit, dim: int) -> dict[str, Any]:
    """``AppearanceModel`` parameters of a fit, rounded to 3 significant digits."""
    out: dict[str, Any] = {"dim": int(dim)}
    for key, value in fit.model_params().items():
        out[key] = float(f"{value:.3g}") if isinstance(value, float) else value
    return out


def report(fit: AppearanceFit, params: dict[str, Any], table: pd.DataFrame) -> str:
    """The printed summary: parameters, lag profile, validation table."""
    lines = ["fitted appearance parameters (norms relative to the population mean):"]
    lines += [f"  {k:22s} {v}" for k, v in params.items()]
    lines.append(
        f"  unit-norm dims (look, variation) {fit.unit_dims[0]:.2f}, {fit.unit_dims[1]:.2f}"
    )
    lines.append(f"  observations {fit.n_observations}, identities {fit.n_identities}")
    lines.append("same-identity mean product / |mu|^2 by time lag (observed, fitted):")
    lp = fit.lag_profile
    for lag, obs, fitted in zip(lp["lag"], lp["observed"], lp["fitted"], strict=True):
        lines.append(f"  {lag:8.2f} s  {obs:7.3f}  {fitted:7.3f}")
    lines.append("re-ID rank-1 (%), real CNN features vs synthetic with the fitted parameters:")
    lines.append(table.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=Path("runs/calibrate"), help="cache folder")
    ap.add_argument("--steps", type=int, default=1500, help="CNN training steps (if trained)")
    ap.add_argument("--seed", type=int, default=0, help="CNN training seed")
    ap.add_argument("--seeds", type=int, default=5, help="validation seeds")
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--orientation", choices=("s2t", "motion"), default="s2t")
    return ap


def _main(argv: Sequence[str] | None = None) -> int:  # pragma: no cover - a study, not a test
    from simnet.vision import deps
    from simnet.vision.embedders.cnn import CnnConfig
    from simnet.vision.embedders.torch_embedder import TorchEmbedder

    args = _parser().parse_args(argv)
    deps.torch().set_num_threads(args.threads)
    start = time.perf_counter()
    mot = default_data_root() / "mot15"
    folder = mot / SEQUENCE
    bank = collect_crops([folder], CnnConfig().input_size)
    kps = None
    if args.orientation == "s2t":
        from simnet.vision.pose import PoseEstimator
        from simnet.vision.study import cached_keypoints

        kps = cached_keypoints(bank, [folder], PoseEstimator(), args.work)
    weights = embedder_weights(args.work, args.steps, args.seed, mot)
    embedder = TorchEmbedder.from_file(weights)
    real = bank_features(folder, bank, embedder, kps)
    fit = fit_appearance(real.features, real.ids, real.times, real.orientation(args.orientation))
    params = model_parameters(fit, real.features.shape[1])
    table = rank1_validation(real, params, list(range(args.seeds)))
    print(report(fit, params, table))
    summary = {
        "sequence": SEQUENCE,
        "orientation": args.orientation,
        "embedder": embedder.config(),
        "n_crops": len(bank),
        "parameters": params,
        "unit_dims": list(fit.unit_dims),
        "mean_norm": fit.mean_norm,
        "variances": fit.variances.tolist(),
        "lag_profile": fit.lag_profile,
        "validation": table.to_dict(orient="records"),
        "seconds": time.perf_counter() - start,
    }
    args.work.mkdir(parents=True, exist_ok=True)
    out = args.work / "calibration.json"
    out.write_text(json.dumps(summary, indent=2), encoding="utf-8")
    print(f"written {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
