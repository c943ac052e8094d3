"""Association sampling: exclusivity, exact proposal probabilities, resampling."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from trackers import draws
from trackers.draws import shared_holders
from trackers.proposal import (
    branch,
    effective_sample_size,
    normalized_weights,
    option_slots,
    sample_assignments,
    systematic_resample,
)


def _sequential_probability(logits, birth, order, assign) -> float:
    """Reference: probability of ``assign`` under sequential sampling, by hand."""
    taken: set[int] = set()
    prob = 1.0
    for j in order:
        options = [
            t for t in range(logits.shape[0]) if np.isfinite(logits[t, j]) and t not in taken
        ]
        w = {t: np.exp(logits[t, j]) for t in options}
        w[-1] = np.exp(birth[j])
        prob *= w[assign[j]] / sum(w.values())
        if assign[j] >= 0:
            taken.add(assign[j])
    return prob


def test_log_q_is_exact_and_frequencies_match() -> None:
    # 2 tracks, 2 detections competing for track 0 (coupled), plus one isolated detection.
    logits = np.array([[0.5, 1.0, -np.inf], [-np.inf, 0.2, -np.inf], [-np.inf, -np.inf, 0.3]])
    birth = np.array([0.0, -0.5, 0.1])
    order = np.array([1, 0, 2])
    n = 40000
    assign, log_q = sample_assignments(
        logits[None], birth[None], order, np.random.default_rng(0), rows=np.zeros(n, np.int64)
    )
    counts: dict[tuple[int, ...], int] = {}
    for row, lq in zip(assign[:200], log_q[:200], strict=True):
        ref = _sequential_probability(logits, birth, order, row)
        assert np.isclose(np.exp(lq), ref)
    for row in map(tuple, assign.tolist()):
        counts[row] = counts.get(row, 0) + 1
    total = 0.0
    for row, c in counts.items():
        p = _sequential_probability(logits, birth, order, np.array(row))
        total += p
        # Binomial standard error; 5 sigma tolerance.
        assert abs(c / n - p) < 5 * np.sqrt(p * (1 - p) / n) + 1e-4
    assert total > 0.999  # every likely association was drawn


@settings(max_examples=40, deadline=None)
@given(
    n_t=st.integers(0, 5),
    n_d=st.integers(0, 6),
    seed=st.integers(0, 2**31 - 1),
)
def test_assignments_are_exclusive_and_respect_impossible_pairs(n_t, n_d, seed) -> None:
    rng = np.random.default_rng(seed)
    logits = rng.normal(size=(3, n_t, n_d))
    logits[rng.random(logits.shape) < 0.4] = -np.inf
    birth = rng.normal(size=(3, n_d))
    rows = rng.integers(0, 3, 7)
    assign, log_q = sample_assignments(logits, birth, rng.permutation(n_d), rng, rows=rows)
    assert assign.shape == (7, n_d) and np.all(log_q <= 1e-12)
    for p in range(7):
        tracks = assign[p][assign[p] >= 0]
        assert len(tracks) == len(set(tracks.tolist()))
        for j, t in enumerate(assign[p]):
            if t >= 0:
                assert np.isfinite(logits[rows[p], t, j])


def test_systematic_resampling_counts() -> None:
    w = np.array([0.5, 0.25, 0.125, 0.125])
    idx = systematic_resample(w, np.random.default_rng(0))
    counts = np.bincount(idx, minlength=4)
    # Systematic resampling keeps each count within 1 of n·w.
    assert np.all(np.abs(counts - 4 * w) < 1.0 + 1e-9)
    assert effective_sample_size(np.full(4, 0.25)) == 4.0
    np.testing.assert_allclose(normalized_weights(np.log(w) + 100.0), w)


def test_branch_groups_equal_choices() -> None:
    rows = np.array([0, 0, 1, 0, 1])
    assign = np.array([[1, -1], [1, -1], [1, -1], [0, -1], [1, -1]])
    parent, new_rows, new_assign = branch(rows, assign)
    assert len(parent) == 3
    assert new_rows[0] == new_rows[1] and new_rows[2] == new_rows[4]
    assert len({new_rows[0], new_rows[2], new_rows[3]}) == 3
    for p in range(5):
        assert parent[new_rows[p]] == rows[p]
        np.testing.assert_array_equal(new_assign[new_rows[p]], assign[p])
    assert all(isinstance(v, int) for v in itertools.chain(new_rows.tolist()))


def test_branch_numbers_hypotheses_by_first_particle_at_any_size() -> None:
    """200 detections over 400 slots (the crowded scenes of 200 walkers; the integer keys
    used before overflowed there): hypotheses in order of their first particle, each
    particle's the one with its (hypothesis, choices)."""
    rng = np.random.default_rng(5)
    base = rng.integers(-1, 400, (4, 200))
    pick = rng.integers(0, 4, 20)
    rows = rng.integers(0, 3, 20)
    assign = base[pick]
    parent, new_rows, new_assign = branch(rows, assign)
    seen: dict[tuple[int, ...], int] = {}
    for p in range(20):
        seen.setdefault((int(rows[p]), *assign[p].tolist()), len(seen))
    expected = [seen[(int(rows[p]), *assign[p].tolist())] for p in range(20)]
    assert new_rows.tolist() == expected
    assert len(parent) == len(new_assign) == len(seen)
    for p in range(20):
        assert parent[new_rows[p]] == rows[p]
        np.testing.assert_array_equal(new_assign[new_rows[p]], assign[p])


