# channel_rate_plaza_none — the no-communication baseline of channel_rate_plaza.yaml: 5 runs.
name: channel_rate_plaza_none
base: ../quickstart.yaml
set:
  duration: 30
grid:
  fusion.policy: [none]
seeds: 5
