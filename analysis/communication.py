"""Communication figures from the ``messages`` table (bandwidth, delivery, latency, AoI).

The table has one row per (message, receiving node) attempt: ``id, src, dst, kind,
bytes, hops, sent_at, delivered_at (NaN if not delivered), dropped_reason`` and,
when the network model provides them, ``via`` (the transmitting node, ``src`` on the
first hop) and ``tx`` (the transmission id shared by all rows of one broadcast, -1
if the copy never went on air). Definitions:

- *bytes on air*: each transmission counted once (a broadcast heard by k neighbours
  is one transmission), attributed to its transmitting node. Without ``tx`` a
  transmission is approximated by the unique ``(id, via, hops)`` triple, and rows
  dropped by ``buffer`` or ``ttl`` are taken as never sent.
- *per link*: bytes carried on each directed link ``via → dst`` (every receiver of
  a broadcast counts the full message), attempts and deliveries.
- *delivery ratio*: delivered (message, intended recipient) pairs over intended
  pairs, when the network lists what each message was meant for (``intended``:
  ``id, src, dst, kind, recipients``): a unicast's final destination; every other
  node for flooding, gossip and epidemic traffic; the sender's topology neighbours
  at send time for a one-hop broadcast, at least one, so a broadcast into a closed
  window or to nobody counts as undelivered. A broadcast counts at most
  ``recipients`` delivered pairs. Overall (``delivery_ratio``) and per message kind
  (``delivery_ratio_by_kind``). ``delivery_ratio_of_attempts`` is the older figure:
  over the distinct (message, receiving node) pairs that have a row, excluding
  copies relayed back to the origin, the fraction with an arrival. Without
  ``intended``, ``delivery_ratio`` falls back to it.
- *latency*: first arrival minus the origin's send time, per delivered pair.
- *age of information* (galleries only): for each ordered pair (holder, origin),
  the age ``t - sent_at`` of the newest gallery from the origin the holder has
  received by ``t``, from its first arrival to the end of the run; mean and p95 are
  over time, pooled over pairs.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

_REASONS = ("loss", "buffer", "link_down", "ttl", "node_down")
_COLUMNS = ("id", "src", "dst", "kind", "bytes", "hops", "sent_at", "delivered_at")


class MessagesTableError(ValueError):
    """The messages table lacks a required column."""


def communication_metrics(
    messages: pd.DataFrame,
    nodes: list[str],
    duration_s: float,
    intended: pd.DataFrame | None = None,
) -> dict[str, Any]:
    """Figures for ``metrics.json["network"]``.

    Parameters
    ----------
    messages : pandas.DataFrame
        The ``messages`` table (see the module docstring).
    nodes : list of str
        All node ids (nodes that sent nothing get zero rates).
    duration_s : float
        Run duration, s (> 0).
    intended : pandas.DataFrame, optional
        One row per message sent: ``id, src, dst`` ("" = broadcast), ``kind``,
        ``recipients`` (see the module docstring).

    Returns
    -------
    dict
        JSON-ready: ``bytes_on_air_total``, ``bytes_on_air_per_s``,
        ``bytes_on_air_per_node_per_s`` (node → B/s) and its ``_mean``, ``links``
        ("a->b" → bytes, attempts, delivered), ``transmissions``, ``attempts``,
        ``delivery_ratio``, ``dropped`` (reason → rows), ``latency_s`` (mean, p50,
        p95, p99), ``aoi_s`` (mean, p95, pairs, pairs_without_gallery). Undefined
        values are None.
    """
    missing = [c for c in _COLUMNS if c not in messages.columns]
    if missing:
        raise MessagesTableError(f"messages table lacks columns {missing}")
    if not duration_s > 0:
        raise ValueError(f"duration_s must be > 0, got {duration_s}")
    m = messages.reset_index(drop=True)
    via = _via(m)
    on_air = _on_air(m)
    tx_bytes = _transmission_bytes(m, via, on_air)
    pairs = _pairs(m)  # read by the delivery ratio of attempts and the latency
    per_node = {n: float(tx_bytes.get(n, 0.0)) / duration_s for n in nodes}
    total = float(tx_bytes.sum())
    return {
        "bytes_on_air_total": int(total),
        "bytes_on_air_per_s": total / duration_s,
        "bytes_on_air_per_node_per_s": per_node,
        "bytes_on_air_per_node_per_s_mean": _mean(list(per_node.values())),
        "transmissions": _transmissions(m, via, on_air),
        "attempts": len(m),
        "links": _links(m, via, on_air),
        **delivery_ratios(m, intended, pairs),
        "dropped": _dropped(m),
        "latency_s": _latency(m, pairs),
        "aoi_s": age_of_information(m, nodes, duration_s),
    }


def _via(m: pd.DataFrame) -> pd.Series:
    if "via" not in m.columns:
        return m["src"]
    v = m["via"].astype(object)
    return v.where(v.notna() & (v != ""), m["src"])


def _on_air(m: pd.DataFrame) -> pd.Series:
    if "tx" in m.columns:
        return m["tx"] >= 0
    reason = m["dropped_reason"] if "dropped_reason" in m.columns else pd.Series("", m.index)
    return ~reason.isin(["buffer", "ttl"])


def _transmission_keys(m: pd.DataFrame, via: pd.Series, on_air: pd.Series) -> pd.Series:
    if "tx" in m.columns:
        return m.loc[on_air, "tx"]
    keys = m["id"].astype(str) + "|" + via.astype(str) + "|" + m["hops"].astype(str)
    return keys[on_air]


def _attempts(m: pd.DataFrame) -> pd.Series:
    """Times each row's copy went on air (1 unless the table has ``attempts``)."""
    if "attempts" in m.columns:
        return m["attempts"].astype(np.int64)
    return pd.Series(1, m.index, dtype=np.int64)


