# channel_rate_none — the no-communication baseline of channel_rate.yaml (nothing is sent, so
# the channel rate does not matter): 5 runs.
name: channel_rate_none
base: ../drone_swarm.yaml
set:
  duration: 30
grid:
  fusion.policy: [none]
seeds: 5
