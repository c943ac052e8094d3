# drone_swarm — a swarm of camera drones patrolling a plaza over short-range radio, with
# ground robots and a relay.
#
# Eight drones (18 m altitude, camera pitched 55 degrees down, yaw following the direction of
# travel) each fly a square patrol loop (8 m legs, 3-4.5 m/s) around a point on a 22 m circle
# over an 80 m x 80 m plaza with 40 walkers. Two ground robots drive slow loops in opposite
# corners at street level (camera 1.2 m high), and a relay mast at the centre (a camera on a
# 10 m pole) bridges the ground robots and the drones.
#
# The network is what a field deployment gives:
#   - range-based links (topology kind: range): two nodes are linked while their 3-D distance
#     is below 40 m, re-evaluated every second as the platforms move;
#   - a network-wide communication window: the radio is open 8 s of every 10 s (a duty cycle,
#     e.g. a slot shared with telemetry);
#   - time-based Gilbert-Elliott loss on every link: good periods of 20 s mean with 2 % loss,
#     bad (fading) periods of 3 s mean with 80 % loss, so an outage lasts seconds whatever the
#     send rate;
#   - 1 Mbit/s shared radios with a 64 kB buffer and a 1400-byte MTU;
#   - multi-hop flooding (hop limit 3, duplicate suppression): galleries reach nodes out of
#     direct range through the relay and through other drones.
#
# Tracking: every node tracks on the ground plane from its estimated pose (see `tracker`).
#
# Questions: what does range-limited, bursty connectivity cost multi-camera identity compared
# with the same swarm on a full network (`--set network.topology.kind=full`)? How far do
# galleries travel (messages.parquet: hops)? Scale the swarm with
# scenarios/sweeps/scaling_nodes.yaml (4 to 20 drones).
#
#     simnet run scenarios/drone_swarm.yaml
name: drone_swarm
seed: 3
duration: 120

world:
  kind: walkers
  region: [0, 0, 80, 80]
  n_walkers: 40
  appearance: {preset: pets-cnn}   # calibrated to a CNN's features of real crops (simnet.sensing.calibrated)

sensors:
  - id: drone00
    platform:
      kind: drone
      pose: {x: 62.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[70.0, 40.0], [62.0, 48.0], [54.0, 40.0], [62.0, 32.0]], speed: 3.00}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone01
    platform:
      kind: drone
      pose: {x: 55.6, y: 47.6, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[63.6, 55.6], [55.6, 63.6], [47.6, 55.6], [55.6, 47.6]], speed: 3.21}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone02
    platform:
      kind: drone
      pose: {x: 40.0, y: 54.0, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[48.0, 62.0], [40.0, 70.0], [32.0, 62.0], [40.0, 54.0]], speed: 3.43}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone03
    platform:
      kind: drone
      pose: {x: 24.4, y: 47.6, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[32.4, 55.6], [24.4, 63.6], [16.4, 55.6], [24.4, 47.6]], speed: 3.64}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone04
    platform:
      kind: drone
      pose: {x: 18.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[26.0, 40.0], [18.0, 48.0], [10.0, 40.0], [18.0, 32.0]], speed: 3.86}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone05
    platform:
      kind: drone
      pose: {x: 24.4, y: 16.4, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[32.4, 24.4], [24.4, 32.4], [16.4, 24.4], [24.4, 16.4]], speed: 4.07}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone06
    platform:
      kind: drone
      pose: {x: 40.0, y: 10.0, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[48.0, 18.0], [40.0, 26.0], [32.0, 18.0], [40.0, 10.0]], speed: 4.29}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: drone07
    platform:
      kind: drone
      pose: {x: 55.6, y: 16.4, z: 18, yaw: 0, pitch: -55}
      mobility: {kind: waypoints, waypoints: [[63.6, 24.4], [55.6, 32.4], [47.6, 24.4], [55.6, 16.4]], speed: 4.50}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 80}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: robot_a
    platform:
      kind: robot
      pose: {x: 5, y: 5, z: 1.2, yaw: 0, pitch: -5}
      mobility: {kind: waypoints, waypoints: [[35, 5], [35, 35], [5, 35]], speed: 1.0}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 70}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: robot_b
    platform:
      kind: robot
      pose: {x: 75, y: 75, z: 1.2, yaw: 0, pitch: -5}
      mobility: {kind: waypoints, waypoints: [[45, 75], [45, 45], [75, 45]], speed: 1.0}
      yaw_follows_heading: true
    camera: {fps: 5, width: 960, height: 720, hfov: 70}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  - id: relay
    platform:
      kind: mast
      pose: {x: 40, y: 40, z: 10, yaw: 45, pitch: -35}
    camera: {fps: 5, width: 960, height: 720, hfov: 90}
    detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}

network:
  topology: {kind: range, range_m: 40, period: 1.0}
  link:
    latency: 0.005
    jitter: {kind: uniform, max: 0.01}
    rate_bps: 1.0e6
    loss: {kind: gilbert_elliott_time, mean_good: 20, mean_bad: 3, loss_good: 0.02, loss_bad: 0.8}
  interface: {kind: shared, buffer_bytes: 65536, mtu_bytes: 1400, header_bytes: 28, fragment_header_bytes: 8}
  forwarding: {kind: flood, hop_limit: 3}
  delivery: {ttl: 10, hold_while_down: true}
  windows:
    - {kind: periodic, period: 10, open: 8}

# Every node tracks on the ground plane (docs/ground.md): each detection's foot point is
# back-projected through the platform's *estimated* pose (drones and robots: the default
# consumer GNSS + IMU error of simnet/pose_error.py; the mast: surveyed, exact), and a
# world-frame Kalman tracker with appearance re-identification keeps people through the
# drones' turns. `--set tracker.frame=image --set tracker.id=sort` gives the image-plane
# SORT baseline (add `--set tracker.params.motion_compensation=true` for camera-motion
# compensation).
tracker:
  id: appearance
  frame: ground
  params: {max_age: 4, min_hits: 2}   # 5 fps cameras

fusion:
  policy: orientation
  period_frames: 10       # a gallery batch every 2 s
  precision: fp16
  bins: 6
