"""Scoring MOTChallenge result files against a MOTChallenge ground-truth folder.

Layout (as TrackEval's MOT challenge dataset, without the benchmark/split sub-folders):

- ground truth: ``GT_DIR/<sequence>/gt/gt.txt`` and, optionally, ``GT_DIR/<sequence>/seqinfo.ini``
  (its ``seqLength`` bounds the frame numbers of a result file);
- results: ``RESULTS_DIR/<sequence>.txt``.

The result is a table with one row per sequence and a final ``COMBINED`` row (TrackEval's
combination over sequences).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from analysis.evaluate import METRIC_KEYS, SequenceScore, combine_scores, score_sequence
from analysis.frames import SequenceError
from analysis.motio import MotFormatError, data_line_numbers, read_mot_file, read_seqinfo

COMBINED = "COMBINED"


def find_sequences(gt_dir: str | Path) -> dict[str, Path]:
    """Sequences of a ground-truth folder: name -> sequence folder (holding ``gt/gt.txt``).

    Raises
    ------
    MotFormatError
        If ``gt_dir`` is not a folder or holds no ``<sequence>/gt/gt.txt``.
    """
    gt_dir = Path(gt_dir)
    if not gt_dir.is_dir():
        raise MotFormatError("ground-truth folder not found", gt_dir)
    found = {p.parent.parent.name: p.parent.parent for p in sorted(gt_dir.glob("*/gt/gt.txt"))}
    if not found:
        raise MotFormatError("no <sequence>/gt/gt.txt in the ground-truth folder", gt_dir)
    return found


def _check_frames(path: Path, res: np.ndarray, seq_length: int | None) -> None:
    if seq_length is None or len(res) == 0:
        return
    bad = np.flatnonzero(res[:, 0] > seq_length)
    if len(bad):
        line = int(data_line_numbers(path)[bad[0]])
        frame = int(res[bad[0], 0])
        raise MotFormatError(
            f"column 1 (frame): {frame} is beyond the sequence length {seq_length} (seqinfo.ini)",
            path,
            line,
            "frame",
        )


def _duplicate_line(path: Path, res: np.ndarray) -> int | None:
    """Line of the first row repeating an id already used in its frame."""
    key = res[:, 0].astype(np.int64) * (2**31) + res[:, 1].astype(np.int64)
    _, first = np.unique(key, return_index=True)
    repeated = np.setdiff1d(np.arange(len(res)), first)
    return int(data_line_numbers(path)[repeated.min()]) if len(repeated) else None


def _score(
    gt_path: Path, res_path: Path, seq_length: int | None, iou_threshold: float
) -> SequenceScore:
    gt = read_mot_file(gt_path)
    res = read_mot_file(res_path) if res_path.is_file() else np.zeros((0, 10))
    _check_frames(res_path, res, seq_length)
    try:
        return score_sequence(gt, res, iou_threshold)
    except SequenceError as exc:
        path, rows = (gt_path, gt) if exc.source == "ground truth" else (res_path, res)
        raise MotFormatError(str(exc), path, _duplicate_line(path, rows), "id") from exc


def evaluate_mot_dirs(
    gt_dir: str | Path,
    results_dir: str | Path,
    *,
    iou_threshold: float = 0.5,
    sequences: list[str] | None = None,
    allow_missing: bool = False,
) -> pd.DataFrame:
    """Score every result file of ``results_dir`` against ``gt_dir``.

    Parameters
    ----------
    gt_dir : str or Path
        MOTChallenge ground-truth folder (``<sequence>/gt/gt.txt``).
    results_dir : str or Path
        Folder of ``<sequence>.txt`` result files.
    iou_threshold : float
        Minimum IoU of a match (CLEAR and identity metrics).
    sequences : list of str, optional
        Sequences to score; default every sequence of ``gt_dir``.
    allow_missing : bool
        Score a sequence without a result file as an empty tracker output instead of failing.

    Returns
    -------
    pandas.DataFrame
        Index ``sequence`` (the sequences, then ``COMBINED``), columns
        :data:`analysis.evaluate.METRIC_KEYS`.

    Raises
    ------
    MotFormatError
        A missing folder or result file, a result file for a sequence the ground truth does
        not have, a malformed line, a frame beyond ``seqLength`` or an id twice in a frame;
        the message names the file and, where it applies, the line.
    """
    known = find_sequences(gt_dir)
    results_dir = Path(results_dir)
    if not results_dir.is_dir():
        raise MotFormatError("results folder not found", results_dir)
    for path in sorted(results_dir.glob("*.txt")):
        if path.stem not in known:
            raise MotFormatError(f"unknown sequence {path.stem!r} (not in {Path(gt_dir)})", path)
    names = sorted(known) if sequences is None else list(sequences)
    scores: dict[str, SequenceScore] = {}
    for seq in names:
        if seq not in known:
            raise MotFormatError(f"unknown sequence {seq!r}", Path(gt_dir))
        res_path = results_dir / f"{seq}.txt"
        if not res_path.is_file() and not allow_missing:
            raise MotFormatError(f"result file for sequence {seq!r} not found", res_path)
        ini = known[seq] / "seqinfo.ini"
        seq_length = int(read_seqinfo(ini)["seqLength"]) if ini.is_file() else None
        gt_path = known[seq] / "gt" / "gt.txt"
        scores[seq] = _score(gt_path, res_path, seq_length, iou_threshold)
    table = {seq: s.scores() for seq, s in scores.items()}
    table[COMBINED] = combine_scores(list(scores.values()))
    frame = pd.DataFrame.from_dict(table, orient="index", columns=list(METRIC_KEYS))
    frame.index.name = "sequence"
    return frame
