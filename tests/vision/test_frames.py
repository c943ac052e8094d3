"""Reading frames: image folders and videos, 1-based frames, errors naming the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simnet.errors import InputError


def _write_folder(cv2, folder: Path, n: int) -> None:
    folder.mkdir(parents=True)
    for k in range(1, n + 1):
        img = np.full((8, 12, 3), 10 * k, np.uint8)
        cv2.imwrite(str(folder / f"{k:06d}.png"), img)


def test_image_folder_frame_k_is_image_k(tmp_path: Path, cv2_mod) -> None:
    from simnet.vision.frames import open_frames

    seq = tmp_path / "SEQ"
    _write_folder(cv2_mod, seq / "img1", 4)
    (seq / "seqinfo.ini").write_text("[Sequence]\nimDir=img1\nimExt=.png\nseqLength=4\n")
    frames = open_frames(seq)
    assert frames.n_frames == 4
    assert [int(img[0, 0, 0]) for _, img in frames.iter_frames([3, 1, 3])] == [10, 30]
    with pytest.raises(InputError, match=r"000005\.png: no image for frame 5"):
        frames.read(5)


def test_video_random_access_matches_sequential(mot15_dir: Path, cv2_mod) -> None:
    from simnet.vision.frames import open_frames

    frames = open_frames(mot15_dir / "TUD-Campus")
    assert frames.n_frames == 71
    first_pass = {k: img for k, img in frames.iter_frames([2, 5, 71])}
    assert np.array_equal(frames.read(5), first_pass[5])  # a backwards request reopens
    assert np.array_equal(frames.read(2), first_pass[2])
    assert not np.array_equal(first_pass[2], first_pass[5])
    assert first_pass[71].shape == (480, 640, 3)
    with pytest.raises(InputError, match=r"TUD-Campus\.mp4: the video ends before frame 72"):
        frames.read(72)


def test_missing_sequence_names_what_was_searched(tmp_path: Path, cv2_mod) -> None:
    from simnet.vision.frames import open_frames

    (tmp_path / "EMPTY").mkdir()
    with pytest.raises(InputError, match=r"EMPTY: no images found: looked for img1/\*\.jpg"):
        open_frames(tmp_path / "EMPTY")
