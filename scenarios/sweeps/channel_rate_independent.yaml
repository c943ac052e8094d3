# channel_rate_independent — the reference of channel_rate.yaml: the same 30 s drone_swarm with
# its original independent 1 Mbit/s radios (no contention, no collisions): 2 policies x 5 seeds.
name: channel_rate_independent
base: ../drone_swarm.yaml
set:
  duration: 30
grid:
  fusion.policy: [mean, orientation]
seeds: 5
