"""Sensor registration: the relative-offset estimator, its use in the gate, its config."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from simnet.cli import main
from simnet.fusion.agent import FusionAgent
from simnet.fusion.config import FusionConfig
from simnet.fusion.positions import PositionParams, pack_states
from simnet.fusion.registration import (
    BiasModel,
    OffsetEstimate,
    Registration,
    RegistrationParams,
    density_mode,
    unique_near,
)
from simnet.network.base import Delivery
from trackers.ground_sort import CHI2_99_2DOF
from trackers.types import Detections, TrackFrame

MODEL = BiasModel(1.2, 60.0)


def _pairs(
    rng: np.random.Generator, offset: np.ndarray, n: int, var: float
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` measured offsets with isotropic noise ``var`` m² per axis, and their covariance."""
    R = np.broadcast_to(var * np.eye(2), (n, 2, 2)).copy()
    return offset + rng.normal(0.0, np.sqrt(var), (n, 2)), R


def test_converges_to_a_constant_offset_within_its_own_covariance() -> None:
    """40 batches of 5 pairs (R = 0.5 m² per axis) 1 s apart, constant offset (2.0, −1.5) m,
    bias time constant 1e6 s (so the offset is effectively constant). Over 50 seeds: every
    final error below 0.25 m, at least 95 % within the 99 % chi-square ellipse of the
    estimate's own covariance, and the mean squared Mahalanobis error near its expected 2."""
    truth = np.array([2.0, -1.5])
    slow = BiasModel(1.2, 1e6)
    params = RegistrationParams()
    d2 = []
    for seed in range(50):
        rng = np.random.default_rng(seed)
        est = OffsetEstimate(slow, slow)
        for k in range(40):
            est.predict(float(k))
            est.update(*_pairs(rng, truth, 5, 0.5), params)
        err = est.offset - truth
        assert np.hypot(*err) < 0.25
        d2.append(float(err @ np.linalg.solve(est.cov, err)))
    d2a = np.array(d2)
    assert (d2a <= CHI2_99_2DOF).mean() >= 0.95
    assert 1.2 < d2a.mean() < 3.0


def test_prior_and_gauss_markov_prediction() -> None:
    """The prior is the sum of both biases' variances; without measurements the estimate
    decays towards 0 with the bias time constant and its covariance returns to the prior."""
    est = OffsetEstimate(BiasModel(1.0, 50.0), BiasModel(2.0, 50.0))
    np.testing.assert_allclose(est.cov, 5.0 * np.eye(2))
    est.offset = np.array([4.0, 0.0])
    est.cov = 0.1 * np.eye(2)
    est.predict(0.0)
    est.predict(50.0)
    phi = np.exp(-1.0)
    np.testing.assert_allclose(est.offset, [4.0 * phi, 0.0])
    np.testing.assert_allclose(est.cov, (0.1 * phi**2 + 5.0 * (1 - phi**2)) * np.eye(2))


def test_tracks_a_slowly_drifting_offset() -> None:
    """The offset drifts by 0.022 m/s (2.2 m over 100 s, about what a 1.2 m, 60 s
    Gauss–Markov bias does); 5 pairs a second (R = 0.3 m² per axis). On each of 20 seeds,
    over the last 50 s: mean error below 0.3 m (the steady std is about 0.2 m per axis;
    the offset moves 1.1 m in that time) and mean squared Mahalanobis error between 0.8
    and 3 (the covariance stays honest while the offset moves)."""
    params = RegistrationParams()
    for seed in range(20):
        rng = np.random.default_rng(100 + seed)
        est = OffsetEstimate(MODEL, MODEL)
        errs, d2 = [], []
        for k in range(101):
            truth = np.array([-1.0 + 0.02 * k, 0.5 - 0.01 * k])
            est.predict(float(k))
            est.update(*_pairs(rng, truth, 5, 0.3), params)
            err = est.offset - truth
            errs.append(np.hypot(*err))
            d2.append(float(err @ np.linalg.solve(est.cov, err)))
        assert np.mean(errs[50:]) < 0.3
        assert 0.8 < np.mean(d2[50:]) < 3.0


