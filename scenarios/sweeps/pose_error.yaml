# pose_error — how much multi-camera identity does navigation error cost on the plaza?
#
# The plaza_overlap scenario (four drones and a ground robot, overlapping views, ground-plane
# trackers, position-gated association) swept over the pose error every node's estimate
# carries: the GNSS position error (a Gauss-Markov bias of stationary std sigma per horizontal
# axis, time constant 60 s) and the heading error (std in degrees, Gauss-Markov with a 20 s
# time constant); every other error term is zero. 4 GNSS sigmas x 3 yaw sigmas x 2 policies
# (position-gated orientation galleries, positions only) x 5 seeds = 120 runs.
#
#     simnet sweep scenarios/sweeps/pose_error.yaml --export
#     simnet plot sweeps/pose_error --x "sensors[0].platform.pose_error.bias_sigma" \
#         --y multicam_online_idf1 --hue fusion.policy
name: pose_error
base: ../plaza_overlap.yaml
set:
  duration: 60
  sensors[0].platform.pose_error.attitude_tau: 20
  sensors[1].platform.pose_error.attitude_tau: 20
  sensors[2].platform.pose_error.attitude_tau: 20
  sensors[3].platform.pose_error.attitude_tau: 20
  sensors[4].platform.pose_error.attitude_tau: 20
grid:
  fusion.policy: [orientation, positions]
zip:
  - sensors[0].platform.pose_error.bias_sigma: [0.0, 0.5, 2.0, 5.0]
    sensors[1].platform.pose_error.bias_sigma: [0.0, 0.5, 2.0, 5.0]
    sensors[2].platform.pose_error.bias_sigma: [0.0, 0.5, 2.0, 5.0]
    sensors[3].platform.pose_error.bias_sigma: [0.0, 0.5, 2.0, 5.0]
    sensors[4].platform.pose_error.bias_sigma: [0.0, 0.5, 2.0, 5.0]
  - sensors[0].platform.pose_error.yaw_sigma: [0.0, 1.0, 3.0]
    sensors[1].platform.pose_error.yaw_sigma: [0.0, 1.0, 3.0]
    sensors[2].platform.pose_error.yaw_sigma: [0.0, 1.0, 3.0]
    sensors[3].platform.pose_error.yaw_sigma: [0.0, 1.0, 3.0]
    sensors[4].platform.pose_error.yaw_sigma: [0.0, 1.0, 3.0]
seeds: 5