def _reference_draws(logits, birth, order, rows, u) -> np.ndarray:
    """Sequential inverse-CDF draws, one particle and one detection at a time.

    ``u[i, p]`` is particle ``p``'s uniform for detection ``order[i]``; the options of a
    detection are its finite, not yet taken tracks in ascending order, then the birth.
    """
    n_p, n_d = len(rows), logits.shape[2]
    assign = np.full((n_p, n_d), -1)
    for p in range(n_p):
        taken: set[int] = set()
        for i, j in enumerate(order):
            opts = [t for t in range(logits.shape[1]) if np.isfinite(logits[rows[p], t, j])]
            opts = [t for t in opts if t not in taken] + [-1]
            lg = np.array([logits[rows[p], t, j] if t >= 0 else birth[rows[p], j] for t in opts])
            cdf = np.cumsum(np.exp(lg - lg.max()))
            k = int(np.argmax(cdf >= u[i, p] * cdf[-1]))
            assign[p, j] = opts[k]
            if opts[k] >= 0:
                taken.add(opts[k])
    return assign


@settings(max_examples=30, deadline=None)
@given(n_t=st.integers(0, 6), n_d=st.integers(0, 7), seed=st.integers(0, 2**31 - 1))
def test_draws_equal_one_at_a_time_sequential_sampling(n_t, n_d, seed) -> None:
    rng = np.random.default_rng(seed)
    logits = rng.normal(size=(3, n_t, n_d)) * 2
    logits[rng.random(logits.shape) < 0.5] = -np.inf
    birth = rng.normal(size=(3, n_d))
    rows = rng.integers(0, 3, 9)
    order = rng.permutation(n_d)
    assign, log_q = sample_assignments(logits, birth, order, np.random.default_rng(seed), rows)
    u = np.random.default_rng(seed).random((n_d, 9))  # the uniforms the sampler drew
    np.testing.assert_array_equal(assign, _reference_draws(logits, birth, order, rows, u))
    for p in range(9):
        ref = _sequential_probability(logits[rows[p]], birth[rows[p]], order, assign[p])
        assert np.isclose(np.exp(log_q[p]), ref, rtol=1e-9)


