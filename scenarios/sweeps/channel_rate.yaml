# channel_rate — multi-camera identity against the rate of one shared radio channel.
#
# The drone_swarm scenario (8 drones, 2 ground robots and a relay over an 80 m x 80 m plaza,
# range links, duty-cycled windows, flooding) with every node on one CSMA/CA channel
# (network.medium: shared; carrier sense and interference at 80 m, twice the link range)
# instead of independent radios, shortened to 15 s (the study's CPU budget), swept over the
# channel rate and the sharing policy: 4 rates x 5 policies x 5 seeds = 100 runs. Fusion
# batches are jittered per node (fusion.batch_jitter: auto is random on a shared channel).
# The `none` baseline does not depend on the rate: channel_rate_none.yaml; the scenario's own
# independent radios: channel_rate_independent.yaml. The overlapping-view variant:
# channel_rate_plaza.yaml. docs/results.md has the table.
#
#     simnet sweep scenarios/sweeps/channel_rate.yaml --export
#     python scripts/channel_rate_table.py sweeps/channel_rate sweeps/channel_rate_none
name: channel_rate
base: ../drone_swarm.yaml
set:
  duration: 15
  network.medium.kind: shared
  network.medium.carrier_sense_m: 80
  network.medium.interference_m: 80
grid:
  network.medium.rate_bps: [0.5e6, 1.0e6, 2.0e6, 6.0e6]
  fusion.policy: [mean, orientation, detections, positions, central]
seeds: 5
