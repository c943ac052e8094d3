# paper_single — the paper's Table I: the four RBPF presets on PETS09-S2L1, ADL-Rundle-8 and
# Venice-2 from the public detections, 5 seeds each (the particle filter is stochastic):
# 4 presets x 3 sequences x 5 seeds = 60 runs (a few minutes on 2 cores).
#
#     simnet sweep scenarios/sweeps/paper_single.yaml --export
#     simnet plot sweeps/paper_single --x tracker.id --y cam_IDF1 --hue world.sequence
#
# The sequence and the duration advance together (zip). `simnet study paper` produces the
# same table from one seed in the paper's layout. The appearance (world.appearance and
# sensors[0].appearance of the base) is calibrated to a CNN's features of the real
# PETS09-S2L1 crops (simnet.sensing.calibrated.CALIBRATED_PETS_CNN; reproduce with
# `python -m simnet.vision.calibrate --work runs/calibrate`) and used on all three sequences.
name: paper_single
base: ../paper_single_pets09.yaml
grid:
  tracker.id: [reid-mean, reid-ori, pos-mean, pos-ori]
zip:
  - world.sequence: [mot15/PETS09-S2L1, mot15/ADL-Rundle-8, mot15/Venice-2]
    duration: [120, 25, 25]
seeds: 5
