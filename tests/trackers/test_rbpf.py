"""The RBPF tracker: single-hypothesis reduction, synthetic accuracy, presets, gallery."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.evaluate import evaluate_sequence
from tests.trackers.synthetic_walkers import run_tracker, walkers_sequence
from trackers import Detections, make_tracker
from trackers.rbpf import RBPFTracker
from trackers.registry import available_trackers


def test_five_walkers_idf1() -> None:
    gt, frames = walkers_sequence(5, 120, np.random.default_rng(0))
    res = run_tracker(make_tracker("pos-ori", rng=np.random.default_rng(1)), frames)
    m = evaluate_sequence(gt, res)
    assert m["IDF1"] >= 0.95
    assert m["IDSW"] == 0


def test_one_particle_without_appearance_is_a_single_hypothesis_tracker() -> None:
    """With one particle nothing corrects the proposal's draws, so this uses the sharper
    Gaussian spatial score; the paper's softer ``exp(-β d_M)`` needs the particles (below)."""
    gt, frames = walkers_sequence(5, 120, np.random.default_rng(2))
    tracker = RBPFTracker(
        n_particles=1, use_appearance=False, spatial_score="gaussian", rng=np.random.default_rng(3)
    )
    res = []
    for f, dets in enumerate(frames, start=1):
        out = tracker.step(dets, 0.1)
        assert tracker.n_hypotheses == 1
        res += [[f, i, *b, 1, -1, -1, -1] for i, b in zip(out.track_ids, out.boxes, strict=True)]
    m = evaluate_sequence(gt, np.array(res))
    assert m["IDF1"] >= 0.95 and m["IDSW"] == 0
    # Reports start after min_hits = 3 consecutive hits; boxes close to the truth.
    assert m["MOTP"] > 0.9


def test_paper_spatial_score_with_particles_tracks_the_same_walkers() -> None:
    gt, frames = walkers_sequence(5, 120, np.random.default_rng(2))
    for seed in (3, 5):  # seed 5 fragments tracks at one particle with this score
        tracker = RBPFTracker(
            n_particles=20,
            use_appearance=False,
            spatial_score="paper",
            rng=np.random.default_rng(seed),
        )
        m = evaluate_sequence(gt, run_tracker(tracker, frames))
        assert m["IDF1"] >= 0.95 and m["IDSW"] == 0


def test_tentative_then_confirmed_then_dies_after_max_age() -> None:
    tracker = RBPFTracker(n_particles=4, min_hits=3, max_age=2, rng=np.random.default_rng(0))
    box = Detections(np.array([[100.0, 100.0, 40.0, 100.0]]), np.ones(1))
    empty = Detections.empty()
    shown = [len(tracker.step(d, 0.1)) for d in [box, box, box, box, empty, empty, empty, box]]
    # Confirmed at the 3rd hit; coasts unreported for 2 misses; dead after the 3rd miss, so
    # the last detection starts a new, unconfirmed track.
    assert shown == [0, 0, 1, 1, 0, 0, 0, 0]


def test_det_index_points_at_input_rows() -> None:
    tracker = make_tracker("pos-mean", {"min_hits": 1, "min_score": 0.5})
    boxes = np.array([[0.0, 0.0, 20.0, 50.0], [300.0, 0.0, 20.0, 50.0], [600, 0, 20, 50]])
    out = tracker.step(Detections(boxes, np.array([0.9, 0.1, 0.8])), 0.1)
    assert sorted(out.det_index.tolist()) == [0, 2]
    np.testing.assert_allclose(out.boxes[np.argsort(out.det_index)], boxes[[0, 2]])


def test_presets_registered_with_their_switches() -> None:
    names = set(available_trackers())
    assert {"rbpf", "reid-mean", "reid-ori", "pos-mean", "pos-ori"} <= names
    t = make_tracker("reid-ori")
    assert isinstance(t, RBPFTracker)
    assert not t.assoc.use_position and t.spec.kind == "orientation" and t.spec.slots == 6
    t = make_tracker("pos-mean", {"n_particles": 5})
    assert t.assoc.use_position and t.spec.kind == "mean" and t.n_particles == 5


def test_gallery_snapshot_of_confirmed_tracks() -> None:
    _, frames = walkers_sequence(3, 10, np.random.default_rng(4), p_detect=1.0)
    tracker = make_tracker("pos-ori", {"n_bins": 4}, rng=np.random.default_rng(0))
    for d in frames:
        out = tracker.step(d, 0.1)
    snap = tracker.gallery()
    assert snap.kind == "orientation"
    assert snap.bins.shape == (3, 4, 32) and snap.bins.dtype == np.float32
    assert sorted(snap.track_ids.tolist()) == sorted(out.track_ids.tolist())
    assert (snap.counts.sum(axis=1) >= 9).all() and (snap.last_frames == 10).all()


