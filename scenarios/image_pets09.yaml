# image_pets09 — single-camera tracking on PETS09-S2L1 (795 frames at 7 fps, 768x576) with real appearance: every
# recorded detection's re-ID feature is computed from its own crop of the video and its
# keypoints by BlazePose, instead of synthetic looks keyed to the ground-truth identity.
#
# One camera replays the public detections (det/det.txt), false positives included (each gets
# the feature of whatever its box shows), with the paper's RBPF (position + orientation
# bins). Features and keypoints are computed once per sequence, embedder and weights, with a
# progress bar, and cached under $SIMNET_CACHE (default ~/.cache/simnet); the vision extra
# is needed. The colour-histogram embedder needs no weights; a trained CNN is
#     --set sensors[0].appearance.embedder=cnn --set sensors[0].appearance.weights=W.pt
# (train one with `simnet embedder train`). Compare with synthetic appearance by
#     --set sensors[0].appearance.kind=model
# (then the looks are the colour-hist preset, calibrated to these features on PETS09-S2L1).
#
#     simnet run scenarios/image_pets09.yaml --set tracker.id=pos-mean
name: image_pets09
seed: 1
duration: 120

world:
  kind: dataset
  format: mot
  sequence: mot15/PETS09-S2L1
  appearance: {preset: colour-hist}   # used only by --set sensors[0].appearance.kind=model

sensors:
  - id: cam
    source: {detections: det}
    detector: {feature_dim: 192}      # the colour histogram's dimension
    appearance: {kind: image, embedder: colour_hist, camera_shift: 0.0}

tracker:
  id: pos-ori

fusion:
  policy: none               # one camera: nothing to share
