"""Multi-camera datasets as one MOTChallenge folder per camera, with global identities.

Layout: ``<folder>/<camera>/seqinfo.ini``, ``<folder>/<camera>/gt/gt.txt`` and optionally
``det/det.txt`` for every camera sub-folder (sorted by name). Identities must be consistent
across cameras (the same person has the same id everywhere). Frame ``k`` of every camera is
taken at the same time unless its ``seqinfo.ini`` has a ``timeOffset`` key (time of frame 1,
s).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from analysis.motio import MotFormatError, read_seqinfo
from simnet.datasets.mot import input_error, load_mot_sequence
from simnet.datasets.tables import Sequence
from simnet.errors import InputError


def time_offset(seqinfo: Path) -> float:
    """The ``timeOffset`` (s) of a ``seqinfo.ini``, 0 when absent."""
    try:
        value = read_seqinfo(seqinfo).get("timeOffset", 0.0)
    except MotFormatError as err:
        raise input_error(err) from None
    try:
        return float(value)
    except ValueError:
        msg = f"timeOffset must be a number, got {value!r}"
        raise InputError(msg, seqinfo, key="timeOffset") from None


def load_multicam(
    folder: str | Path, flavour: Literal["auto", "mot15", "mot16", "mot17"] = "auto"
) -> dict[str, Sequence]:
    """Load every camera sub-folder of ``folder``; keyed by sub-folder name.

    Raises
    ------
    InputError
        No camera sub-folder, a malformed camera folder, or a bad ``timeOffset``.
    """
    folder = Path(folder)
    subs = sorted(p for p in folder.iterdir() if (p / "seqinfo.ini").is_file())
    if not subs:
        raise InputError("no camera sub-folders with seqinfo.ini", folder)
    return {
        sub.name: load_mot_sequence(
            sub, flavour, name=sub.name, time_offset=time_offset(sub / "seqinfo.ini")
        )
        for sub in subs
    }
