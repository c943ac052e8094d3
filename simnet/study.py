"""``simnet study paper``: the reference paper's experiments, regenerated into one report.

Three studies, each a table in the paper's layout and a figure:

- **re-ID** (paper Fig. 3): rank-1 by gallery representation (full, mean, random 2-bin,
  orientation L-bin with k-means edges) on PETS09-S2L1, ADL-Rundle-8 and Venice-2, with
  *synthetic* appearance features and keypoints on the real ground-truth trajectories
  (:func:`simnet.sensing.replay.replay_sequence` in ``gt`` mode, 80/20 gallery/query split,
  :func:`analysis.reid.reid_study`);
- **single camera** (Table I): the four RBPF presets on the three sequences from the public
  detections (scenarios ``paper_single_*.yaml``), with each of the two spatial scores
  (``spatial_score: paper`` and ``gaussian``): IDF1 IDP IDR FP FN IDs MOTA MOTP; and on
  PETS09-S2L1 with real appearance (features and keypoints from the video's crops,
  ``image_pets09.yaml``) beside the same scenario's synthetic looks (the colour-hist preset,
  calibrated to those features);
- **multi camera** (Table II): every sharing policy on ``walkway3.yaml`` and ``campus.yaml``
  with SORT and with the paper's RBPF (pos-ori) per node: online and final multi-camera IDF1,
  IDP, IDR, bytes on air per node per second and agreement time (``simnet study multicam``
  runs this table alone).

``quick`` shortens every run (seconds of simulated time, the first frames of each sequence)
so the whole study runs in well under a minute; its figures are then not comparable with
the paper's.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.plots import plot_accuracy_vs_bandwidth, plot_rank1_bars
from analysis.reid import reid_study
from analysis.report import markdown_table
from simnet.fusion.config import POLICIES
from simnet.rng import component_rng
from simnet.runner import execute
from simnet.scenario import load_scenario
from simnet.sensing.calibrated import CALIBRATED_PETS_CNN

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / "scenarios"

SEQUENCES = ("PETS09-S2L1", "ADL-Rundle-8", "Venice-2")
"""The paper's three MOT15 sequences."""

SINGLE_FILES = {
    "PETS09-S2L1": "paper_single_pets09.yaml",
    "ADL-Rundle-8": "paper_single_adl_rundle8.yaml",
    "Venice-2": "paper_single_venice2.yaml",
}
PRESETS = {
    "reid-mean": "Only reID",
    "reid-ori": "Only reID with Ori.",
    "pos-mean": "Pos. + Avg. reID",
    "pos-ori": "Pos. + reID with Ori.",
}
"""Tracker preset → the paper's column name in Table I."""

APPEARANCE_ONLY = ("reid-mean", "reid-ori")
"""Presets without position: their runs do not depend on the spatial score."""
SPATIAL_SCORES = ("paper", "gaussian")
"""The RBPF's two spatial scores, both reported in Table I (``paper``: the presets' default)."""
REAL_FILES = {"PETS09-S2L1": "image_pets09.yaml"}
"""Sequences of Table I also run with real appearance (their video's crops)."""
APPEARANCES = {
    "synthetic pets-cnn": [],
    "real colour-hist": [],
    "synthetic colour-hist": ["sensors[0].appearance.kind=model"],
}
"""Appearance label → overrides: the ``paper_single_*`` scenarios' calibrated synthetic looks,
and ``image_pets09.yaml``'s real crops or its synthetic looks (the colour-hist preset)."""
TABLE1 = ("IDF1", "IDP", "IDR", "FP", "FN", "IDSW", "MOTA", "MOTP")
MULTICAM_FILES = ("walkway3.yaml", "campus.yaml")
REID_APPEARANCE: dict[str, Any] = dict(CALIBRATED_PETS_CNN)
"""Appearance of the re-ID study: calibrated to the TUD-trained CNN's features of the real
PETS09-S2L1 crops (:data:`simnet.sensing.calibrated.CALIBRATED_PETS_CNN`; reproduce with
``python -m simnet.vision.calibrate``). The synthetic default (separability 1, isotropic,
no drift) scores 100 % rank-1 with every representation."""


