# channel_rate_plaza — the quickstart plaza (three masts, ~20 walkers) shortened to 30 s, with
# its three cameras on one shared CSMA/CA channel (one collision domain), swept over the
# channel rate and the sharing policy: 4 rates x 5 policies x 5 seeds = 100 runs (the `none`
# baseline: channel_rate_plaza_none.yaml).
#
#     simnet sweep scenarios/sweeps/channel_rate_plaza.yaml --export
name: channel_rate_plaza
base: ../quickstart.yaml
set:
  duration: 30
  network.medium.kind: shared
grid:
  network.medium.rate_bps: [0.5e6, 1.0e6, 2.0e6, 6.0e6]
  fusion.policy: [detections, full, mean, random, orientation]
seeds: 5
