# paper_single_adl_rundle8 — the paper's single-camera tracking study (Table I) on ADL-Rundle-8
# (MOTChallenge 2D MOT 2015, 654 frames at 30 fps).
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
# identity it overlaps (no image crops). The appearance is calibrated to a real re-ID network:
# the project's CNN, trained on TUD-Campus + TUD-Stadtmitte, on the real PETS09-S2L1 crops
# (identity, orientation, a look drift correlated over seconds, white noise and the
# effective dimensions, fitted by moment matching; simnet.sensing.calibrated). On PETS09-S2L1
# the synthetic looks are still easier to tell apart than the CNN's (re-ID rank-1 of a mean
# gallery about 89 % against 69 %: real people in similar clothes, occlusions). All four
# presets: scenarios/sweeps/paper_single.yaml, or `simnet study paper`.
#
# The sequence is resolved under the data root ($SIMNET_DATA, default ../shared/data).
#
#     simnet run scenarios/paper_single_adl_rundle8.yaml --set tracker.id=reid-mean
name: paper_single_adl_rundle8
seed: 1
duration: 25            # covers the whole sequence

world:
  kind: dataset
  format: mot
  sequence: mot15/ADL-Rundle-8
  # Identity looks calibrated to the TUD-trained CNN's features of the real PETS09-S2L1
  # crops (simnet.sensing.calibrated: identity, orientation facets, drift, noise, spectra);
  # reproduce the fit with
  #     python -m simnet.vision.calibrate --work runs/calibrate
  appearance: {preset: pets-cnn}

sensors:
  - id: cam
    source: {detections: det}
    appearance: {camera_shift: 0.0}  # one camera: no colour shift (noise: the preset's)

tracker:
  id: pos-ori

fusion:
  policy: none               # one camera: nothing to share