def _transmission_bytes(m: pd.DataFrame, via: pd.Series, on_air: pd.Series) -> pd.Series:
    keys = _transmission_keys(m, via, on_air)
    frame = pd.DataFrame(
        {"key": keys, "via": via[on_air], "bytes": (m["bytes"] * _attempts(m))[on_air]}
    )
    once = frame.drop_duplicates("key")
    return once.groupby("via")["bytes"].sum()


def _transmissions(m: pd.DataFrame, via: pd.Series, on_air: pd.Series) -> int:
    """Transmissions on air: distinct transmissions, each counted once per attempt."""
    if not len(m):
        return 0
    keys = _transmission_keys(m, via, on_air)
    frame = pd.DataFrame({"key": keys, "attempts": _attempts(m)[on_air]})
    return int(frame.drop_duplicates("key")["attempts"].sum())


def _links(m: pd.DataFrame, via: pd.Series, on_air: pd.Series) -> dict[str, dict[str, int]]:
    """Per directed link ``via -> dst`` (sorted): bytes on air (every attempt), rows, deliveries.

    One sort of the rows by link (codes of the sorted node names), then sums per run.
    """
    if not len(m):
        return {}
    v_code, v_names = pd.factorize(via, sort=True)
    d_code, d_names = pd.factorize(m["dst"], sort=True)
    key = v_code.astype(np.int64) * len(d_names) + d_code
    order = np.argsort(key, kind="stable")
    key = key[order]
    starts = np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]]))
    per_row = m["bytes"].to_numpy(np.int64) * np.asarray(_attempts(m), dtype=np.int64)
    nbytes = np.where(on_air.to_numpy(bool), per_row, 0)[order]
    delivered = m["delivered_at"].notna().to_numpy()[order].astype(np.int64)
    sum_bytes = np.add.reduceat(nbytes, starts)
    sum_delivered = np.add.reduceat(delivered, starts)
    attempts = np.diff(np.append(starts, len(key)))
    first = key[starts]
    vias, dsts = [str(n) for n in v_names.tolist()], [str(n) for n in d_names.tolist()]
    out: dict[str, dict[str, int]] = {}
    for k, b, a, d in zip(
        first.tolist(), sum_bytes.tolist(), attempts.tolist(), sum_delivered.tolist(), strict=True
    ):
        src, dst = divmod(k, len(dsts))
        out[f"{vias[src]}->{dsts[dst]}"] = {"bytes": b, "attempts": a, "delivered": d}
    return out


def _pairs(m: pd.DataFrame) -> pd.DataFrame:
    """Per distinct (id, dst) with dst != origin: first arrival (NaN if none)."""
    rows = m.loc[m["dst"] != m["src"], ["id", "dst", "src", "kind", "sent_at", "delivered_at"]]
    return rows.groupby(["id", "dst"], sort=False).agg(
        src=("src", "first"),
        kind=("kind", "first"),
        sent_at=("sent_at", "first"),
        first=("delivered_at", "min"),
    )


def _delivery_ratio(m: pd.DataFrame, pairs: pd.DataFrame | None = None) -> float | None:
    pairs = _pairs(m) if pairs is None else pairs
    if not len(pairs):
        return None
    return float(pairs["first"].notna().mean())


def _dropped(m: pd.DataFrame) -> dict[str, int]:
    """Rows per drop reason: the standard ones always, others when they occur."""
    reason = m.get("dropped_reason", pd.Series(dtype=str))
    counts = reason[reason != ""].value_counts()
    out = {r: int(counts.get(r, 0)) for r in _REASONS}
    out.update({str(r): int(c) for r, c in sorted(counts.items()) if r not in out})
    return out


