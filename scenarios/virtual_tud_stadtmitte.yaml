# virtual_tud_stadtmitte — a virtual multi-camera network cut from one real recording: the
# MOTChallenge 2D MOT 2015 sequence TUD-Stadtmitte (ground truth and public detections) is split into
# 3 vertical strips of the image, each strip a virtual camera (sensors[i].source.split, 10 %
# overlap between neighbours, a box belongs to a strip when half of it is inside). People
# walking across the scene leave one camera and enter the next, with real trajectories, real
# detector errors (det.txt replay) and the identities of gt.txt behind them; appearance is
# synthetic (world.appearance: per identity, orientation-dependent, calibrated to a CNN's
# features of the real PETS09-S2L1 crops). Which sharing policy
# joins the strips' tracks into one identity per person, at what cost in bytes?
#
# The sequence is resolved under the data root ($SIMNET_DATA, default ../shared/data).
#
#     simnet run scenarios/virtual_tud_stadtmitte.yaml --set fusion.policy=mean
name: virtual_tud_stadtmitte
seed: 2
duration: 8            # the whole sequence (replay stops at its last frame)

world:
  kind: dataset
  format: mot
  sequence: mot15/TUD-Stadtmitte
  appearance: {preset: pets-cnn}   # calibrated to a CNN's features of real crops (simnet.sensing.calibrated)

sensors:
  - id: strip0
    source: {detections: det, split: {count: 3, index: 0, overlap: 0.1, axis: x}}
  - id: strip1
    source: {detections: det, split: {count: 3, index: 1, overlap: 0.1, axis: x}}
  - id: strip2
    source: {detections: det, split: {count: 3, index: 2, overlap: 0.1, axis: x}}

network:
  topology: {kind: line}      # neighbouring strips talk; the outer ones through the middle
  link: {latency: 0.02, loss: {kind: bernoulli, p: 0.02}}
  forwarding: {kind: flood, hop_limit: 2}

tracker:
  id: sort
  params: {max_age: 5, min_hits: 2}

fusion:
  policy: orientation
  period_frames: 10
  bins: 6
  precision: fp16
