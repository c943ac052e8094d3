"""Decentralized fusion: what nodes share, cross-sensor association, global identities."""
