"""Virtual cameras from one real view: region split of TUD-Stadtmitte, time windows."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simnet.datasets.mot import load_mot_sequence
from simnet.datasets.tables import BoxTable, Sequence
from simnet.datasets.virtual import (
    crop_table,
    inside_fraction,
    region_members,
    split_regions,
    virtual_camera,
)


def test_split_regions_sizes_and_overlap() -> None:
    r = split_regions(640, 480, 3, 0.0)
    np.testing.assert_allclose(
        r, [(0, 0, 640 / 3, 480), (640 / 3, 0, 1280 / 3, 480), (1280 / 3, 0, 640, 480)]
    )
    r = split_regions(600, 400, 3, 0.5)  # size s: 3s - 2 * 0.5s = 600 -> s = 300
    np.testing.assert_allclose(r, [(0, 0, 300, 400), (150, 0, 450, 400), (300, 0, 600, 400)])
    r = split_regions(600, 400, 2, 0.2, axis="y")
    np.testing.assert_allclose(r[1], (0, 400 - 400 / 1.8, 600, 400))


def test_membership_rule() -> None:
    regions = split_regions(300, 100, 3)
    boxes = np.array(
        [
            [10.0, 0.0, 50.0, 50.0],  # inside region 0
            [80.0, 0.0, 40.0, 50.0],  # half in 0, half in 1
            [60.0, 0.0, 180.0, 50.0],  # 40/180, 100/180, 40/180: only 1 reaches 0.5
            [90.0, 0.0, 120.0, 50.0],  # 10/120, 100/120, 10/120
            [-50.0, 0.0, 80.0, 50.0],  # 30 px in the image, all in region 0
        ]
    )
    m = region_members(boxes, regions, (300, 100), min_inside=0.5)
    expected = [[1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 1, 0], [1, 0, 0]]
    np.testing.assert_array_equal(m, np.array(expected, bool))
    m = region_members(boxes, regions, (300, 100), min_inside=0.9)
    assert m.any(axis=1).all()  # the "most of it" rule: every box lands somewhere
    assert inside_fraction(boxes[4:], regions[0], (300, 100))[0] == pytest.approx(1.0)


def test_crop_shifts_and_clips() -> None:
    table = BoxTable.build(
        np.array([1, 1]),
        np.array([[80.0, 5.0, 40.0, 50.0], [150.0, 5, 20, 20]]),
        ids=np.array([3, 4]),
    )
    regions = split_regions(300, 100, 3)
    out = crop_table(table, regions[1], (300, 100), regions)
    assert out.ids.tolist() == [3, 4]
    np.testing.assert_allclose(out.boxes, [[0.0, 5, 20, 50], [50.0, 5, 20, 20]])
    np.testing.assert_allclose(out.visibility, [0.5, 1.0])


def test_tud_stadtmitte_split_into_three_cameras(mot15: Path) -> None:
    seq = load_mot_sequence(mot15 / "TUD-Stadtmitte")
    regions = split_regions(seq.width, seq.height, 3, overlap=0.1)
    cams = [virtual_camera(seq, f"v{k}", r, regions) for k, r in enumerate(regions)]
    seen: dict[tuple[int, int], int] = {}
    for cam, (x0, _, x1, _) in zip(cams, regions, strict=True):
        assert cam.width == round(x1 - x0) and cam.n_frames == seq.n_frames
        g = cam.gt
        assert (g.boxes[:, 0] >= 0).all() and (
            g.boxes[:, 0] + g.boxes[:, 2] <= x1 - x0 + 1e-9
        ).all()
        for f, i, b in zip(g.frame, g.ids, g.boxes, strict=True):
            key = (int(f), int(i))
            seen[key] = seen.get(key, 0) + 1
            orig = seq.gt.boxes[seq.gt.at(int(f))][seq.gt.ids[seq.gt.at(int(f))] == i][0]
            # the virtual box is the original clipped to the region, in region coordinates
            assert b[0] + x0 == pytest.approx(max(orig[0], x0))
            assert b[0] + b[2] + x0 == pytest.approx(min(orig[0] + orig[2], x1))
    truth = {(int(f), int(i)) for f, i in zip(seq.gt.frame, seq.gt.ids, strict=True)}
    assert set(seen) == truth  # every ground-truth box lands in >= 1 camera, ids stay global
    assert sum(v > 1 for v in seen.values()) > 0  # the overlap puts some boxes in two cameras
    assert len(cams[0].gt.identities) < len(seq.gt.identities)
    assert cams[0].det is not None and 0 < len(cams[0].det) < len(seq.det)  # type: ignore[arg-type]


def test_time_window() -> None:
    gt = BoxTable.build(np.arange(1, 11), np.tile([0.0, 0, 10, 20], (10, 1)), ids=np.ones(10))
    seq = Sequence("s", 5.0, 10, 100, 100, gt)
    w = virtual_camera(seq, "late", frames=(4, 20))
    assert w.n_frames == 7 and w.gt.frame.tolist() == list(range(1, 8))
    assert w.time_offset == pytest.approx(0.6)
    assert w.frame_time(1) == pytest.approx(seq.frame_time(4))
    with pytest.raises(ValueError, match="outside"):
        virtual_camera(seq, "x", frames=(11, 12))
