# channel_rate — multi-camera identity against the rate of one shared radio channel.
#
# The drone_swarm scenario (8 drones, 2 ground robots and a relay over an 80 m x 80 m plaza,
# range links, duty-cycled windows, flooding) with every node on one CSMA/CA channel
# (network.medium: shared; carrier sense and interference at 80 m, twice the link range)
# instead of independent radios, shortened to 30 s, swept over the channel rate and the
# sharing policy: 4 rates x 5 policies x 5 seeds = 100 runs (docs/results.md reports the
# settings that had run when the deadline came). The `none` baseline does not depend on the
# rate: channel_rate_none.yaml; the scenario's own independent radios:
# channel_rate_independent.yaml. The plaza variant: channel_rate_plaza.yaml.
#
#     simnet sweep scenarios/sweeps/channel_rate.yaml --export
#     simnet plot sweeps/channel_rate --x network.medium.rate_bps --y multicam_idf1 --hue fusion.policy
name: channel_rate
base: ../drone_swarm.yaml
set:
  duration: 30
  network.medium.kind: shared
  network.medium.carrier_sense_m: 80
  network.medium.interference_m: 80
grid:
  network.medium.rate_bps: [0.5e6, 1.0e6, 2.0e6, 6.0e6]
  fusion.policy: [detections, full, mean, random, orientation]
seeds: 5