def delivery_ratios(
    messages: pd.DataFrame, intended: pd.DataFrame | None, pairs: pd.DataFrame | None = None
) -> dict[str, float | dict[str, float | None] | None]:
    """Delivered over intended (message, recipient) pairs, overall and per kind
    (``pairs``: the messages' first arrival per (message, receiver), if already known).

    Returns
    -------
    dict
        ``delivery_ratio``, ``delivery_ratio_by_kind`` (kind → ratio) and
        ``delivery_ratio_of_attempts`` (see the module docstring).
    """
    m = messages
    attempts = _delivery_ratio(m, pairs)
    if intended is None:
        return {"delivery_ratio": attempts, "delivery_ratio_of_attempts": attempts}
    ok = m["delivered_at"].notna().to_numpy() & (m["dst"] != m["src"]).to_numpy()
    got = m.loc[ok, ["id", "dst"]].drop_duplicates().astype({"id": "int64", "dst": object})
    intended = intended.astype({"id": "int64", "dst": object})
    uni = intended[intended["dst"] != ""]
    hit = uni.merge(got, on=["id", "dst"], how="left", indicator=True)["_merge"] == "both"
    uni_got = pd.Series(hit.to_numpy(np.int64), index=uni.index)
    bc = intended[intended["dst"] == ""]
    per_id = got.groupby("id").size()
    n_got = bc["id"].map(per_id).fillna(0).to_numpy(np.int64)
    bc_got = pd.Series(np.minimum(n_got, bc["recipients"].to_numpy(np.int64)), index=bc.index)
    frame = pd.DataFrame(
        {
            "kind": intended["kind"],
            "want": intended["recipients"].astype(np.int64),
            "got": pd.concat([uni_got, bc_got]).reindex(intended.index).astype(np.int64),
        }
    )
    sums = frame.groupby("kind", sort=True)[["want", "got"]].sum()
    by_kind = {str(k): float(r.got / r.want) if r.want else None for k, r in sums.iterrows()}
    want = int(sums["want"].sum())
    return {
        "delivery_ratio": float(sums["got"].sum() / want) if want else None,
        "delivery_ratio_by_kind": by_kind,
        "delivery_ratio_of_attempts": attempts,
    }


def _latency(m: pd.DataFrame, pairs: pd.DataFrame | None = None) -> dict[str, float | None]:
    pairs = _pairs(m) if pairs is None else pairs
    lat = (pairs["first"] - pairs["sent_at"]).dropna().to_numpy(np.float64)
    if not len(lat):
        return {"mean": None, "p50": None, "p95": None, "p99": None}
    p50, p95, p99 = np.percentile(lat, [50, 95, 99])
    return {"mean": float(lat.mean()), "p50": float(p50), "p95": float(p95), "p99": float(p99)}


def age_of_information(
    messages: pd.DataFrame, nodes: list[str], duration_s: float, kind: str = "gallery"
) -> dict[str, float | int | None]:
    """Time-average and p95 of the age of the newest ``kind`` message per (holder, origin).

    Parameters
    ----------
    messages : pandas.DataFrame
        The messages table.
    nodes : list of str
        All node ids; ordered pairs of distinct nodes that never received one are
        counted in ``pairs_without_gallery``.
    duration_s : float
        End of the observation, s.

    Returns
    -------
    dict
        ``mean``, ``p95`` (s, None if nothing arrived), ``pairs`` (pairs observed),
        ``pairs_without_gallery``.
    """
    m = messages
    ok = (m["kind"] == kind) & m["delivered_at"].notna() & (m["dst"] != m["src"])
    d = m.loc[ok & (m["delivered_at"] <= duration_s), ["dst", "src", "sent_at", "delivered_at"]]
    d = d.sort_values(["dst", "src", "delivered_at"], kind="stable")
    n = len(nodes)
    if not len(d):
        return {"mean": None, "p95": None, "pairs": 0, "pairs_without_gallery": n * (n - 1)}
    group = d.groupby(["dst", "src"], sort=False)
    newest = group["sent_at"].cummax().to_numpy(np.float64)
    start = d["delivered_at"].to_numpy(np.float64)
    end = group["delivered_at"].shift(-1).fillna(duration_s).to_numpy(np.float64)
    a = start - newest  # age right after the arrival
    length = end - start
    keep = length > 0
    a, length = a[keep], length[keep]
    keys = group.size().index
    n_pairs = len(keys)
    known = set(nodes)
    observed = sum(1 for holder, origin in keys if holder in known and origin in known)
    total = float(length.sum())
    if total <= 0:
        missing = n * (n - 1) - observed
        return {"mean": None, "p95": None, "pairs": n_pairs, "pairs_without_gallery": missing}
    mean = float(np.sum(length * (a + 0.5 * length)) / total)
    return {
        "mean": mean,
        "p95": _sawtooth_quantile(a, length, 0.95),
        "pairs": n_pairs,
        "pairs_without_gallery": n * (n - 1) - observed,
    }


def _sawtooth_quantile(a: np.ndarray, length: np.ndarray, q: float) -> float:
    """Quantile ``q`` of the age over time: segment k ramps from a_k to a_k + length_k."""
    lo, hi = float(a.min()), float((a + length).max())
    total = float(length.sum())
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        frac = float(np.clip(mid - a, 0.0, length).sum()) / total
        if frac < q:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * max(1.0, abs(hi)):
            break
    return 0.5 * (lo + hi)


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def jsonable(value: Any) -> Any:
    """Replace NaN / inf floats by None, recursively (strict JSON)."""
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
