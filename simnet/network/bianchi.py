"""Bianchi's analytic saturation throughput of the 802.11 DCF (basic access).

G. Bianchi, "Performance analysis of the IEEE 802.11 distributed coordination
function", IEEE JSAC 18(3), 2000. With ``n`` always-backlogged stations, ``W =
cw_min + 1`` and ``m`` backoff stages (``cw_max + 1 = 2^m W``), the probability
``τ`` that a station transmits in a slot and the conditional collision probability
``p`` solve

    τ = 2 / (1 + W + p W Σ_{k=0}^{m-1} (2p)^k),    p = 1 − (1 − τ)^(n−1)

(the form of Bianchi's eq. 7 without the removable singularity at p = 1/2), and the
normalised throughput is

    S = P_s P_tr E[P] / ((1 − P_tr) σ + P_tr P_s T_s + P_tr (1 − P_s) T_c)

with ``P_tr = 1 − (1 − τ)^n``, ``P_s = n τ (1 − τ)^(n−1) / P_tr``,
``T_s = H + E[P] + SIFS + ACK + DIFS`` and ``T_c = H + E[P] + DIFS`` (no
propagation delay; every frame the same length). Retries are unlimited, as in
the model.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy.optimize import brentq


@dataclass(frozen=True)
class BianchiResult:
    """The fixed point and the throughput.

    Attributes
    ----------
    tau : float
        Transmission probability per slot.
    p : float
        Conditional collision probability.
    throughput : float
        Payload bits per second over the channel rate (0..1).
    """

    tau: float
    p: float
    throughput: float


def bianchi_tau(n: int, w: int, m: int) -> tuple[float, float]:
    """Solve the fixed point ``(τ, p)`` for ``n`` stations, window ``W = w``, ``m`` stages."""
    if n < 1:
        raise ValueError("n must be >= 1")

    def tau_of(p: float) -> float:
        series = sum((2 * p) ** k for k in range(m))
        return 2.0 / (1.0 + w + p * w * series)

    if n == 1:
        return tau_of(0.0), 0.0

    def f(tau: float) -> float:
        p = 1.0 - (1.0 - tau) ** (n - 1)
        return tau - tau_of(p)

    tau = brentq(f, 1e-12, 1.0, xtol=1e-15)
    return tau, 1.0 - (1.0 - tau) ** (n - 1)


def bianchi_throughput(
    n: int,
    cw_min: int,
    cw_max: int,
    slot_s: float,
    sifs_s: float,
    difs_s: float,
    header_s: float,
    payload_s: float,
    ack_s: float,
) -> BianchiResult:
    """Saturation throughput of ``n`` stations (basic access).

    Parameters
    ----------
    n : int
        Saturated stations.
    cw_min, cw_max : int
        Contention windows (``W = cw_min + 1``; ``cw_max + 1`` must be
        ``2^m (cw_min + 1)``).
    slot_s, sifs_s, difs_s : float
        Slot time σ, SIFS and DIFS, s.
    header_s : float
        PHY + MAC header airtime H, s.
    payload_s : float
        Payload airtime E[P], s.
    ack_s : float
        ACK airtime (with its PHY header), s.
    """
    w = cw_min + 1
    ratio = (cw_max + 1) / w
    m = round(ratio).bit_length() - 1
    if 2**m * w != cw_max + 1:
        raise ValueError("cw_max + 1 must be cw_min + 1 times a power of two")
    tau, p = bianchi_tau(n, w, m)
    p_tr = 1.0 - (1.0 - tau) ** n
    p_s = n * tau * (1.0 - tau) ** (n - 1) / p_tr
    t_s = header_s + payload_s + sifs_s + ack_s + difs_s
    t_c = header_s + payload_s + difs_s
    denom = (1 - p_tr) * slot_s + p_tr * p_s * t_s + p_tr * (1 - p_s) * t_c
    return BianchiResult(tau, p, p_s * p_tr * payload_s / denom)