@pytest.mark.parametrize("sequential", [0, 10**9])
def test_redraws_in_rounds_and_one_at_a_time_agree(monkeypatch, sequential) -> None:
    """Both redraw paths (all positions at once in rounds, or one position at a time)
    against the reference, on scenes with chains of shared candidates."""
    monkeypatch.setattr(draws, "_SEQUENTIAL", sequential)
    rng = np.random.default_rng(3)
    for _ in range(60):
        n_t, n_d = (int(v) for v in rng.integers(1, [9, 12]))
        logits = rng.normal(size=(4, n_t, n_d)) * 2
        logits[rng.random(logits.shape) < rng.uniform(0.3, 0.8)] = -np.inf
        birth = rng.normal(size=(4, n_d))
        rows = rng.integers(0, 4, 12)
        order = rng.permutation(n_d)
        seed = int(rng.integers(2**31))
        assign, _ = sample_assignments(logits, birth, order, np.random.default_rng(seed), rows)
        u = np.random.default_rng(seed).random((n_d, 12))
        np.testing.assert_array_equal(assign, _reference_draws(logits, birth, order, rows, u))


def test_redraw_rounds_follow_a_cascade(monkeypatch) -> None:
    """Detection i may take track i - 1 (strongly preferred) or track i; detection 0 only
    track 0. Drawn at once, every detection takes track i - 1; sequentially, each one finds
    it taken and takes track i. Each round settles one more detection, so the rounds run
    down the whole chain, and the result is the sequential one: detection i on track i,
    each time against the birth alone."""
    monkeypatch.setattr(draws, "_SEQUENTIAL", 0)
    n = 8
    logits = np.full((1, n, n), -np.inf)
    for i in range(n):
        logits[0, i, i] = 0.0
        if i:
            logits[0, i - 1, i] = 30.0
    birth = np.full((1, n), -30.0)
    calls = []
    real_draw = draws.draw
    monkeypatch.setattr(draws, "draw", lambda lg, u: calls.append(lg.shape[1]) or real_draw(lg, u))
    assign, log_q = sample_assignments(logits, birth, np.arange(n), np.random.default_rng(1))
    assert assign.tolist() == [list(range(n))]
    assert len(calls) == n - 1  # rounds 1 .. n - 1 redraw, the last one only checks
    lone = -np.log1p(np.exp(-30.0))  # track i against the birth, track i - 1 taken
    assert log_q[0] == pytest.approx(n * lone, rel=1e-9)


def test_shared_holders_against_the_definition() -> None:
    """Every (position, column) offering a slot another position offers, by slot then
    position, with the index of the first holder of its slot."""
    rng = np.random.default_rng(12)
    for _ in range(300):
        n_t, n_d = (int(v) for v in rng.integers(1, [7, 9]))
        cand = rng.random((n_t, n_d)) < rng.uniform(0.05, 0.7)
        slot = option_slots(cand, n_t)
        expected = []
        for t in range(n_t):
            held = [(i, c) for i in range(n_d) for c in range(slot.shape[1]) if slot[i, c] == t]
            if len(held) > 1:
                start = len(expected)
                expected += [(i, c, start) for i, c in held]
        pos, col, start = shared_holders(slot, n_t)
        assert list(zip(pos.tolist(), col.tolist(), start.tolist(), strict=True)) == expected


class _ZeroUniforms:
    """A stand-in generator whose uniforms are all exactly 0."""

    def random(self, shape):
        return np.zeros(shape)


def test_zero_uniform_never_draws_an_impossible_option() -> None:
    # With u = 0 the inverse CDF lands on the first option, which may be impossible for the
    # particle (another hypothesis's candidate) or taken: a birth is drawn instead.
    rng = np.random.default_rng(4)
    logits = rng.normal(size=(3, 4, 5))
    logits[rng.random(logits.shape) < 0.5] = -np.inf
    rows = np.array([0, 1, 2, 0, 1])
    assign, log_q = sample_assignments(
        logits, rng.normal(size=(3, 5)), rng.permutation(5), _ZeroUniforms(), rows=rows
    )
    assert np.isfinite(log_q).all()
    for p in range(5):
        tracks = assign[p][assign[p] >= 0]
        assert len(tracks) == len(set(tracks.tolist()))
        for j, t in enumerate(assign[p]):
            assert t < 0 or np.isfinite(logits[rows[p], t, j])


def test_option_slots_layout() -> None:
    cand = np.array([[True, False, True], [False, False, True], [True, False, False]])
    slot = option_slots(cand, 3)
    assert slot.tolist() == [[0, 2, -1], [3, 3, -1], [0, 1, -1]]