def test_bad_parameters_raise() -> None:
    with pytest.raises(ValueError, match="use_position"):
        RBPFTracker(use_position=False, use_appearance=False)
    with pytest.raises(ValueError, match="gallery"):
        RBPFTracker(gallery="median")
    with pytest.raises(TypeError):
        make_tracker("rbpf", {"n_partcles": 3})
    with pytest.raises(ValueError, match="dt"):
        RBPFTracker().step(Detections.empty(), 0.0)


def _crossing_walkers(n_frames: int, rng: np.random.Generator) -> list[Detections]:
    """Two walkers crossing each other (ambiguous associations, many hypotheses)."""
    frames = []
    for f in range(n_frames):
        x = np.array([100.0 + 6 * f, 400.0 - 6 * f, 250.0])
        boxes = np.c_[x, [300.0, 310.0, 600.0], [40.0] * 3, [100.0] * 3]
        keep = rng.random(3) < 0.9
        feats = np.eye(3, 8)[keep].astype(np.float32) + 0.05
        frames.append(
            Detections(
                boxes[keep] + rng.normal(0, 2, (keep.sum(), 4)), np.full(keep.sum(), 0.9), feats
            )
        )
    return frames


def test_pool_compaction_does_not_change_the_output(monkeypatch) -> None:
    import trackers.rbpf as rbpf_module
    from trackers.particles import ParticleTracks

    calls = []
    compact = ParticleTracks.compact
    monkeypatch.setattr(ParticleTracks, "compact", lambda s: calls.append(1) or compact(s))
    frames = _crossing_walkers(60, np.random.default_rng(5))
    outs = []
    for rows in (1, 10_000):  # compact whenever the pool doubled / never
        calls.clear()
        monkeypatch.setattr(rbpf_module, "_COMPACT_ROWS", rows)
        tracker = make_tracker("pos-mean", rng=np.random.default_rng(2))
        outs.append([tracker.step(d, 0.1) for d in frames])
        assert (len(calls) > 10) == (rows == 1)
    assert max(len(o) for o in outs[0]) == 3
    for a, b in zip(*outs, strict=True):
        np.testing.assert_array_equal(a.track_ids, b.track_ids)
        np.testing.assert_array_equal(a.boxes, b.boxes)
        np.testing.assert_array_equal(a.det_index, b.det_index)


def test_innovations_and_appearance_distances_match_direct_formulas(monkeypatch) -> None:
    from trackers import rbpf_model
    from trackers.gallery import GallerySpec, min_bin_distance
    from trackers.kalman import CV_H, cv_measurement_noise, kf_project, mahalanobis_sq
    from trackers.particles import TrackPool
    from trackers.rbpf_model import MotionModel, closest_bin_distance

    rng = np.random.default_rng(7)
    motion, spec = MotionModel(), GallerySpec(kind="orientation", n_bins=3)
    pool = TrackPool.empty(spec, 6)
    rows = slice(pool.reserve(4), pool.n)
    z0 = np.c_[rng.uniform(0, 500, (4, 2)), rng.uniform(20, 40, 4), rng.uniform(60, 120, 4)]
    pool.new_tracks(rows, *motion.initiate(z0), np.arange(4))
    for _ in range(3):
        motion.predict_inplace(pool.x[rows], pool.P[rows], 0.1)
        f = rng.normal(size=(4, 6)).astype(np.float32)
        pool.add_features(rows, f, np.array([0, 2, -1, 1]), spec)
    z = z0[[1, 3, 0]] + rng.normal(0, 5, (3, 4))
    d2, logdet = motion.innovations(pool, z)
    R = cv_measurement_noise(motion.meas_pos * pool.x[rows, 5], motion.meas_size * pool.x[rows, 5])
    z_pred, S = kf_project(pool.x[rows], pool.P[rows], CV_H, R)
    np.testing.assert_allclose(d2, mahalanobis_sq(z, z_pred, S), rtol=1e-10)
    np.testing.assert_allclose(logdet, np.linalg.slogdet(S)[1], rtol=1e-12)
    monkeypatch.setattr(rbpf_model, "_GATE_FIRST", 0)  # the gated path even for 4 x 3 pairs
    for gate in (0.5, 2.0, 8.0, 1e3):  # gated: the same bits inside the gate
        d2_g, logdet_g = motion.gated_innovations(pool, z, gate)
        inside = d2 <= gate**2
        np.testing.assert_array_equal(d2_g[inside], d2[inside])
        assert (d2_g[~inside] > gate**2).all()
        np.testing.assert_array_equal(logdet_g, logdet)
    feats = rng.normal(size=(3, 6)).astype(np.float32)
    pairs = rng.random((4, 3)) < 0.7
    dist = closest_bin_distance(pool, feats, pairs, 0.7)
    arrays = (pool.gal[rows, :-1], pool.gal_n[rows, :-1], pool.gal[rows, -1], pool.gal_n[rows, -1])
    ref = min_bin_distance(arrays, feats)
    np.testing.assert_allclose(dist[pairs], ref[pairs], rtol=1e-5)
    assert np.isinf(dist[~pairs]).all()
