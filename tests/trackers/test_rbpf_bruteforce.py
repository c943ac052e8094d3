"""RBPF proposal, importance weights and association posterior against brute-force enumeration.

Two tracks, three detections (two near the tracks, one between them so it is a candidate of
both): every exclusive association (each detection to a free track or a birth) is listed by
hand, its proposal probability ``q`` (sequential softmax over the options still free, in the
tracker's draw order) and target ``p`` (association factors times ``1 - p_D`` per missed
track) are computed directly from the tracker's scores, and compared with what the sampler
draws: log q and log p of every particle exactly, the frequencies of the draws against q,
and the self-normalised importance-weighted frequencies against the posterior ``p / Σ p``.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from trackers import Detections
from trackers.geometry import ltwh_to_cxcywh
from trackers.proposal import sample_options
from trackers.rbpf import RBPFTracker

N_DRAWS = 40_000


def _setup(form: str) -> tuple[RBPFTracker, object, int]:
    tracker = RBPFTracker(
        n_particles=1,
        use_appearance=False,
        spatial_score=form,
        p_detect=0.8,
        gate=12.0,
        beta=0.3,
        birth_distance=4.5,
        meas_pos=0.3,
        birth_prior=2.0,
        rng=np.random.default_rng(4),
    )
    first = Detections(
        np.array([[100.0, 100.0, 40.0, 100.0], [150.0, 100.0, 40.0, 100.0]]), np.ones(2)
    )
    tracker.step(first, 0.1)  # two births
    dets = Detections(
        np.array(
            [[102.0, 101.0, 40.0, 100.0], [125.0, 100.0, 40.0, 100.0], [149.0, 99.0, 40, 100]]
        ),
        np.array([0.9, 0.7, 0.8]),
    )
    z = ltwh_to_cxcywh(dets.boxes)
    pool = tracker._state.pool
    n = pool.n
    tracker.motion.predict_inplace(pool.x[:n], pool.P[:n], 0.1)
    pool.since[:n] += 1
    order = (-dets.scores).argsort(kind="stable")
    scores = tracker.assoc.scores(tracker._state, z, None, tracker.motion, order)
    n_alive = int(np.add.reduce(tracker._state.ref[0] >= 0))
    return tracker, scores, n_alive


def _enumerate(
    scores: object, n_alive: int, log_miss: float
) -> dict[tuple[int, ...], tuple[float, float]]:
    """Every exclusive choice of options (one per draw position): (log q, log p)."""
    opts = scores.options
    n_opt, n_d, _ = opts.logit.shape
    n_t = opts.possible.shape[1]
    out = {}
    for picks in itertools.product(range(n_opt), repeat=n_d):
        taken: set[int] = set()
        log_q = log_p = 0.0
        ok = True
        for i, k in enumerate(picks):
            slot = int(opts.slot[i, k])
            free = [
                kk
                for kk in range(n_opt)
                if np.isfinite(opts.logit[kk, i, 0])
                and opts.slot[i, kk] != n_t
                and int(opts.slot[i, kk]) not in taken
            ]
            if k not in free:
                ok = False
                break
            lg = opts.logit[free, i, 0]
            log_q += float(opts.logit[k, i, 0] - np.log(np.sum(np.exp(lg))))
            log_p += float(scores.loglik[k, i, 0])
            if slot >= 0:
                taken.add(slot)
        if ok:
            log_p += (n_alive - len(taken)) * log_miss
            out[picks] = (log_q, log_p)
    return out


@pytest.mark.parametrize("form", ["paper", "gaussian"])
def test_weights_and_posterior_match_enumeration(form: str) -> None:
    tracker, scores, n_alive = _setup(form)
    assert n_alive == 2 and scores.options.logit.shape[1] == 3
    table = _enumerate(scores, n_alive, float(tracker._log_miss))
    assert len(table) >= 10  # the middle detection competes for both tracks
    q = np.array([np.exp(v[0]) for v in table.values()])
    np.testing.assert_allclose(q.sum(), 1.0, atol=1e-12)  # a proper proposal
    post = np.array([np.exp(v[1]) for v in table.values()])
    post /= post.sum()

    tracker._hyp = np.zeros(N_DRAWS, np.int64)
    _, log_q, pick = sample_options(scores.options, np.random.default_rng(9), rows=tracker._hyp)
    log_p = tracker._log_target(pick, scores)
    keys = list(table)
    index = {k: i for i, k in enumerate(keys)}
    drawn = np.array([index[tuple(p)] for p in pick.T.tolist()])
    # exact per-particle proposal and target probabilities
    np.testing.assert_allclose(log_q, [table[keys[d]][0] for d in drawn], rtol=0, atol=1e-9)
    np.testing.assert_allclose(log_p, [table[keys[d]][1] for d in drawn], rtol=0, atol=1e-9)
    # draws follow q: every frequency within 4.5 binomial standard errors
    freq = np.bincount(drawn, minlength=len(keys)) / N_DRAWS
    se = np.sqrt(q * (1 - q) / N_DRAWS)
    assert np.all(np.abs(freq - q) <= 4.5 * se + 1e-12)
    # importance weights w = p / q recover the posterior (self-normalised estimate)
    w = np.exp(log_p - log_q - np.max(log_p - log_q))
    est = np.bincount(drawn, weights=w, minlength=len(keys)) / w.sum()
    ess = w.sum() ** 2 / np.sum(w * w)
    tol = 4.5 * np.sqrt(post * (1 - post) / ess) + 2e-3
    assert np.all(np.abs(est - post) <= tol), (est, post)
    # an ambiguous case where the weights matter: the proposal is far from the posterior,
    # whose mode puts the two near detections (draw positions 0, 1) on their tracks and
    # makes the middle one a birth (option 2 = birth: slots are [0, 1, -1])
    # (the target is the same for both spatial forms; only the proposal differs)
    assert np.abs(q - post).max() > {"paper": 0.15, "gaussian": 0.2}[form] and post.max() < 0.5
    assert keys[int(post.argmax())] == (0, 1, 2)
