"""Which link directions are usable now, maintained by edge diffs.

A direction is *usable* when the topology has it (``present``), no window or link
failure blocks it, no network-wide window is closed, and no active partition puts
its ends in different groups. ``out[i]`` holds the present directions leaving node
``i`` (insertion-ordered, so iteration is reproducible).
"""

from __future__ import annotations

from collections.abc import Callable

from simnet.network.links import Link, LinkFactory


class Connectivity:
    """The link directions of a network and their state.

    Parameters
    ----------
    n : int
        Number of nodes.
    factory : LinkFactory
        Makes a direction the first time it is needed.
    dynamic : bool
        The topology changes during the run (range or trace), so a link that is
        absent now may come up later.
    clock : callable
        Returns the simulation time, s.
    """

    def __init__(
        self, n: int, factory: LinkFactory, dynamic: bool, clock: Callable[[], float]
    ) -> None:
        self.n = n
        self.factory = factory
        self.dynamic = dynamic
        self.clock = clock
        self.links: dict[tuple[int, int], Link] = {}
        self.out: list[dict[int, Link]] = [{} for _ in range(n)]
        self.global_closed = 0
        self.labels: list[tuple[int, ...]] | None = None
        self._partitions: list[list[int]] = []
        self.on_maybe_up: Callable[[], None] = lambda: None

    # --- queries ---------------------------------------------------------------------------

    def link(self, i: int, j: int) -> Link:
        """The direction ``i → j``, created (absent) on first use."""
        key = (i, j)
        link = self.links.get(key)
        if link is None:
            link = self.links[key] = self.factory.make(i, j, self.clock())
        return link

    def usable(self, link: Link) -> bool:
        """Whether ``link`` can carry a message now."""
        if not link.present or link.blocks or self.global_closed:
            return False
        lab = self.labels
        return lab is None or lab[link.src] == lab[link.dst]

    def usable_out(self, i: int) -> list[Link]:
        """Usable directions leaving node ``i``."""
        if self.global_closed:
            return []
        lab = self.labels
        if lab is None:
            return [lk for lk in self.out[i].values() if not lk.blocks]
        mine = lab[i]
        return [lk for lk in self.out[i].values() if not lk.blocks and lab[lk.dst] == mine]

    def may_come_up(self, i: int, j: int) -> bool:
        """Whether ``i → j`` is down only for now (worth holding a message for)."""
        if self.dynamic:
            return True
        link = self.links.get((i, j))
        return link is not None and link.present

    # --- changes ---------------------------------------------------------------------------

    def set_present(self, i: int, j: int, present: bool) -> None:
        """The topology adds (``True``) or removes the direction ``i → j``."""
        link = self.link(i, j)
        if present == link.present:
            return
        if present:
            link.present = True
            self.out[i][j] = link
            self.on_maybe_up()
        else:
            link.present = False
            link.epoch += 1
            del self.out[i][j]

    def block(self, i: int, j: int) -> None:
        """Close ``i → j`` (window or failure); blocks nest."""
        link = self.link(i, j)
        if link.blocks == 0:
            link.epoch += 1
        link.blocks += 1

    def unblock(self, i: int, j: int) -> None:
        """Undo one :meth:`block`."""
        link = self.link(i, j)
        link.blocks -= 1
        if link.blocks == 0:
            self.on_maybe_up()

    def close_all(self) -> None:
        """A network-wide window closes."""
        self.global_closed += 1

    def open_all(self) -> None:
        """A network-wide window opens (undoes one :meth:`close_all`)."""
        self.global_closed -= 1
        if not self.global_closed:
            self.on_maybe_up()

    def add_partition(self, group_of: list[int]) -> None:
        """Start a partition; ``group_of[i]`` is node ``i``'s group."""
        self._partitions.append(group_of)
        self._relabel()

    def remove_partition(self, group_of: list[int]) -> None:
        """End the partition started with this ``group_of`` list."""
        self._partitions = [p for p in self._partitions if p is not group_of]
        self._relabel()
        self.on_maybe_up()

    def _relabel(self) -> None:
        parts = self._partitions
        self.labels = None if not parts else [tuple(p[i] for p in parts) for i in range(self.n)]
