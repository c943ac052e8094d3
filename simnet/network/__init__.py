"""The communication network: topology, links, loss, connectivity, forwarding, accounting.

Entry point: :func:`simnet.network.factory.build_network`. Modules:

- ``base`` — the interface the engine talks to (``Network``, ``Delivery``, ``MessageRecord``).
- ``config``, ``topology_config``, ``window_config``, ``failure_config`` — the scenario
  section ``network``; ``config.referenced_nodes`` lists node ids with key paths.
- ``topology`` — static graphs (networkx): full, ring, star, line, grid, random
  geometric, Erdős–Rényi, edge lists, GraphML / edge-list files.
- ``links``, ``loss``, ``draws`` — one link direction: latency, jitter, rate, FIFO, loss
  models (Bernoulli, Gilbert–Elliott per packet and in time, distance).
- ``interface`` — transmit queues with busy-until times and finite buffers.
- ``connectivity`` — which directions are usable now (edge diffs, windows, partitions).
- ``dynamics``, ``rangelinks``, ``trace`` — drivers on the SimPy clock: windows,
  failures, range-based links from platform positions, ONE contact traces.
- ``model`` — the packet network (send, queue, transmit, deliver, forward, drop).
- ``records`` — the ``messages`` table, column-wise.
"""
