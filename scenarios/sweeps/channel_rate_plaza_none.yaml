# channel_rate_plaza_none — the no-communication baseline of channel_rate_plaza.yaml: 5 runs
# of the 20 s plaza_overlap.
name: channel_rate_plaza_none
base: ../plaza_overlap.yaml
set:
  duration: 20
grid:
  fusion.policy: [none]
seeds: 5