@dataclass(frozen=True)
class StudyOptions:
    """What to run.

    Attributes
    ----------
    quick : bool
        Shorten everything (a smoke test of the whole pipeline).
    seed : int
        First seed: runs use seeds ``seed, seed + 1, …, seed + n_seeds - 1`` (each seeds
        every component of a run, and the re-ID looks and split).
    n_seeds : int
        Number of seeds; tables report means (and IDF1 spreads) over them.
    log : callable
        Progress messages (one line each).
    """

    quick: bool = False
    seed: int = 1
    n_seeds: int = 1
    log: Callable[[str], None] = field(default=lambda _msg: None)

    @property
    def seeds(self) -> list[int]:
        """The seeds of every run."""
        return [self.seed + k for k in range(max(1, self.n_seeds))]


# --- re-ID ----------------------------------------------------------------------------------


def reid_crops(
    folder: Path,
    seed: int,
    max_frames: int | None = None,
    appearance: Mapping[str, Any] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Synthetic re-ID features of every ground-truth box of a MOTChallenge sequence.

    Parameters
    ----------
    folder : Path
        The sequence folder.
    seed : int
        Seeds the identity looks, detector and keypoint noise.
    max_frames : int, optional
        Use only the first frames.
    appearance : mapping, optional
        ``AppearanceModel`` parameters; default :data:`REID_APPEARANCE`.

    Returns
    -------
    features : ndarray, shape (n, D)
    s2t : ndarray, shape (n,)
        S2T ratio of the synthetic keypoints (NaN where undefined).
    ids : ndarray, shape (n,), int64
        Ground-truth identity of each crop.
    """
    from simnet.sensing.detector import DetectorParams
    from simnet.sensing.replay import iter_frames, replay_sequence
    from trackers.orientation import s2t_ratio

    looks = dict(REID_APPEARANCE if appearance is None else appearance)
    sensor = replay_sequence(folder, seed=seed, detections="gt", appearance=looks)
    # every visible person is "detected" with an exact box: the crops of the re-ID study
    sensor.detector = DetectorParams(p_detect=1.0, box_noise=0.0, clutter_rate=0.0)
    feats, s2t, ids = [], [], []
    for k, obs in iter_frames(sensor):
        if max_frames is not None and k > max_frames:
            break
        det = obs.detections
        keep = obs.det_person >= 0
        if det.features is None or not keep.any():
            continue
        feats.append(det.features[keep])
        s2t.append(
            s2t_ratio(det.keypoints[keep])
            if det.keypoints is not None
            else np.full(int(keep.sum()), np.nan)
        )
        ids.append(obs.det_person[keep])
    return np.concatenate(feats), np.concatenate(s2t), np.concatenate(ids)


def reid_sequence(
    folder: Path,
    seed: int,
    max_frames: int | None = None,
    bins: Iterable[int] = range(2, 9),
    appearance: Mapping[str, Any] | None = None,
) -> pd.DataFrame:
    """Rank-1, mAP and gallery size per representation on one sequence (synthetic looks).

    The features of :func:`reid_crops`; split and bins seeded by ``seed`` and the sequence.
    """
    from simnet.vision.study import study_builders

    name = Path(folder).name
    feats, s2t, ids = reid_crops(Path(folder), seed, max_frames, appearance)
    builders = study_builders(component_rng(seed, f"study/reid/{name}/bins"), list(bins))
    rng = component_rng(seed, f"study/reid/{name}/split")
    return reid_study(feats, s2t, ids, builders, rng)


def reid_table(data_root: Path, opts: StudyOptions) -> pd.DataFrame:
    """Rank-1, mAP and gallery size per sequence and representation."""
    frames = 60 if opts.quick else None
    bins = (2, 4, 6, 8) if opts.quick else range(2, 9)
    parts = []
    for seq in SEQUENCES:
        for seed in opts.seeds:
            opts.log(f"re-ID: {seq} seed {seed}")
            table = reid_sequence(data_root / "mot15" / seq, seed, frames, bins)
            table.insert(0, "sequence", seq)
            table.insert(1, "seed", seed)
            parts.append(table)
    return pd.concat(parts, ignore_index=True)


# --- single camera --------------------------------------------------------------------------


def _run(file: Path, overrides: list[str], out: Path) -> dict:
    loaded = load_scenario(file, overrides)
    _, metrics, _ = execute(loaded, out)
    return metrics


def table1_runs() -> list[tuple[str, str, str]]:
    """``(sequence, appearance, scenario file)`` of every Table I block, in report order."""
    runs = [(seq, "synthetic pets-cnn", name) for seq, name in SINGLE_FILES.items()]
    for seq, name in REAL_FILES.items():
        runs += [(seq, "real colour-hist", name), (seq, "synthetic colour-hist", name)]
    return runs


def single_camera_table(out: Path, opts: StudyOptions) -> pd.DataFrame:
    """Table I: one row per (sequence, appearance, spatial score, preset, seed) with the
    paper's eight columns."""
    rows: list[dict[str, Any]] = []
    for seq, looks, name in table1_runs():
        for spatial in SPATIAL_SCORES:
            for preset, column in PRESETS.items():
                for seed in opts.seeds:
                    key = {"sequence": seq, "appearance": looks, "tracker": column, "seed": seed}
                    if spatial != SPATIAL_SCORES[0] and preset in APPEARANCE_ONLY:
                        # no spatial score without position: the same run as the first form
                        same = next(r for r in rows if key.items() <= r.items())
                        rows.append(same | {"spatial": spatial})
                        continue
                    opts.log(f"single camera: {seq} {looks} {spatial} {preset} seed {seed}")
                    cam = _single_run(name, looks, spatial, preset, seed, out, opts.quick)
                    rows.append(key | {"spatial": spatial} | {k: cam[k] for k in TABLE1})
    return pd.DataFrame(rows)


def _single_run(
    name: str, looks: str, spatial: str, preset: str, seed: int, out: Path, quick: bool
) -> dict[str, Any]:
    """The camera metrics of one Table I run."""
    sets = [f"tracker.id={preset}", f"seed={seed}", *APPEARANCES[looks]]
    sets.append(f"tracker.params.spatial_score={spatial}")
    if quick:
        sets.append("duration=3")
        if name in REAL_FILES.values():  # features of the first frames only
            sets.append("sensors[0].source.frames=[1, 21]")
    run_dir = out / f"{Path(name).stem}-{looks.replace(' ', '-')}-{spatial}-{preset}-s{seed}"
    return _run(SCENARIOS / name, sets, run_dir)["cameras"]["cam"]


# --- multi camera ---------------------------------------------------------------------------

MULTICAM_TRACKERS = {"sort": "SORT", "pos-ori": "RBPF pos-ori"}
"""Per-node tracker of Table II (``tracker.id``) → its row label: SORT, and the paper's RBPF
with position and orientation-binned appearance (preset parameters)."""


def multicam_table(
    out: Path,
    opts: StudyOptions,
    trackers: Mapping[str, str] | None = None,
    files: Iterable[str] = MULTICAM_FILES,
    policies: Iterable[str] | None = None,
    tuned: Mapping[str, Mapping[str, Mapping[str, Any]]] | None = None,
    extra: Iterable[str] = (),
) -> pd.DataFrame:
    """Table II: one row per (scenario, tracker, policy, seed): online and final multi-camera
    IDF1, final IDP IDR, bytes per node per second and the time to a consistent global
    identity.

    Parameters
    ----------
    out : Path
        Folder of the run folders.
    opts : StudyOptions
        Seeds and ``quick``.
    trackers : mapping, optional
        ``tracker.id`` → label; default :data:`MULTICAM_TRACKERS`.
    files : iterable of str
        Scenario files under ``scenarios/``.
    policies : iterable of str, optional
        Fusion policies; default every policy the scenario's trackers support (``positions``
        needs ground-plane trackers and is left out of image-plane scenarios).
    tuned : mapping, optional
        Scenario name → policy → key → value (``tuned.yaml`` of ``simnet study bandwidth``)
        applied to that scenario's runs of that policy; otherwise the scenario's own values.
    extra : iterable of str
        ``key=value`` overrides of every run (``--set``, e.g. a shorter ``duration``).
    """
    trackers = dict(MULTICAM_TRACKERS if trackers is None else trackers)
    rows = []
    for name in files:
        names = list(policies) if policies is not None else _image_plane_policies()
        for tracker, label in trackers.items():
            for policy in names:
                for seed in opts.seeds:
                    opts.log(f"multi camera: {name} {label} {policy} seed {seed}")
                    chosen = (tuned or {}).get(Path(name).stem, {}).get(policy, {})
                    row = _multicam_row(name, policy, seed, out, opts.quick, tracker, chosen,
                                        list(extra))  # fmt: skip
                    rows.append({"scenario": row.pop("scenario"), "tracker": label, **row})
    return pd.DataFrame(rows)


def _image_plane_policies() -> list[str]:
    return [p for p in POLICIES if p != "positions"]


def _multicam_row(
    name: str,
    policy: str,
    seed: int,
    out: Path,
    quick: bool,
    tracker: str = "sort",
    chosen: Mapping[str, Any] | None = None,
    extra: list[str] | None = None,
) -> dict[str, Any]:
    sets = multicam_overrides(policy, seed, quick, tracker, chosen) + list(extra or [])
    tag = "" if tracker == "sort" else f"-{tracker}"
    metrics = _run(SCENARIOS / name, sets, out / f"{Path(name).stem}{tag}-{policy}-s{seed}")
    multi, net = metrics["multicam"], metrics.get("network", {})
    online = metrics.get("multicam_online", {})
    fusion = metrics.get("fusion", {})
    return {
        "scenario": Path(name).stem,
        "policy": policy,
        "seed": seed,
        "IDF1": multi["IDF1"],
        "IDF1_online": online.get("IDF1", np.nan),
        "IDP": multi["IDP"],
        "IDR": multi["IDR"],
        "bytes_per_node_s": float(net.get("bytes_on_air_per_node_per_s_mean", 0.0)),
        "agreement_s": fusion.get("agreement_time_mean", np.nan),
    }


def multicam_overrides(
    policy: str, seed: int, quick: bool = False, tracker: str = "sort",
    chosen: Mapping[str, Any] | None = None,
) -> list[str]:  # fmt: skip
    """The ``--set`` overrides of one Table II run.

    Parameters
    ----------
    policy : str
        Fusion policy.
    seed : int
        Run seed.
    quick : bool
        Shortened run (15 s, a batch every 20 frames).
    tracker : str
        ``tracker.id``; any other than ``sort`` runs with its preset's own parameters.
    chosen : mapping, optional
        Tuned key → value of this scenario and policy.
    """
    from simnet.sweep.expand import yaml_value

    sets = [f"fusion.policy={policy}", f"seed={seed}"]
    sets += [f"{k}={yaml_value(v)}" for k, v in (chosen or {}).items()]
    if tracker != "sort":
        sets += [f"tracker.id={tracker}", "tracker.params={}"]  # the preset's own parameters
    if quick:
        sets += ["duration=15", "fusion.period_frames=20"]
    return sets


def multicam_summary(multi: pd.DataFrame) -> pd.DataFrame:
    """Table II as reported: per (scenario, tracker, policy) the mean [95 % CI] over seeds of
    online and final IDF1 (%, logit-bounded), IDP, IDR, mean bytes per node per second and the
    agreement time (s)."""
    records = []
    by = [c for c in ("scenario", "tracker", "policy") if c in multi.columns]
    for key, part in multi.groupby(by, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        row: dict[str, Any] = dict(zip(by, key, strict=True)) | {"seeds": len(part)}
        for col, label in (("IDF1_online", "IDF1 online"), ("IDF1", "IDF1 final"),
                           ("IDP", "IDP"), ("IDR", "IDR")):  # fmt: skip
            row[label] = _mean_ci_text(part[col], 100.0, unit=True) if col in part else ""
        row["bytes_per_node_s"] = round(float(part["bytes_per_node_s"].mean()), 1)
        if "agreement_s" in part:
            row["agreement s"] = _mean_ci_text(part["agreement_s"], 1.0, unit=False, floor=0.0)
        records.append(row)
    return pd.DataFrame(records)


def _mean_ci_text(values: pd.Series, scale: float, unit: bool, floor: float = -np.inf) -> str:
    from analysis.stats import mean_ci

    mean, lo, hi = mean_ci(values.to_numpy(np.float64), unit=unit)
    if not np.isfinite(mean):
        return ""
    lo = max(lo, floor)  # a time: the t-interval is cut at zero
    if len(values.dropna()) < 2:
        return f"{scale * mean:.1f}"
    return f"{scale * mean:.1f} [{scale * lo:.1f}, {scale * hi:.1f}]"


def write_multicam_report(out: Path, opts: StudyOptions, policies: list[str] | None = None,
                          trackers: Mapping[str, str] | None = None,
                          files: Iterable[str] = MULTICAM_FILES,
                          tuned: Mapping[str, Any] | None = None,
                          extra: Iterable[str] = ()) -> Path:  # fmt: skip
    """Table II alone (``simnet study multicam``): ``out/multi_camera.csv`` and
    ``out/report.md``."""
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    extra = list(extra)
    multi = multicam_table(out / "runs", opts, trackers, files, policies, tuned, extra)
    multi.to_csv(out / "multi_camera.csv", index=False)
    seeds = opts.seeds
    where = ("thresholds from the tuned values file" if tuned else
             "the scenarios' own fusion settings (their match thresholds are hand-set: give "
             "`--tuned` a tuned.yaml of `simnet study bandwidth` to use chosen ones)")  # fmt: skip
    text = "\n".join([
        "# simnet study multicam (paper Table II)", "",
        f"Seeds {seeds[0]}–{seeds[-1]}; "
        f"{'quick: runs shortened to 15 s' if opts.quick else 'full scenario durations'}; "
        f"{where}; calibrated looks; overrides: {', '.join(extra) or 'none'}; wall time "
        f"{time.perf_counter() - start:.0f} s.", "",
        _MULTICAM_CAPTION, "",
        markdown_table(multicam_summary(multi), index=False, digits=1), "",
    ])  # fmt: skip
    (out / "report.md").write_text(text, encoding="utf-8")
    return out / "report.md"


_MULTICAM_CAPTION = (
    "Multi-camera identity over all cameras with global ids (%, mean [95 % CI over seeds, "
    "logit-bounded]): online = the label each node held at each frame, final = every node's "
    "last label applied to all its frames; bytes on air per node per second; agreement = time "
    "from a person's first sighting by a later camera until that camera's online label equals "
    "the earlier camera's final one (s, over the pairs that agreed)."
)


# --- report ---------------------------------------------------------------------------------


def _percent(df: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    out = df.copy()
    for c in columns:
        out[c] = (100.0 * out[c]).round(1)
    return out


def seed_means(df: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Mean over seeds of every numeric column, per group of ``by`` (first-seen order)."""
    values = [c for c in df.columns if c not in (*by, "seed")]
    return df.groupby(by, sort=False)[values].mean().reset_index()


def _idf1_spread(df: pd.DataFrame, by: list[str]) -> pd.Series:
    """``"mean ± std"`` of IDF1 (percent) over seeds, per group of ``by``."""
    g = df.groupby(by, sort=False)["IDF1"]
    mean, std = 100.0 * g.mean(), 100.0 * g.std(ddof=1).fillna(0.0)
    return pd.Series([f"{m:.1f} ± {d:.1f}" for m, d in zip(mean, std, strict=True)], mean.index)


def _table1_layout(df: pd.DataFrame) -> pd.DataFrame:
    """The paper's layout: rows = sequence (with appearance and spatial score when the table
    holds several), columns = tracker, cells IDF1/IDP/…/MOTP (seed means; FP, FN and IDs
    rounded to integers)."""
    df = df.assign(sequence=_row_label(df)).drop(columns=["appearance", "spatial"], errors="ignore")
    order = list(dict.fromkeys(df["sequence"]))
    pct = _percent(seed_means(df, ["sequence", "tracker"]), ["IDF1", "IDP", "IDR", "MOTA", "MOTP"])

    def cell(r: pd.Series) -> str:
        return "/".join(
            str(round(r[k])) if k in ("FP", "FN", "IDSW") else f"{r[k]:.1f}" for k in TABLE1
        )

    pct["cell"] = pct.apply(cell, axis=1)
    wide = pct.pivot(index="sequence", columns="tracker", values="cell")
    return wide.reindex(index=order, columns=list(PRESETS.values()))


def _row_label(df: pd.DataFrame) -> pd.Series:
    """A Table I row's name: the sequence, then its appearance and spatial score (where the
    table has them)."""
    label = df["sequence"].astype(str)
    for key in ("appearance", "spatial"):
        if key in df.columns:
            label = label + ", " + df[key].astype(str)
    return label


def write_paper_report(out: Path, data_root: Path, opts: StudyOptions) -> Path:
    """Run the three studies and write ``out/report.md`` with tables, figures and CSVs.

    Returns
    -------
    Path
        The report file.
    """
    out.mkdir(parents=True, exist_ok=True)
    runs = out / "runs"
    start = time.perf_counter()
    reid = reid_table(data_root, opts)
    single = single_camera_table(runs, opts)
    multi = multicam_table(runs, opts)
    reid.to_csv(out / "reid.csv", index=False)
    single.to_csv(out / "single_camera.csv", index=False)
    multi.to_csv(out / "multi_camera.csv", index=False)
    plot_rank1_bars(seed_means(reid, ["sequence", "representation"]), out / "reid_rank1")
    for name in multi["scenario"].unique():
        part = multi[(multi["scenario"] == name) & (multi["bytes_per_node_s"] > 0)].copy()
        part["setting"] = part["tracker"]  # one point per per-node tracker, per policy
        plot_accuracy_vs_bandwidth(part, out / f"bandwidth_{name}", metric="IDF1_online")
    text = _report_text(reid, single, multi, opts, time.perf_counter() - start)
    report = out / "report.md"
    report.write_text(text, encoding="utf-8")
    return report


def table1_markdown(single: pd.DataFrame, n_seeds: int) -> list[str]:
    """The lines of the Table I section: one table per spatial score on the synthetic looks,
    the real-appearance block, and the IDF1 spreads."""
    parts = [
        "Public detections; cells are IDF1 / IDP / IDR / FP / FN / IDs / MOTA / MOTP "
        "(percent for rates, MOTP = mean IoU of matches).",
        "",
    ]
    synthetic = single[single["appearance"] == "synthetic pets-cnn"]
    for spatial in SPATIAL_SCORES:
        part = synthetic[synthetic["spatial"] == spatial].drop(columns=["appearance", "spatial"])
        if len(part):
            parts += [
                f"Synthetic looks (calibrated `pets-cnn`), `spatial_score: {spatial}`"
                + (" (the presets' default):" if spatial == "paper" else ":"),
                "",
                markdown_table(_table1_layout(part)),
                "",
            ]
    real = single[single["appearance"] != "synthetic pets-cnn"]
    if len(real):
        parts += [
            "Real appearance: features (colour histogram) and keypoints (BlazePose) from each "
            "detection's crop of the video (`image_pets09.yaml`), beside the same scenario with "
            "synthetic looks (the `colour-hist` preset, calibrated to those features):",
            "",
            markdown_table(_table1_layout(real)),
            "",
        ]
    labelled = single.assign(sequence=_row_label(single))
    spread = _idf1_spread(labelled, ["sequence", "tracker"]).rename("IDF1").reset_index()
    order = list(dict.fromkeys(spread["sequence"]))
    spread = spread.pivot(index="sequence", columns="tracker", values="IDF1")
    spread = spread.reindex(index=order, columns=list(PRESETS.values()))
    parts += [f"IDF1 (%), mean ± standard deviation over {n_seeds} seed(s):", ""]
    return [*parts, markdown_table(spread), ""]


def _report_text(
    reid: pd.DataFrame, single: pd.DataFrame, multi: pd.DataFrame, opts: StudyOptions, wall: float
) -> str:
    mode = (
        "**quick mode**: every run shortened (3 s of each sequence, 15 s of each multi-camera "
        "scenario, the first 60 frames for re-ID); figures are a smoke test, not results."
        if opts.quick
        else "full runs: whole sequences, full scenario durations."
    )
    r = seed_means(reid, ["sequence", "representation"])
    r["rank1"] = (100.0 * r["rank1"]).round(2)
    r["mAP"] = (100.0 * r["mAP"]).round(2)
    rank_wide = r.pivot(index="representation", columns="sequence", values="rank1")
    rank_wide = rank_wide.reindex(index=list(dict.fromkeys(r["representation"])))
    size_wide = r.pivot(index="representation", columns="sequence", values="gallery_size")
    size_wide = size_wide.reindex(index=rank_wide.index)
    m = multicam_summary(multi)
    seeds = opts.seeds
    seed_text = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}–{seeds[-1]}"
    parts = [
        "# simnet study paper",
        "",
        f"{seed_text.capitalize()} (tables: means over seeds); {mode} Wall time {wall:.0f} s.",
        "",
        "## Re-ID: rank-1 (%) by gallery representation (paper Fig. 3)",
        "",
        "Synthetic appearance features (calibrated to a CNN's features of the real "
        "PETS09-S2L1 crops: `simnet.sensing.calibrated.CALIBRATED_PETS_CNN`) and "
        "keypoints on the real ground-truth trajectories; "
        "80/20 gallery/query split per identity; orientation bins from k-means over the "
        "gallery's S2T values.",
        "",
        markdown_table(rank_wide, digits=2),
        "",
        "Gallery size (stored features):",
        "",
        markdown_table(size_wide, digits=0),
        "",
        "![rank-1](reid_rank1.png)",
        "",
        "## Single camera (paper Table I)",
        "",
        *table1_markdown(single, len(seeds)),
        "## Multi camera (paper Table II), every sharing policy, SORT and RBPF per node",
        "",
        _MULTICAM_CAPTION,
        "",
        markdown_table(m, index=False, digits=1),
        "",
    ]
    for name in multi["scenario"].unique():
        parts += [f"![{name}](bandwidth_{name}.png)", ""]
    return "\n".join(parts)
