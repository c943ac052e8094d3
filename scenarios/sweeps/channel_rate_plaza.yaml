# channel_rate_plaza — plaza_overlap (four drones and a ground robot with overlapping views,
# ground-plane tracking, position-gated association) shortened to 20 s, with its five nodes on
# one shared CSMA/CA channel (one collision domain), swept over the channel rate and the
# sharing policy: 4 rates x 5 policies x 5 seeds = 100 runs (the `none` baseline:
# channel_rate_plaza_none.yaml).
#
#     simnet sweep scenarios/sweeps/channel_rate_plaza.yaml --export
name: channel_rate_plaza
base: ../plaza_overlap.yaml
set:
  duration: 20
  network.medium.kind: shared
grid:
  network.medium.rate_bps: [0.5e6, 1.0e6, 2.0e6, 6.0e6]
  fusion.policy: [mean, orientation, detections, positions, central]
seeds: 5
