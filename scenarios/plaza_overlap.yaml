# plaza_overlap — four drones and a ground robot watching one plaza with overlapping views.
#
# A 40 m x 40 m plaza with 40 random-waypoint walkers. Four drones (16 m altitude) sit off
# the plaza's corners, each camera pointed at the plaza centre (pitch about -30 degrees),
# and drift slowly back and forth along a 6 m leg (0.8 m/s) while keeping their heading: the
# views of neighbouring drones overlap pairwise, and every person is usually seen by two
# or three cameras at once. A ground robot (camera 1.2 m high) patrols the south edge,
# looking north across the plaza. Every node tracks on the ground plane from its estimated
# pose (the default drone/robot GNSS + IMU error, docs/ground.md) and shares galleries with
# ground-plane states over a full network, so association can gate by position
# (`fusion.position_gating`).
#
# Questions: how close does position-gated association come to sharing every
# detection (`--set fusion.policy=detections`) and to one fusion-centre tracker
# (`--set fusion.policy=central`)? What does the cheapest message, positions only
# (`--set fusion.policy=positions`), buy? How does pose error change it
# (scenarios/sweeps/pose_error.yaml)?
#
#     simnet run scenarios/plaza_overlap.yaml
name: plaza_overlap
seed: 11
duration: 90

world:
  kind: walkers
  region: [0, 0, 40, 40]
  n_walkers: 40
  appearance: {preset: pets-cnn}   # calibrated to a CNN's features of real crops (simnet.sensing.calibrated)

sensors:
  - id: drone_sw
    platform:
      kind: drone
      pose: {x: -6, y: -6, z: 16, yaw: 45, pitch: -30}
      mobility: {kind: waypoints, waypoints: [[-2, -10], [-6, -6]], speed: 0.8}
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone_se
    platform:
      kind: drone
      pose: {x: 46, y: -6, z: 16, yaw: 135, pitch: -30}
      mobility: {kind: waypoints, waypoints: [[50, -2], [46, -6]], speed: 0.8}
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone_ne
    platform:
      kind: drone
      pose: {x: 46, y: 46, z: 16, yaw: -135, pitch: -30}
      mobility: {kind: waypoints, waypoints: [[42, 50], [46, 46]], speed: 0.8}
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone_nw
    platform:
      kind: drone
      pose: {x: -6, y: 46, z: 16, yaw: -45, pitch: -30}
      mobility: {kind: waypoints, waypoints: [[-10, 42], [-6, 46]], speed: 0.8}
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: robot_s
    platform:
      kind: robot
      pose: {x: 10, y: -3, z: 1.2, yaw: 90, pitch: -4}
      mobility: {kind: waypoints, waypoints: [[30, -3], [10, -3]], speed: 0.7}
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}

network:
  topology: {kind: full}
  link:
    latency: 0.02
    rate_bps: 2.0e6
    loss: {kind: bernoulli, p: 0.01}

tracker:
  id: appearance
  frame: ground
  params: {max_age: 4, min_hits: 2}

fusion:
  policy: orientation
  period_frames: 10        # a gallery batch every 2 s
  precision: fp16
  bins: 6
  position_gating: true
  match_threshold: 0.6     # chosen on tuning seeds 101-102 (simnet study bandwidth; 0.2-0.8 tried)
