"""Scenario sub-section ``network.medium``: independent links or one shared radio channel.

``independent`` (the default) gives every node its own transmitter (see
``network.interface``): nodes never contend. ``shared`` puts every node on one
radio channel with CSMA/CA, a simplification of the IEEE 802.11 distributed
coordination function (DCF): carrier sense, DIFS, slotted random backoff with a
binary-exponential contention window, ACK and retries for unicasts,
unacknowledged broadcasts, and collisions at receivers within interference range
of another sender. Times are seconds; the defaults are 802.11a OFDM timings.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from simnet.configbase import Section


class IndependentMedium(Section):
    """Every node has its own transmitter at the link rate; nodes never contend."""

    kind: Literal["independent"] = "independent"


class SharedMedium(Section):
    """One channel shared by all nodes: CSMA/CA with slotted random backoff.

    A node defers while it senses a transmission by any node within
    ``carrier_sense_m``; a reception fails (``collision``) if any other node within
    ``interference_m`` of the receiver transmits while it lasts, or if the receiver
    transmits itself. ``null`` ranges mean every node senses / interferes with every
    other (one collision domain).
    """

    kind: Literal["shared"] = "shared"
    rate_bps: float = Field(gt=0, description="channel data rate, bit/s (replaces link rates)")
    carrier_sense_m: float | None = Field(
        None, gt=0, description="a node defers to transmitters this close, m; null = all nodes"
    )
    interference_m: float | None = Field(
        None, gt=0, description="transmitters this close to a receiver collide, m; null = all"
    )
    slot_s: float = Field(9e-6, gt=0, description="backoff slot time, s")
    sifs_s: float = Field(16e-6, ge=0, description="short interframe space (before an ACK), s")
    difs_s: float | None = Field(
        None, ge=0, description="DCF interframe space, s; null = sifs_s + 2 slot_s"
    )
    cw_min: int = Field(15, ge=0, description="initial contention window (backoff in 0..cw_min)")
    cw_max: int = Field(1023, ge=0, description="largest contention window")
    retry_limit: int = Field(7, ge=0, description="retransmissions of a unicast before a drop")
    phy_header_s: float = Field(20e-6, ge=0, description="PHY preamble + header per frame, s")
    ack_bytes: int = Field(14, ge=0, description="ACK frame size, bytes (sent at rate_bps)")
    update_period: float = Field(
        1.0, gt=0, description="carrier-sense and interference sets recomputed every, s"
    )

    @model_validator(mode="after")
    def _windows(self) -> SharedMedium:
        if self.cw_max < self.cw_min:
            raise ValueError(f"cw_max ({self.cw_max}) must be >= cw_min ({self.cw_min})")
        return self

    @property
    def difs(self) -> float:
        """DIFS, s."""
        return self.sifs_s + 2 * self.slot_s if self.difs_s is None else self.difs_s


MediumConfig = Annotated[IndependentMedium | SharedMedium, Field(discriminator="kind")]