def test_a_wrong_match_10_m_away_is_rejected_and_moves_nothing() -> None:
    rng = np.random.default_rng(7)
    truth = np.array([1.0, 1.0])
    est = OffsetEstimate(MODEL, MODEL)
    params = RegistrationParams()
    for k in range(20):
        est.predict(float(k))
        est.update(*_pairs(rng, truth, 5, 0.5), params)
    before = est.offset.copy(), est.cov.copy(), est.accepted
    z, R = _pairs(rng, truth, 1, 0.5)
    ok = est.update(z + np.array([10.0, 0.0]), R, params)
    assert not ok.any()
    np.testing.assert_array_equal(est.offset, before[0])
    np.testing.assert_array_equal(est.cov, before[1])
    assert est.accepted == before[2] and est.rejected == 1
    # mixed with good pairs: the good ones are used, the wrong one is not
    z, R = _pairs(rng, truth, 4, 0.5)
    z[2] += [0.0, -10.0]
    assert est.update(z, R, params).tolist() == [True, True, False, True]


def test_adaptive_scale_follows_the_innovations() -> None:
    """Pairs claim 4 m² per axis but scatter by 0.4 m² around the offset: the adaptive
    scale falls from 1 to about 0.1 (the clip), the plain one stays 1."""
    params = RegistrationParams(adapt=True, scale_min=0.05, memory=20.0)
    rng = np.random.default_rng(3)
    est = OffsetEstimate(MODEL, MODEL)
    plain = OffsetEstimate(MODEL, MODEL)
    for k in range(60):
        z, _ = _pairs(rng, np.array([0.5, 0.5]), 5, 0.4)
        R = np.broadcast_to(4.0 * np.eye(2), (5, 2, 2)).copy()
        for e, p in ((est, params), (plain, RegistrationParams())):
            e.predict(float(k))
            e.update(z, R, p)
    assert plain.scale == 1.0
    assert 0.05 <= est.scale < 0.2


def test_consensus_finds_the_offset_among_all_pairs_without_association() -> None:
    """Two cameras see the same 8 people, the second 3 m east and 2 m south (plus 0.3 m
    noise): of the 64 differences of all pairs, 8 are the offset and 56 are spread over
    tens of metres. Over 5 snapshots the mode is within 0.2 m of the offset; of the last
    snapshot's pairs only true ones are picked, at least 5 of the 8 (a true pair that has
    a wrong one within 2 m in its row or column is left out)."""
    rng = np.random.default_rng(11)
    offset = np.array([3.0, -2.0])
    est = OffsetEstimate(MODEL, MODEL)
    params = RegistrationParams(max_offset=30.0)
    for k in range(5):
        people = rng.uniform(0, 20, (8, 2))
        xa = people + rng.normal(0, 0.3, (8, 2))
        xb = people + offset + rng.normal(0, 0.3, (8, 2))
        r, c = (g.ravel() for g in np.meshgrid(np.arange(8), np.arange(8), indexing="ij"))
        mode = est.consensus(float(k), xb[c] - xa[r], params)
    assert mode is not None and np.hypot(*(mode - offset)) < 0.2
    picked = unique_near(xb[c] - xa[r], r, c, mode, 2.0)
    assert (r[picked] == c[picked]).all()  # only true pairs (ambiguous rows are left out)
    assert picked.sum() >= 5


