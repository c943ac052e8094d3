"""People arriving at entries, walking corridors of a map to a goal and leaving.

The map is an undirected graph: named points (nodes, m) joined by straight corridors of a
given width. Each entry point has a Poisson arrival process (``rate`` per second, sampled on
the world's time grid). An arriving person picks an exit other than their entry uniformly
among those reachable, walks the shortest path (by length) through the corridor graph and
leaves on reaching it. Each person keeps a lateral offset inside the corridors, uniform over
``lane_spread`` of the corridor width, applied at every waypoint along the local path normal,
so crowds fill a walkway's width instead of walking its centre line.

Cameras looking at different corridors see disjoint parts of the map, so people seen by one
camera reappear later in another: the DukeMTMC-style multi-camera setting.
"""

from __future__ import annotations

from itertools import pairwise

import networkx as nx
import numpy as np

from simnet.errors import InputError
from simnet.world.config import WalkwayWorldConfig
from simnet.world.walkers import SteppedWorld


def build_graph(cfg: WalkwayWorldConfig) -> nx.Graph:
    """The corridor graph: nodes carry ``pos`` (2,) m, edges ``length`` and ``width`` m."""
    g = nx.Graph()
    for name, (x, y) in cfg.points.items():
        g.add_node(name, pos=np.array([x, y], dtype=np.float64))
    for c in cfg.corridors:
        if c.a == c.b:
            raise InputError(
                f"corridor {c.a!r}-{c.b!r} joins a point to itself", key="world.corridors"
            )
        length = float(np.linalg.norm(g.nodes[c.a]["pos"] - g.nodes[c.b]["pos"]))
        g.add_edge(c.a, c.b, length=length, width=float(c.width))
    return g


def lane_waypoints(points: np.ndarray, widths: np.ndarray, offset: float) -> np.ndarray:
    """Shift a polyline sideways by ``offset`` times the local corridor width.

    Parameters
    ----------
    points : ndarray, shape (k, 2)
        Path points, m (k >= 2, consecutive points distinct).
    widths : ndarray, shape (k - 1,)
        Width of each segment, m.
    offset : float
        Lateral position as a fraction of the width (positive = right of the direction of
        travel).

    Returns
    -------
    ndarray, shape (k, 2)
        Shifted points; interior points move along the mean of the adjacent segment normals.
    """
    seg = np.diff(points, axis=0)
    seg = seg / np.linalg.norm(seg, axis=1, keepdims=True)
    normal = np.stack([seg[:, 1], -seg[:, 0]], axis=1)  # right-hand normal
    nodes = np.vstack([normal[:1], normal[:-1] + normal[1:], normal[-1:]])
    nodes /= np.maximum(np.linalg.norm(nodes, axis=1, keepdims=True), 1e-9)
    w = np.concatenate([widths[:1], np.minimum(widths[:-1], widths[1:]), widths[-1:]])
    return points + nodes * (offset * w)[:, None]


class WalkwayWorld(SteppedWorld):
    """Poisson arrivals walking shortest paths of a corridor map (see the module docstring).

    The grid starts ``warm_up`` seconds before 0 so the map is populated at ``t = 0``.
    """

    def __init__(self, cfg: WalkwayWorldConfig, rng: np.random.Generator) -> None:
        super().__init__(cfg, rng, start=-cfg.warm_up)
        self.graph = build_graph(cfg)
        self.entries = [(e.point, e.rate) for e in cfg.entries]
        exits = cfg.exits if cfg.exits is not None else [e.point for e in cfg.entries]
        self.routes: dict[str, list[list[str]]] = {}
        for entry, _ in self.entries:
            reach = nx.node_connected_component(self.graph, entry)
            paths = [
                nx.shortest_path(self.graph, entry, x, weight="length")
                for x in exits
                if x != entry and x in reach
            ]
            if not paths:
                raise InputError(f"no exit reachable from entry {entry!r}", key="world.entries")
            self.routes[entry] = paths
        self._paths: dict[int, np.ndarray] = {}
        self._leg: dict[int, int] = {}

    def _path_points(self, names: list[str], offset: float) -> np.ndarray:
        pts = np.stack([self.graph.nodes[n]["pos"] for n in names])
        widths = np.array([self.graph.edges[a, b]["width"] for a, b in pairwise(names)])
        return lane_waypoints(pts, widths, offset)

    def _arrivals(self) -> None:
        for entry, rate in self.entries:
            n = int(self.rng.poisson(rate * self.dt)) if rate > 0 else 0
            room = self.cfg.max_people - len(self.crowd)
            for _ in range(min(n, max(room, 0))):
                routes = self.routes[entry]
                names = routes[int(self.rng.integers(len(routes)))]
                offset = self.cfg.lane_spread * (self.rng.random() - 0.5)
                pts = self._path_points(names, offset)
                (pid,) = self.spawn(pts[:1], pts[1:2])
                self._paths[int(pid)] = pts
                self._leg[int(pid)] = 1

    def _after_step(self, arrived: np.ndarray) -> None:
        c = self.crowd
        gone = np.zeros(len(c), bool)
        for i in np.flatnonzero(arrived):
            pid = int(c.ids[i])
            leg = self._leg[pid] + 1
            pts = self._paths[pid]
            if leg >= len(pts):
                gone[i] = True
                del self._paths[pid], self._leg[pid]
            else:
                self._leg[pid] = leg
                c.target[i] = pts[leg]
        if gone.any():
            c.keep(~gone)
        self._arrivals()

    def bounds(self) -> tuple[float, float, float, float]:
        pos = np.stack([d["pos"] for _, d in self.graph.nodes(data=True)])
        pad = max(w for _, _, w in self.graph.edges(data="width"))
        lo, hi = pos.min(axis=0) - pad, pos.max(axis=0) + pad
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
