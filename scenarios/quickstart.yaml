# quickstart — the smallest complete simnet run.
#
# Three fixed mast cameras watch a 40 m x 30 m plaza where about 20 people walk between random
# waypoints. Each node tracks people in its own camera (SORT) and, every 10 frames, broadcasts
# the mean appearance gallery of its tracks to its neighbours on a ring network with 20 ms
# latency and 5 % loss; looks are the calibrated pets-cnn preset. Runs in well under 20 s on a
# 2-core machine:  simnet run scenarios/quickstart.yaml
name: quickstart
seed: 7
duration: 60            # simulated seconds

world:
  kind: walkers
  region: [0, 0, 40, 30]  # xmin, ymin, xmax, ymax in metres
  n_walkers: 20
  appearance: {preset: pets-cnn}   # calibrated to real crops (simnet.sensing.calibrated)

sensors:
  - id: cam_west
    platform:
      kind: mast
      pose: {x: -4, y: 15, z: 6, yaw: 0, pitch: -22}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.3}
  - id: cam_southeast
    platform:
      kind: mast
      pose: {x: 44, y: -4, z: 6, yaw: 143, pitch: -22}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.3}
  - id: cam_northeast
    platform:
      kind: mast
      pose: {x: 44, y: 34, z: 6, yaw: -143, pitch: -22}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.3}

network:
  topology: {kind: ring}
  link:
    latency: 0.02         # seconds
    loss: {kind: bernoulli, p: 0.05}

tracker:
  id: sort
  params: {max_age: 5, min_hits: 2}   # 10 fps cameras: coast through short misses

fusion:
  policy: mean
  period_frames: 10
