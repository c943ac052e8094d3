# paper_single_pets09 — the paper's single-camera tracking study (Table I) on PETS09-S2L1
# (MOTChallenge 2D MOT 2015, 795 frames at 7 fps).
#
# One camera replays the sequence's public detections (det/det.txt) and is scored against
# gt/gt.txt (CLEAR MOT and identity metrics at IoU 0.5: IDF1, IDP, IDR, FP, FN, IDs, MOTA,
# MOTP in metrics.json). The tracker is the Rao-Blackwellized particle filter with one of the
# paper's four presets (20 particles, 6 orientation bins):
#   reid-mean  appearance only, mean gallery        ("Only reID")
#   reid-ori   appearance only, orientation bins    ("Only reID with Ori.")
#   pos-mean   position + mean gallery              ("Pos. + Avg. reID")
#   pos-ori    position + orientation bins          ("Pos. + reID with Ori.")
# Differences from the paper: the public detections (not Mask R-CNN at confidence 0.91), and
# synthetic appearance features and keypoints given to each detection from the ground-truth
# identity it overlaps (world.appearance; no image crops), so appearance here is cleaner than a
# real re-ID network's. All four presets: scenarios/sweeps/paper_single.yaml, or
# `simnet study paper`.
#
# The sequence is resolved under the data root ($SIMNET_DATA, default ../shared/data).
#
#     simnet run scenarios/paper_single_pets09.yaml --set tracker.id=reid-mean
name: paper_single_pets09
seed: 1
duration: 120            # covers the whole sequence

world:
  kind: dataset
  format: mot
  sequence: mot15/PETS09-S2L1

sensors:
  - id: cam
    source: {detections: det}

tracker:
  id: pos-ori

fusion:
  policy: none               # one camera: nothing to share
