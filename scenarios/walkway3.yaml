# walkway3 — three cameras with non-overlapping views along one walkway (the paper's
# DukeMTMC setting in miniature): people enter at either end of a 100 m walkway and are seen
# by camera A, later by B, later by C (or the reverse). Camera A watches the walkway from its
# north side, B stands at the middle looking east along it (it sees eastbound walkers from
# behind and westbound ones from the front), C watches from the south side, so each camera
# sees people from a different side. Which sharing policy gives one global identity per
# person, at what cost in bytes?
#
#     simnet run scenarios/walkway3.yaml --set fusion.policy=mean
name: walkway3
seed: 11
duration: 240

world:
  kind: walkway
  points: {west: [0, 20], east: [100, 20]}
  corridors: [{a: west, b: east, width: 4}]
  entries: [{point: west, rate: 0.06}, {point: east, rate: 0.06}]
  warm_up: 30
  appearance: {preset: pets-cnn}   # calibrated to a CNN's features of real crops (simnet.sensing.calibrated)

sensors:
  - id: cam_a
    platform: {kind: mast, pose: {x: 15, y: 31, z: 5, yaw: -90, pitch: -25}}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}
  - id: cam_b
    platform: {kind: mast, pose: {x: 38, y: 20, z: 5, yaw: 0, pitch: -30}}
    camera: {fps: 10, width: 1280, height: 720, hfov: 60}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}
  - id: cam_c
    platform: {kind: robot, pose: {x: 85, y: 9, z: 1.5, yaw: 90, pitch: -5}}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}

network:
  topology: {kind: full}
  link:
    latency: 0.05
    loss: {kind: bernoulli, p: 0.0}

tracker:
  id: sort
  params: {max_age: 5, min_hits: 2}

fusion:
  policy: orientation
  period_frames: 200        # one batch every 20 s
  precision: fp16
  bins: 6
  time_gating: true
  match_threshold: 0.6      # chosen on tuning seeds 101-102 (simnet study bandwidth; 0.2-0.8 tried)
  bin_distance: weighted
  refresh_every: 15
  cache_ttl_s: 120
