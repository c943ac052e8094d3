"""The extended appearance calibration: look-alikes, occlusion and pose errors, out of sample.

``python -m simnet.vision.calibrate_extended --cache DIR [--embedder color-hist|torch]
[--weights W] [--fit PETS09-S2L1] [--validate TUD-Campus,TUD-Stadtmitte] [--seeds K]``

On the real ground-truth crops of the ``--fit`` sequences (features of the embedder,
BlazePose keypoints; both cached per sequence in ``--cache``):

1. **Base looks** — :func:`analysis.appearance_fit.fit_appearance` (moment matching:
   identity, orientation, drift, white noise, spectra) on the crops less than
   ``clean_cover`` covered, so that occlusion does not pass for white noise.
2. **Pose errors** — :func:`simnet.sensing.keypoints_fit.fit_pose_errors` on the same
   uncovered crops (undefined rate, sign agreement front / back, S2T per heading); keypoints
   of covered parts are hidden by the camera model on top of that.
3. **Look-alikes** — the share ``λ`` of ``K`` look-alike clusters is chosen so that the
   median nearest-other-identity ratio (:mod:`analysis.appearance_lookalike`) of synthetic
   crops matches the real one, and the sway ``σ`` so that the share of within-identity
   variance along the direction to the nearest other identity
   (:func:`analysis.appearance_lookalike.variation_alignment`, uncovered crops) does: how
   near look-alikes are, and how much a person's own variation points at them.
4. **Occlusion mixing** — ``κ`` is chosen so that the fall of mean-gallery rank-1 from
   uncovered to more than half covered queries (:mod:`analysis.appearance_occlusion`) of
   synthetic crops matches the real fall.

Synthetic crops are always drawn on the real crops' boxes, headings, times, covered
fractions and occluders (:func:`simnet.vision.calibration_crops.synthetic_crops`). Steps 3
and 4 are repeated once (each changes the others' statistics a little). Nothing is tuned to a
rank-1 by gallery representation: that is the **validation**, on the ``--validate``
sequences (out of sample: other people, other cameras), real beside synthetic — once as
fitted, and once with only the population terms (share and sway) refitted to the
validation crops' own nearest-other ratio and alignment (:func:`refit_population`), which
separates what transfers between sequences from what belongs to their people.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.appearance_fit import fit_appearance, orientation_from_s2t
from analysis.appearance_lookalike import (
    fit_increasing,
    lookalike_statistic,
    variation_alignment,
)
from analysis.appearance_occlusion import rank1_by_cover
from simnet.sensing.keypoints import KeypointParams
from simnet.sensing.keypoints_fit import PoseFit, fit_pose_errors
from simnet.vision.calibration_crops import SequenceCrops, synthetic_crops

VALIDATED = ("full", "mean", "random-2", "orientation-4", "orientation-8")
OCCLUDED = 0.5  # queries more than this covered form the "occluded" end of the curve


@dataclass(frozen=True)
class ExtendedFit:
    """The extended calibration of one set of crops.

    Attributes
    ----------
    looks : dict
        ``AppearanceModel`` parameters (with ``dim``, ``noise``, look-alikes, occlusion mix).
    keypoints : KeypointParams
        Keypoint model with the fitted pose-estimator errors and ``hide_covered``.
    pose : PoseFit
        The pose fit's diagnostics.
    targets, fitted : dict
        Real and synthetic look-alike statistic, variation alignment and occlusion fall.
    """

    looks: dict[str, Any]
    keypoints: KeypointParams
    pose: PoseFit
    targets: dict[str, float]
    fitted: dict[str, float]


def occlusion_fall(crops: SequenceCrops, seed: int) -> float:
    """Mean-gallery rank-1 of uncovered queries minus that of > half covered ones."""
    edges = (0.0, 0.1, OCCLUDED, 1.0001)
    r1, _ = rank1_by_cover(
        crops.features, crops.ids, crops.covered, np.random.default_rng(seed), edges
    )
    return float(r1[0] - r1[2])


def alignment(crops: SequenceCrops, clean_cover: float = 0.1) -> float:
    """:func:`variation_alignment` of the crops less than ``clean_cover`` covered."""
    clean = crops.covered < clean_cover
    labels, counts = np.unique(crops.ids[clean], return_counts=True)
    clean &= np.isin(crops.ids, labels[counts >= 2])
    return variation_alignment(crops.features[clean], crops.ids[clean])


STATISTICS = ("lookalike", "alignment", "occlusion_fall")


def _statistic(crops: SequenceCrops, what: str, seed: int) -> float:
    if what == "lookalike":
        return lookalike_statistic(crops.features, crops.ids)
    if what == "alignment":
        return alignment(crops)
    return occlusion_fall(crops, seed)


def _mean_stat(
    crops: SequenceCrops, looks: dict[str, Any], kp: KeypointParams, seeds: Sequence[int], what: str
) -> float:
    vals = [_statistic(synthetic_crops(crops, looks, kp, s), what, s) for s in seeds]
    return float(np.mean(vals))


def _with(looks: dict[str, Any], **changes: Any) -> dict[str, Any]:
    return {**looks, **changes}


def _share(t: float) -> float:
    return float(1.0 - 10.0 ** (-t))


def _sway(s: float, share: float) -> float:
    """σ from the sway ``s`` of the unit-scale own part (``δ_i`` has norm ``sqrt(1 - λ)``)."""
    return float(s / np.sqrt(1.0 - share))


def base_looks(crops: SequenceCrops, clean_cover: float, time_scales: int = 1) -> dict[str, Any]:
    """Moment-matched base parameters on the crops less than ``clean_cover`` covered.

    ``time_scales`` 2 also fits the fast jitter (:func:`fit_appearance`).
    """
    u = orientation_from_s2t(crops.s2t)
    clean = (crops.covered < clean_cover) & np.isfinite(u)
    labels, counts = np.unique(crops.ids[clean], return_counts=True)
    clean &= np.isin(crops.ids, labels[counts >= 2])  # identities the moments can use
    fit = fit_appearance(
        crops.features[clean],
        crops.ids[clean],
        crops.times[clean],
        u[clean],
        time_scales=time_scales,
    )
    looks: dict[str, Any] = {"dim": int(crops.features.shape[1])}
    for key, value in fit.model_params().items():
        looks[key] = float(f"{value:.3g}") if isinstance(value, float) else value
    return looks


def fit_extended(
    crops: SequenceCrops,
    seeds: Sequence[int] = (0, 1),
    n_clusters: int = 8,
    clean_cover: float = 0.1,
    base: dict[str, Any] | None = None,
    targets: dict[str, float] | None = None,
    passes: int = 2,
    n_grid: int = 12,
    time_scales: int = 1,
) -> ExtendedFit:
    """Fit every term (module docstring) to real crops.

    Parameters
    ----------
    crops : SequenceCrops
        Real crops (features and keypoints of the real embedder and pose estimator).
    seeds : sequence of int
        Seeds of the synthetic draws averaged per evaluated parameter value.
    n_clusters : int
        Look-alike clusters K (fixed; the share λ is fitted).
    clean_cover : float
        Crops less covered than this enter the base and pose fits.
    base : dict, optional
        Base looks to use instead of fitting them (e.g. a published set).
    targets : dict, optional
        ``lookalike``, ``alignment`` and ``occlusion_fall`` to match instead of the crops'
        own (e.g. statistics published for an embedder whose features are not at hand).
    passes : int
        Rounds of the look-alike and occlusion fits (each shifts the other's statistic).
    n_grid : int
        Grid points of each of those one-dimensional fits.
    time_scales : int
        Time-correlated components of the base looks: 1 (the drift) or 2 (drift and
        jitter; :func:`analysis.appearance_fit.fit_appearance`).
    """
    clean = crops.covered < clean_cover
    looks = dict(base) if base is not None else base_looks(crops, clean_cover, time_scales)
    pose = fit_pose_errors(
        crops.boxes[clean], crops.rel_heading[clean], crops.s2t[clean], crops.visibility[clean]
    )
    kp = replace(pose.params, hide_covered=True)
    real = {
        "lookalike": lookalike_statistic(crops.features, crops.ids),
        "alignment": alignment(crops, clean_cover),
        "occlusion_fall": float(np.mean([occlusion_fall(crops, s) for s in seeds])),
    }
    if targets is not None:
        real.update(targets)
    looks.update(
        lookalike_clusters=int(n_clusters),
        lookalike_share=0.0,
        lookalike_sway=0.0,
        occlusion_mix=0.0,
    )
    for _ in range(passes):
        _fit_lookalikes(crops, looks, kp, seeds, real, n_grid)
        kappa, _, _ = fit_increasing(
            lambda v: _mean_stat(crops, _with(looks, occlusion_mix=v), kp, seeds, "occlusion"),
            real["occlusion_fall"], 0.0, 3.0, n_grid,
        )  # fmt: skip
        looks["occlusion_mix"] = round(kappa, 3)
    fitted = {what: _mean_stat(crops, looks, kp, seeds, what) for what in STATISTICS}
    return ExtendedFit(looks, kp, pose, real, fitted)


def _fit_lookalikes(
    crops: SequenceCrops,
    looks: dict[str, Any],
    kp: KeypointParams,
    seeds: Sequence[int],
    real: dict[str, float],
    n_grid: int,
) -> None:
    """One round of the share λ (to ``lookalike``) then the sway σ (to ``alignment``), in place.

    The share is searched on a log scale of the within-cluster spread, ``λ = 1 - 10^-t``;
    the sway as ``s = σ·sqrt(1 - λ)``, the sway of the unit-scale own part.
    """
    s_now = looks["lookalike_sway"] * np.sqrt(1.0 - looks["lookalike_share"])

    def alike(t: float) -> float:
        share = _share(t)
        trial = _with(looks, lookalike_share=share, lookalike_sway=_sway(s_now, share))
        return _mean_stat(crops, trial, kp, seeds, "lookalike")

    t, _, _ = fit_increasing(alike, real["lookalike"], 0.0, 2.3, n_grid)
    share = looks["lookalike_share"] = round(_share(t), 4)

    def aligned(s: float) -> float:
        trial = _with(looks, lookalike_sway=_sway(s, share))
        return _mean_stat(crops, trial, kp, seeds, "alignment")

    s, _, _ = fit_increasing(aligned, real["alignment"], 0.0, 3.0, n_grid)
    looks["lookalike_sway"] = float(f"{_sway(s, share):.3g}")


def refit_population(
    crops: SequenceCrops, fit: ExtendedFit, seeds: Sequence[int] = (0, 1), n_grid: int = 12
) -> dict[str, Any]:
    """``fit``'s looks with the population terms (λ, σ) refitted to other crops.

    Everything else (base looks, occlusion mix, pose errors) stays as fitted elsewhere: the
    out-of-sample check of what transfers when only the people's confusability (how near
    look-alikes are, how much a person's variation points at them) is measured on the
    validation crops.
    """
    looks = dict(fit.looks)
    real = {
        "lookalike": lookalike_statistic(crops.features, crops.ids),
        "alignment": alignment(crops),
    }
    for _ in range(2):
        _fit_lookalikes(crops, looks, fit.keypoints, seeds, real, n_grid)
    return looks


def population_statistics(
    crops: SequenceCrops, looks: dict[str, Any], kp: KeypointParams, seeds: Sequence[int]
) -> dict[str, dict[str, float]]:
    """Real and synthetic (mean over seeds) look-alike ratio, alignment and occlusion fall."""
    real = {w: _statistic(crops, w, 0) for w in STATISTICS}
    synth = {w: _mean_stat(crops, looks, kp, [1000 + s for s in seeds], w) for w in STATISTICS}
    return {"real": real, "synthetic": synth}


def validate(
    crops: SequenceCrops,
    looks: dict[str, Any],
    keypoints: KeypointParams,
    seeds: Sequence[int],
) -> pd.DataFrame:
    """Rank-1 (%) by gallery representation, real crops beside synthetic ones, over seeds.

    Returns
    -------
    pandas.DataFrame
        ``representation``, ``real_mean``, ``real_std``, ``synthetic_mean``,
        ``synthetic_std``, ``difference`` (synthetic minus real, points).
    """
    from simnet.vision.study import reid_table

    real_runs, synth_runs = [], []
    for s in seeds:
        real_runs.append(
            reid_table(crops.features, crops.s2t, crops.ids, s).set_index("representation")
        )
        synth = synthetic_crops(crops, looks, keypoints, 1000 + s)
        synth_runs.append(
            reid_table(synth.features, synth.s2t, synth.ids, s).set_index("representation")
        )
    names = [n for n in VALIDATED if n in real_runs[0].index and n in synth_runs[0].index]
    real = pd.concat([r.loc[names, "rank1"] for r in real_runs], axis=1) * 100
    synth = pd.concat([r.loc[names, "rank1"] for r in synth_runs], axis=1) * 100
    return pd.DataFrame(
        {
            "representation": names,
            "real_mean": real.mean(axis=1).to_numpy(),
            "real_std": real.std(axis=1, ddof=0).to_numpy(),
            "synthetic_mean": synth.mean(axis=1).to_numpy(),
            "synthetic_std": synth.std(axis=1, ddof=0).to_numpy(),
            "difference": (synth.mean(axis=1) - real.mean(axis=1)).to_numpy(),
        }
    )


def fit_summary(fit: ExtendedFit) -> dict[str, Any]:
    """JSON-ready summary of a fit."""
    return {
        "looks": fit.looks,
        "keypoints": asdict(fit.keypoints),
        "pose_real": asdict(fit.pose.real),
        "pose_synthetic": asdict(fit.pose.synthetic),
        "pose_ks": fit.pose.ks.tolist(),
        "targets": fit.targets,
        "fitted": fit.fitted,
    }


def _load(names: Sequence[str], embedder: Any, cache: Path) -> SequenceCrops:
    from simnet.datasets.root import default_data_root
    from simnet.vision.calibration_crops import load_crops, pool

    mot = default_data_root() / "mot15"
    parts = [load_crops(mot / n, embedder, cache) for n in names]
    return parts[0] if len(parts) == 1 else pool(parts)


def _main(argv: Sequence[str] | None = None) -> int:  # pragma: no cover - a study, not a test
    from simnet.vision.embedders.factory import EmbedderConfig, build_embedder

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=Path, required=True, help="pose / feature cache folder")
    ap.add_argument("--embedder", choices=("color-hist", "torch"), default="color-hist")
    ap.add_argument("--weights", default=None, help="torch checkpoint")
    ap.add_argument("--fit", default="PETS09-S2L1", help="comma-separated sequences")
    ap.add_argument("--validate", default="TUD-Campus,TUD-Stadtmitte")
    ap.add_argument("--seeds", type=int, default=3, help="validation seeds")
    ap.add_argument("--out", type=Path, default=None, help="JSON summary")
    ap.add_argument(
        "--time-scales", type=int, choices=(1, 2), default=1, help="1: drift; 2: drift and jitter"
    )
    args = ap.parse_args(argv)
    cfg = EmbedderConfig(kind=args.embedder, weights=args.weights)
    if args.embedder == "color-hist":
        cfg = EmbedderConfig(kind="color-hist", input_size=(64, 128))
    embedder = build_embedder(cfg)
    start = time.perf_counter()
    train = _load(args.fit.split(","), embedder, args.cache)
    fit = fit_extended(train, time_scales=args.time_scales)
    seeds = list(range(args.seeds))
    out: dict[str, Any] = {"embedder": embedder.config(), "fit_on": train.name, **fit_summary(fit)}
    held_out = _load(args.validate.split(","), embedder, args.cache)
    runs = (
        ("in_sample", train, fit.looks),
        ("out_of_sample", held_out, fit.looks),
        ("out_of_sample_population_refit", held_out, refit_population(held_out, fit)),
    )
    for name, crops, looks in runs:
        table = validate(crops, looks, fit.keypoints, seeds)
        out[name] = {
            "sequences": crops.name,
            "looks": {k: looks[k] for k in ("lookalike_share", "lookalike_sway")},
            "statistics": population_statistics(crops, looks, fit.keypoints, seeds),
            "table": table.to_dict(orient="records"),
        }
        print(f"{name}: {crops.name}", out[name]["looks"], out[name]["statistics"])
        print(table.to_string(index=False, float_format=lambda v: f"{v:.1f}"))
    out["seconds"] = time.perf_counter() - start
    print(json.dumps(fit_summary(fit), indent=1, default=str))
    if args.out is not None:
        args.out.write_text(json.dumps(out, indent=2, default=str), encoding="utf-8")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
