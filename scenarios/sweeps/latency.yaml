# latency — does link latency (and its jitter) hurt identity, and when does it start to?
#
# The walkway3 scenario at 120 s with a gallery batch every 50 frames (5 s), swept over the
# one-way link latency from 10 ms to 10 s (beyond the batch period, so galleries arrive after
# the next batch) with exponential jitter of a tenth of the latency, for two policies:
# 6 latencies x 2 policies x 5 seeds = 60 runs.
#
#     simnet sweep scenarios/sweeps/latency.yaml --export
#     simnet plot sweeps/latency --x network.link.latency --y multicam_idf1 --hue fusion.policy
name: latency
base: ../walkway3.yaml
set:
  duration: 120
  fusion.period_frames: 50
grid:
  fusion.policy: [mean, orientation]
zip:
  - network.link.latency: [0.01, 0.1, 0.5, 2.0, 5.0, 10.0]
    network.link.jitter: [{kind: exponential, mean: 0.001}, {kind: exponential, mean: 0.01},
                          {kind: exponential, mean: 0.05}, {kind: exponential, mean: 0.2},
                          {kind: exponential, mean: 0.5}, {kind: exponential, mean: 1.0}]
seeds: 5
