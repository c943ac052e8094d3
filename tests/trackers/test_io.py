"""Reading MOTChallenge detection files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from trackers.io import DetectionFileError, read_detections


def test_frames_in_order_with_empty_ones(tmp_path: Path) -> None:
    path = tmp_path / "det.txt"
    path.write_text("3,-1,1,2,3,4,0.9,-1,-1,-1\n1,-1,5,6,7,8,0.5,-1,-1,-1\n\n1,-1,0,0,1,1,0.1\n")
    frames = list(read_detections(path, last_frame=4))
    assert [f for f, _ in frames] == [1, 2, 3, 4]
    assert [len(d) for _, d in frames] == [2, 0, 1, 0]
    np.testing.assert_array_equal(frames[2][1].boxes, [[1, 2, 3, 4]])
    np.testing.assert_array_equal(frames[0][1].scores, [0.5, 0.1])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1,-1,1,2,3\n", "det.txt:1: expected >= 7 fields"),
        ("1,-1,1,2,3,4,0.9\n2,-1,1,x,3,4,0.9\n", "det.txt:2: bb_top: not a number"),
        ("0,-1,1,2,3,4,0.9\n", "det.txt:1: frame"),
        ("1,-1,1,2,-3,4,0.9\n", "det.txt:1: bb_width/bb_height"),
        ("1,-1,1,2,3,4,nan\n", "det.txt:1: conf: not finite"),
    ],
)
def test_errors_name_file_line_and_field(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "det.txt"
    path.write_text(text)
    with pytest.raises(DetectionFileError, match=message):
        list(read_detections(path))
