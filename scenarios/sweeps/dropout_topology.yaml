# dropout_topology — what do packet loss and the network's shape cost identity on the campus?
#
# The campus scenario (three non-overlapping cameras: two masts, one ground robot) with the
# gallery period shortened to 50 frames and 180 s simulated, swept over the topology (full,
# star around the central mast, a line west-centre-east with and without two-hop flooding) and
# the per-fragment Bernoulli loss of every link: 4 topologies x 5 loss rates x 5 seeds = 100
# runs.
#
#     simnet sweep scenarios/sweeps/dropout_topology.yaml --export
#     simnet plot sweeps/dropout_topology --figure dropout-topology --hue variant
name: dropout_topology
base: ../campus.yaml
set:
  duration: 180
  fusion.period_frames: 50
variants:
  full: {network.topology: {kind: full}}
  star: {network.topology: {kind: star, center: cam_mast_c}}
  line: {network.topology: {kind: line}}
  line_flood: {network.topology: {kind: line}, network.forwarding: {kind: flood, hop_limit: 2}}
grid:
  network.link.loss.p: [0.0, 0.1, 0.3, 0.5, 0.7]
seeds: 5
