"""Reference values on MOT15 TUD-Campus / TUD-Stadtmitte (ref/test.txt vs gt/gt.txt).

Expected values are TrackEval 1.3.0's (BENCHMARK=MOT15, run on these files), which round to the
table in ../shared/data/README.md (also py-motmetrics 1.4.0's).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis.evaluate import METRIC_KEYS, evaluate_sequence
from analysis.motio import read_mot_file

TRACKEVAL = {
    "TUD-Campus": {
        "MOTA": 0.5264623955431755,
        "MOTP": 0.7227989153605385,
        "IDF1": 0.5576592082616179,
        "IDP": 0.7297297297297297,
        "IDR": 0.45125348189415043,
        "IDTP": 162,
        "IDFP": 60,
        "IDFN": 197,
        "FP": 13,
        "FN": 150,
        "IDSW": 7,
        "Frag": 7,
        "MT": 1,
        "PT": 6,
        "ML": 1,
        "Recall": 0.5821727019498607,
        "Precision": 0.9414414414414415,
        "HOTA": 0.3913974378451139,
        "DetA": 0.418047030142763,
        "AssA": 0.36912068120832836,
        "LocA": 0.770052227022172,
        "GT_IDs": 8,
        "Dets": 222,
        "GT_Dets": 359,
    },
    "TUD-Stadtmitte": {
        "MOTA": 0.5640138408304498,
        "MOTP": 0.6540957044559912,
        "IDF1": 0.6446194225721785,
        "IDP": 0.8197596795727636,
        "IDR": 0.5311418685121108,
        "IDTP": 614,
        "IDFP": 135,
        "IDFN": 542,
        "FP": 45,
        "FN": 452,
        "IDSW": 7,
        "Frag": 6,
        "MT": 5,
        "PT": 4,
        "ML": 1,
        "Recall": 0.6089965397923875,
        "Precision": 0.9399198931909212,
        "HOTA": 0.3978490169927877,
        "DetA": 0.3922675723693166,
        "AssA": 0.4088407518112996,
        "LocA": 0.737521177178062,
        "GT_IDs": 10,
        "Dets": 749,
        "GT_Dets": 1156,
    },
}

# The README table (rounded to 6 decimals; HOTA to 5).
README = {
    "TUD-Campus": {
        "MOTA": 0.526462,
        "MOTP": 0.722799,
        "IDF1": 0.557659,
        "IDP": 0.729730,
        "IDR": 0.451253,
        "FP": 13,
        "FN": 150,
        "IDSW": 7,
        "MT": 1,
        "PT": 6,
        "ML": 1,
        "HOTA": 0.39140,
    },
    "TUD-Stadtmitte": {
        "MOTA": 0.564014,
        "MOTP": 0.654096,
        "IDF1": 0.644619,
        "IDP": 0.819760,
        "IDR": 0.531142,
        "FP": 45,
        "FN": 452,
        "IDSW": 7,
        "MT": 5,
        "PT": 4,
        "ML": 1,
        "HOTA": 0.39785,
    },
}


@pytest.fixture(scope="module", params=sorted(TRACKEVAL))
def scored(request: pytest.FixtureRequest, mot15: Path) -> tuple[str, dict[str, float]]:
    seq = mot15 / request.param
    gt = read_mot_file(seq / "gt" / "gt.txt")
    res = read_mot_file(seq / "ref" / "test.txt")
    return request.param, evaluate_sequence(gt, res)


def test_keys_exact(scored: tuple[str, dict[str, float]]) -> None:
    assert tuple(scored[1]) == METRIC_KEYS


def test_matches_trackeval(scored: tuple[str, dict[str, float]]) -> None:
    name, got = scored
    for key, want in TRACKEVAL[name].items():
        assert got[key] == pytest.approx(want, abs=1e-12), key


def test_matches_readme_table(scored: tuple[str, dict[str, float]]) -> None:
    name, got = scored
    for key, want in README[name].items():
        tol = 5e-6 if key == "HOTA" else 1e-6  # HOTA is printed with 5 decimals
        assert got[key] == pytest.approx(want, abs=tol), key


def test_chunked_pair_computation_gives_the_same(
    mot15: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import analysis.frames

    seq = mot15 / "TUD-Stadtmitte"
    gt = read_mot_file(seq / "gt" / "gt.txt")
    res = read_mot_file(seq / "ref" / "test.txt")
    monkeypatch.setattr(analysis.frames, "PAIR_CHUNK", 7)
    got = evaluate_sequence(gt, res)
    for key, want in TRACKEVAL["TUD-Stadtmitte"].items():
        assert got[key] == pytest.approx(want, abs=1e-12), key
