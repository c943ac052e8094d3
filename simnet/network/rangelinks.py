"""Range-based links from platform positions, updated on a period by edge diffs.

At each update all node positions are read, the pairs closer than the range are
found with a k-d tree (``scipy.spatial.cKDTree.query_pairs``), and only the pairs
that appeared or vanished since the previous update change link state. Pairs are
encoded as ``i * n + j`` (``i < j``) in sorted int64 arrays so the diff is two
``numpy.setdiff1d`` calls. Link lengths for the distance loss are the ones at the
last update.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import simpy
from scipy.spatial import cKDTree

from simnet.network.connectivity import Connectivity
from simnet.network.loss import Distance

PositionsFn = Callable[[float], np.ndarray]


def pairs_within(positions: np.ndarray, range_m: float) -> np.ndarray:
    """Sorted codes ``i * n + j`` (``i < j``) of the pairs at most ``range_m`` apart.

    Parameters
    ----------
    positions : ndarray, shape (n, 3)
        Node positions, m.
    range_m : float
        Range, m.

    Returns
    -------
    ndarray, shape (k,), int64
    """
    n = len(positions)
    if n < 2:
        return np.zeros(0, np.int64)
    pairs = cKDTree(positions).query_pairs(range_m, output_type="ndarray")
    codes = pairs[:, 0].astype(np.int64) * n + pairs[:, 1]
    codes.sort()
    return codes


class RangeDriver:
    """Keeps the links of a range-based topology up to date.

    Parameters
    ----------
    env : simpy.Environment
    conn : Connectivity
    positions : callable
        ``positions(t) -> (n, 3)`` node positions at ``t`` s, m.
    range_m : float
        Hard range, m.
    period : float
        Update period, s.
    distance_loss : bool
        Some links use the distance loss: pass them their lengths at each update.
    """

    def __init__(
        self,
        env: simpy.Environment,
        conn: Connectivity,
        positions: PositionsFn,
        range_m: float,
        period: float,
        distance_loss: bool,
    ) -> None:
        self.env, self.conn, self.positions = env, conn, positions
        self.range_m, self.period = range_m, period
        self.distance_loss = distance_loss
        self.codes = np.zeros(0, np.int64)
        self.updates = 0

    def start(self) -> None:
        """Update now and then every ``period`` s."""
        self.update()
        self.env.timeout(self.period).callbacks.append(self._tick)

    def _tick(self, _ev: simpy.Event) -> None:
        self.update()
        self.env.timeout(self.period).callbacks.append(self._tick)

    def update(self) -> tuple[int, int]:
        """Apply the link diff for the current positions; returns (added, removed) pairs."""
        pos = np.asarray(self.positions(self.env.now), dtype=np.float64)
        n = len(pos)
        codes = pairs_within(pos, self.range_m)
        added = np.setdiff1d(codes, self.codes, assume_unique=True)
        removed = np.setdiff1d(self.codes, codes, assume_unique=True)
        conn = self.conn
        for c in removed.tolist():
            i, j = divmod(c, n)
            conn.set_present(i, j, False)
            conn.set_present(j, i, False)
        for c in added.tolist():
            i, j = divmod(c, n)
            conn.set_present(i, j, True)
            conn.set_present(j, i, True)
        self.codes = codes
        self.updates += 1
        self._set_distances(pos, codes, n)
        return len(added), len(removed)

    def _set_distances(self, pos: np.ndarray, codes: np.ndarray, n: int) -> None:
        if not self.distance_loss or not len(codes):
            return
        i, j = np.divmod(codes, n)
        dist = np.linalg.norm(pos[i] - pos[j], axis=1)
        links = self.conn.links
        for a, b, d in zip(i.tolist(), j.tolist(), dist.tolist(), strict=True):
            for key in ((a, b), (b, a)):
                loss = links[key].loss
                if isinstance(loss, Distance):
                    loss.set_distance(d)
