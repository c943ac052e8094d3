# channel_rate_none — the no-communication baseline of channel_rate.yaml (nothing is sent, so
# the channel rate does not matter): 5 runs of the 15 s drone_swarm.
name: channel_rate_none
base: ../drone_swarm.yaml
set:
  duration: 15
grid:
  fusion.policy: [none]
seeds: 5