def test_density_mode_and_unique_near_on_hand_built_points() -> None:
    pts = np.array([[0.0, 0.0], [0.1, 0.0], [-0.1, 0.0], [5.0, 5.0]])
    np.testing.assert_allclose(density_mode(pts, pts, 0.5), [0.0, 0.0], atol=1e-6)
    z = np.array([[0.0, 0.0], [0.5, 0.0], [3.0, 0.0], [0.2, 0.1]])
    r, c = np.array([0, 0, 1, 2]), np.array([0, 1, 1, 2])
    # row 0 has two pairs near the mode: neither is unique; (1, 1) is far; (2, 2) is kept
    assert unique_near(z, r, c, np.zeros(2), 1.0).tolist() == [False, False, False, True]


def _rows(xy: list[list[float]], var: float) -> np.ndarray:
    x = np.zeros((len(xy), 4))
    x[:, :2] = xy
    P = np.broadcast_to(np.eye(4) * var, (len(xy), 4, 4)).copy()
    return pack_states(x, P)


def test_unregistered_rows_pass_unchanged_and_registered_rows_are_shifted() -> None:
    reg = Registration(RegistrationParams(min_pairs=3), MODEL, {1: MODEL})
    own, remote = _rows([[10.0, 5.0]], 1.0), _rows([[7.0, 5.0]], 1.0)
    a, b = reg.apply(1, 0.0, own, remote)
    assert a is own and b is remote  # no pairs yet
    assert reg.apply(2, 0.0, own, remote)[1] is remote  # a sender without a model
    times = np.zeros(3)
    own3, remote3 = _rows([[10.0, 5.0]] * 3, 1.0), _rows([[7.0, 5.0]] * 3, 1.0)
    assert reg.update(1, 0.0, (own3, times), (remote3, times), PositionParams()) == 3
    est = reg.estimates[1]
    a, b = reg.apply(1, 0.0, own, remote)
    np.testing.assert_allclose(b[0, :2], [7.0, 5.0] - est.offset)
    np.testing.assert_allclose(
        b[0, [4, 5, 6]], [1.0 + est.cov[0, 0], est.cov[0, 1], 1.0 + est.cov[1, 1]]
    )
    np.testing.assert_array_equal(a, own)


class _Net:
    def __init__(self) -> None:
        self.sent: list[tuple[str, bytes, str]] = []

    def send(self, src: str, payload: bytes, kind: str) -> None:
        self.sent.append((src, payload, kind))


def _agent(index: int, states: dict[int, list[float]], net: _Net, register: bool) -> FusionAgent:
    reg = {"enabled": register, "bias_sigma": 1.5, "adapt": True, "memory": 10.0}
    cfg = FusionConfig(
        policy="mean",
        period_frames=1,
        min_track_features=1,
        position_gating=True,
        registration=reg,  # type: ignore[arg-type]
    )
    agent = FusionAgent(index, f"n{index}", cfg, net, np.random.default_rng(index))  # type: ignore[arg-type]

    def ground() -> tuple[np.ndarray, np.ndarray]:
        ids = np.array(sorted(states))
        return ids, _rows([states[i] for i in ids], 0.5)

    agent.ground_fn = ground
    return agent


def _see(agent: FusionAgent, frame: int, t: float, ids: list[int], feats: np.ndarray) -> None:
    k = len(ids)
    dets = Detections(np.tile([100.0, 100, 20, 50], (k, 1)), np.ones(k), feats[:k])
    agent.observe(frame, t, TrackFrame(np.array(ids), dets.boxes, np.arange(k)), dets)


