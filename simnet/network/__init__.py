"""The communication network: topology, links, loss, connectivity, forwarding, accounting."""
