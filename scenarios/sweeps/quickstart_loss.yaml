# quickstart_loss — what do packet loss and the gallery period cost multi-camera identity,
# per sharing policy, and how many bytes does each setting spend?
#
# The quickstart scenario (three masts, a ring network) shortened to 8 simulated seconds and
# swept over the sharing policy, the gallery period T and the loss probability of every link:
# 2 × 2 × 2 settings × 3 seeds = 24 runs (well under a minute on 2 cores).
#
#     simnet sweep scenarios/sweeps/quickstart_loss.yaml --dry-run   # list the runs
#     simnet sweep scenarios/sweeps/quickstart_loss.yaml --export    # run (resumable), export
#     simnet plot sweeps/quickstart_loss --x bytes_per_node_s --y multicam_idf1 --hue fusion.policy
#     simnet plot sweeps/quickstart_loss --figure dropout-topology --hue fusion.policy
#     simnet plot sweeps/quickstart_loss --x fusion.period_frames --y multicam_online_idf1 \
#         --hue fusion.policy    # identity agreement while running, which the period drives
#
# Keys are the dotted paths `simnet run --set` takes. Besides `grid` (every combination), a
# sweep may have `zip` groups whose lists advance together, e.g.
#   zip:
#     - {fusion.period_frames: [5, 20], network.link.latency: [0.01, 0.1]}
# and named `variants` (each a mapping of overrides), e.g.
#   variants: {ring: {network.topology.kind: ring}, full: {network.topology.kind: full}}
name: quickstart_loss
base: ../quickstart.yaml
set:
  duration: 8             # simulated seconds per run
grid:
  fusion.policy: [mean, orientation]
  fusion.period_frames: [5, 20]
  network.link.loss.p: [0.0, 0.3]
seeds: 3