def _two_cameras(register: bool) -> FusionAgent:
    """Cameras A and B see the same people, A 1.5 m east of the truth, B 1.5 m west
    (opposite biases: the same person 3 m apart, d² = 9 / (0.5 + 0.5) = 9 < 9.21). For 12 s
    three people are united by appearance; then the gate is tightened to 4 and a fourth
    person appears. Returns A."""
    rng = np.random.default_rng(5)
    feats = rng.normal(size=(4, 16)).astype(np.float32)
    feats /= np.linalg.norm(feats, axis=1, keepdims=True)
    truth = {1: [5.0, 5.0], 2: [15.0, 8.0], 3: [25.0, 3.0], 4: [12.0, 20.0]}
    sa: dict[int, list[float]] = {}
    sb: dict[int, list[float]] = {}
    net = _Net()
    a, b = _agent(0, sa, net, register), _agent(1, sb, net, register)
    for frame in range(1, 20):
        t = float(frame)
        ids = [1, 2, 3] if frame < 13 else [1, 2, 3, 4]
        if frame == 13:
            a.positions = replace(a.positions, gate=4.0)
        for i in ids:
            sa[i] = [truth[i][0] + 1.5, truth[i][1]]
            sb[i] = [truth[i][0] - 1.5, truth[i][1]]
        _see(a, frame, t, ids, feats)
        _see(b, frame, t, ids, feats)
        b.tick(frame, t)
        for src, payload, kind in [m for m in net.sent if m[0] == "n1"]:
            a.receive(Delivery(0, src, "n0", kind, payload, t, t + 0.05, 1))
        net.sent.clear()
        a.tick(frame, t)
    return a


def test_registration_lets_the_same_person_pass_a_tight_gate() -> None:
    plain, registered = _two_cameras(False), _two_cameras(True)
    for a in (plain, registered):  # united by appearance while the gate was wide
        assert all(a.labels.find((0, i)) == a.labels.find((1, i)) for i in (1, 2, 3))
    assert plain.labels.find((0, 4)) != plain.labels.find((1, 4))  # 3 m apart: d² 9 > 4
    assert registered.labels.find((0, 4)) == registered.labels.find((1, 4))
    est = registered.registration_summary()["1"]
    assert est["offset_x"] == pytest.approx(-3.0, abs=0.1)
    assert est["offset_y"] == pytest.approx(0.0, abs=0.1)
    assert plain.registration_summary() == {}


BASE = """name: bad
duration: 10
sensors:
  - id: a
  - id: b
fusion:
  registration:
"""


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        (
            "    bias_sigma: -1\n",
            "bad.yaml:8: fusion.registration.bias_sigma: must be greater than or equal to 0 "
            "(got -1)",
        ),
        ("    gate: 0\n", "bad.yaml:8: fusion.registration.gate: must be greater than 0 (got 0)"),
        (
            "    scale_min: 2\n",
            "bad.yaml:8: fusion.registration.scale_min: must be less than or equal to 1 (got 2)",
        ),
        (
            "    enable: true\n",
            "bad.yaml:8: fusion.registration.enable: unknown key (did you mean 'enabled'?)",
        ),
    ],
)
def test_bad_registration_config_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body: str, expected: str
) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(BASE + body)
    rc = main(["run", str(f), "--out", str(tmp_path / "out"), "--quiet"])
    assert rc == 2
    assert capsys.readouterr().err.strip() == expected
    assert not (tmp_path / "out").exists()


def test_a_run_with_registration_reports_each_receivers_estimates(tmp_path: Path) -> None:
    """Two drones (default pose error: 1.2 m bias per axis each) over 8 walkers, positions
    only, 6 s: every receiver reports its estimate of the other; it used pairs, and its
    std is below the prior's (1.2 √2 m per axis)."""
    from tests.ground.test_ground_run import _run, _scenario

    data = _scenario(moving=True, policy="positions")
    data["fusion"]["overlap_s"] = 1.5  # above the batch period (5 frames at 5 fps)
    data["fusion"]["registration"] = {"enabled": True, "min_pairs": 2}
    metrics, _ = _run(tmp_path, data)
    reg = metrics["network"]["registration"]
    assert set(reg) == {"d0", "d1"}
    assert set(reg["d0"]) == {"1"} and set(reg["d1"]) == {"0"}
    for node in reg.values():
        (est,) = node.values()
        assert est["accepted"] > 0
        assert est["std_x"] < 1.2 * np.sqrt(2) and est["std_y"] < 1.2 * np.sqrt(2)
        assert np.isfinite([est["offset_x"], est["offset_y"]]).all()
