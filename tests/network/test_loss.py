"""Loss models against their definitions: Bernoulli, Gilbert–Elliott (both forms), MTU."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from simnet.network.loss import fragment_loss_at
from tests.network.helpers import harness

K = 20  # receivers of the hub's broadcasts: K independent links per transmission


def _star(loss: dict, iface: dict | None = None, rate: float | None = None):  # type: ignore[no-untyped-def]
    nodes = ["hub", *[f"r{i:02d}" for i in range(K)]]
    cfg = {
        "topology": {"kind": "star"},
        "link": {"latency": 0.001, "rate_bps": rate, "loss": loss},
        "interface": iface or {},
    }
    return harness(cfg, nodes, seed=7)


def _broadcast(h, period: float, until: float, size: int = 100) -> pd.DataFrame:  # type: ignore[no-untyped-def]
    payload = bytes(size)
    h.every(period, lambda: h.net.send("hub", payload, "gallery"), until=until)
    h.env.run(until + 1.0)
    return h.frame()


def _binomial_999(n: int, p: float) -> tuple[int, int]:
    """Central 99.9 % interval of Binomial(n, p)."""
    return int(stats.binom.ppf(0.0005, n, p)), int(stats.binom.ppf(0.9995, n, p))


def test_bernoulli_within_binomial_interval() -> None:
    p = 0.17
    df = _broadcast(_star({"kind": "bernoulli", "p": p}), 0.01, 50.0)
    n = len(df)
    assert n == 5000 * K
    lost = int((df["dropped_reason"] == "loss").sum())
    lo, hi = _binomial_999(n, p)
    assert lo <= lost <= hi
    assert (df["delivered_at"].notna() == (df["dropped_reason"] == "")).all()


@pytest.mark.parametrize(
    ("mtu", "size", "frags"), [(1000, 3500, 4), (1000, 1000, 1), (700, 701, 2)]
)
def test_fragments_and_their_loss(mtu: int, size: int, frags: int) -> None:
    p, frag_header, rate = 0.1, 20, 1e6
    iface = {"mtu_bytes": mtu, "fragment_header_bytes": frag_header}
    h = _star({"kind": "bernoulli", "p": p}, iface, rate)
    df = _broadcast(h, 0.05, 50.0, size)
    on_air = size + frags * frag_header
    assert (df["bytes"] == on_air).all()
    assert frags == math.ceil(size / mtu)
    got = df[df["delivered_at"].notna()]
    # airtime of the whole message at 1 Mbit/s, then 1 ms latency
    delay = (got["delivered_at"] - got["sent_at"]).to_numpy()
    assert delay == pytest.approx(on_air * 8 / rate + 0.001, abs=1e-9)
    lost = int((df["dropped_reason"] == "loss").sum())
    lo, hi = _binomial_999(len(df), 1 - (1 - p) ** frags)
    assert lo <= lost <= hi


def _loss_matrix(df: pd.DataFrame) -> np.ndarray:
    """(K, T) lost flags, one row per receiving link, columns in sending order."""
    df = df.sort_values(["dst", "id"])
    return (df["dropped_reason"] == "loss").to_numpy().reshape(K, -1)


def _ctmc_mean_bad(lost: np.ndarray, dt: float) -> float:
    """Mean bad sojourn of a two-state continuous-time chain sampled every ``dt`` s.

    From the one-step transition frequencies: ``P_GB + P_BG = 1 - exp(-(λ+μ) dt)`` and
    ``P_BG / (P_GB + P_BG) = μ / (λ+μ)``; exact for any sampling interval.
    """
    a, b = lost[:, :-1].ravel(), lost[:, 1:].ravel()
    p_gb = np.sum(~a & b) / np.sum(~a)
    p_bg = np.sum(a & ~b) / np.sum(a)
    rate_sum = -math.log(1 - p_gb - p_bg) / dt
    mu = rate_sum * p_bg / (p_gb + p_bg)
    return 1.0 / mu


def _mean_run(lost: np.ndarray, dt: float) -> float:
    """Mean length of runs of consecutive losses, s."""
    runs = []
    for row in lost:
        edges = np.diff(np.concatenate([[0], row.astype(np.int8), [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        runs.append(ends - starts)
    return float(np.concatenate(runs).mean() * dt)


@pytest.mark.parametrize(("hz", "seconds"), [(1.0, 4000.0), (100.0, 200.0)])
def test_time_based_gilbert_elliott_bad_periods_in_seconds(hz: float, seconds: float) -> None:
    mean_good, mean_bad = 3.0, 1.0
    loss = {"kind": "gilbert_elliott_time", "mean_good": mean_good, "mean_bad": mean_bad}
    lost = _loss_matrix(_broadcast(_star(loss), 1.0 / hz, seconds))
    # ~1000+ bad periods per case: standard error of the estimate <= 3 %
    assert _ctmc_mean_bad(lost, 1.0 / hz) == pytest.approx(mean_bad, rel=0.10)
    assert lost.mean() == pytest.approx(mean_bad / (mean_good + mean_bad), rel=0.10)
    if hz >= 100:  # sampling every 10 ms: runs of losses measure the periods directly
        assert _mean_run(lost, 1.0 / hz) == pytest.approx(mean_bad, rel=0.10)


def test_per_packet_gilbert_elliott_matches_stationary_loss() -> None:
    p, r, lg, lb = 0.05, 0.3, 0.01, 0.8
    loss = {"kind": "gilbert_elliott", "p": p, "r": r, "loss_good": lg, "loss_bad": lb}
    lost = _loss_matrix(_broadcast(_star(loss), 0.01, 50.0))
    n = lost.size
    pi_b = p / (p + r)
    expect = (1 - pi_b) * lg + pi_b * lb
    # variance of the mean of a hidden-Markov loss sequence: lag-k covariance
    # (lb - lg)^2 pi_g pi_b rho^k with rho = 1 - p - r
    rho = 1 - p - r
    var = (expect * (1 - expect) + 2 * (lb - lg) ** 2 * (1 - pi_b) * pi_b * rho / (1 - rho)) / n
    assert abs(lost.mean() - expect) < 4 * math.sqrt(var)
    # bursts: mean run of bad-state packets is 1/r; losses cluster (lag-1 correlation > 0)
    a, b = lost[:, :-1].ravel(), lost[:, 1:].ravel()
    assert np.mean(b[a]) > 2 * np.mean(b[~a])


def test_distance_loss_curve() -> None:
    k = 10 * 3.0 / (4.0 * math.sqrt(2))  # exponent 3, sigma 4 dB
    assert fragment_loss_at(50.0, 50.0, k) == pytest.approx(0.5)
    d = np.linspace(1, 200, 50)
    curve = [fragment_loss_at(x, 50.0, k) for x in d]
    assert np.all(np.diff(curve) > 0)
    # 10·3·log10(2) = 9.03 dB above the median: Φ(9.03 / 4)
    assert fragment_loss_at(100.0, 50.0, k) == pytest.approx(stats.norm.cdf(30 * math.log10(2) / 4))
    assert fragment_loss_at(0.0, 50.0, k) == 0.0
