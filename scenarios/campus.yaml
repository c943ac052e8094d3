# campus — a Duke-like campus with three non-overlapping cameras (the paper's multi-camera
# setting, DukeMTMC cameras 2, 5, 7, rebuilt synthetically since DukeMTMC is withdrawn).
#
# The default walkway map (simnet.world.config.WalkwayWorldConfig): an east-west walkway from
# `west` (0, 20) to `east` (90, 20) with two crossing north-south walkways at x = 25 and
# x = 60; people arrive at the six ends by Poisson processes (0.05 /s each), walk to another end
# and leave. Three cameras with disjoint fields of view:
#   - cam_mast_w: a high mast (10 m, 40 degrees down) over the west walkway, seen from the north;
#   - cam_mast_c: a high mast (10 m) over the central walkway between the two crossings, seen
#     from the south;
#   - cam_robot_e: a ground robot (camera 1.2 m high, nearly level) parked beside the east
#     walkway, looking north across it: large, oblique, often occluded views.
# A person crossing the campus is seen by one camera, then, after a gap, by another, from a
# different side; fusion every T = 100 frames (10 s) over a full network must join the tracks.
# The study (simnet study paper) runs every sharing policy on it: IDF1 / IDP / IDR and bytes
# per node per second (the paper's Table II layout).
#
#     simnet run scenarios/campus.yaml --set fusion.policy=mean
name: campus
seed: 5
duration: 300

world:
  kind: walkway            # default map: the campus (8 points, 7 corridors, 6 entries)
  warm_up: 60
  appearance: {preset: pets-cnn}   # calibrated to a CNN's features of real crops (simnet.sensing.calibrated)

sensors:
  - id: cam_mast_w
    platform: {kind: mast, pose: {x: 12, y: 32, z: 10, yaw: -90, pitch: -40}}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}
  - id: cam_mast_c
    platform: {kind: mast, pose: {x: 43, y: 8, z: 10, yaw: 90, pitch: -40}}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}
  - id: cam_robot_e
    platform: {kind: robot, pose: {x: 78, y: 11, z: 1.2, yaw: 90, pitch: -3}}
    camera: {fps: 10, width: 1280, height: 720, hfov: 70}
    detector: {p_detect: 0.85, box_noise: 0.06, clutter_rate: 0.3}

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
  period_frames: 100        # one batch every 10 s
  precision: fp16
  bins: 6
  time_gating: true         # views do not overlap
  match_threshold: 0.2      # chosen on tuning seeds 101-102 (simnet study bandwidth; 0.2-0.8 tried):
                            # no threshold beat no sharing online here; the tie goes to the lowest
  bin_distance: weighted
  refresh_every: 15
  cache_ttl_s: 120
