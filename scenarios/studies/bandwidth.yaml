# bandwidth — the accuracy-vs-bandwidth study: how much multi-camera identity does each byte buy,
# at operating points chosen on tuning seeds, reported on disjoint test seeds?
#
#     simnet study bandwidth --out study-bandwidth            # full: about 1.5 h on 2 cores
#     simnet study bandwidth --out study-quick --quick        # smoke run (reduced grid)
#     simnet study bandwidth --out study-bandwidth --from-store   # report only, seconds
#
# Stage 1 tunes fusion.match_threshold per scenario and policy on the tuning seeds at the
# scenario's own setting (maximising mean online multi-camera IDF1); stage 2 sweeps every
# policy over its axes on the test seeds with the chosen threshold; the report draws each
# policy's Pareto frontier and the bytes to reach 95 % of the centralized reference.
# The run counts and the time arithmetic are in docs/study.md (`--dry-run` prints them).
name: bandwidth
reference: central             # one tracker over every camera's detections, when available
fallback_reference: detections # every detection's feature to every node (until then)
fraction: 0.95
seeds: [1, 2, 3, 4, 5]         # test seeds
tuning:
  seeds: [101, 102]            # disjoint from the test seeds
  metric: multicam_online_idf1
  params:
    default: {fusion.match_threshold: [0.2, 0.3, 0.4, 0.6, 0.8]}
    positions: {fusion.match_threshold: [0.1, 0.3, 0.5]}   # position term lies in [0, 0.5]
axes:
  bins: {key: fusion.bins, values: [2, 6]}             # the paper's 2 bins and its L = 6
  random_bins: {key: fusion.bins, values: [2]}         # the paper's random 2-bin control
  precision: {key: fusion.precision, values: [int8]}   # fp16 doubles the feature bytes
  period: {key: fusion.period_frames, values: [50, 200]}
policies:                      # policy: the axes it is swept over
  none: []
  central: [precision]         # sends every frame's detections: the period does not apply
  detections: [precision, period]
  full: []                     # fp16 at the scenario's period; the costliest policy to simulate
  mean: [precision, period]
  random: [random_bins, precision, period]
  orientation: [bins, precision, period]
  positions: [period]
scenarios:
  walkway3:
    file: ../walkway3.yaml
    axes: {precision: [fp16, int8]}   # the precision axis, swept on one scenario
    skip: [positions]          # image-plane trackers: no ground states to share
  campus:
    file: ../campus.yaml
    set: {duration: 200}       # shortened from 300 s so the study fits
    skip: [positions]
  plaza_overlap:
    file: ../plaza_overlap.yaml
    skip: [full]                  # full galleries: > 15 min per 60 s run here (every stored
                                  # feature against every other, 40 walkers x 5 cameras)
    set: {duration: 60}           # shortened from 90 s so the study fits
    axes: {period: [5, 20]}       # 5 fps: 1 and 4 s between batches
    quick_set: {duration: 30}     # 40 walkers, 5 cameras: the costliest scenario per second
quick:
  scenarios: [walkway3, plaza_overlap]   # walkway3 at its full 240 s, plaza_overlap at 30 s
  policies: [none, central, detections, mean, random, orientation, positions]   # not full
  seeds: [1, 2]
  tuning_seeds: [101]
  tuning_params:
    default: {fusion.match_threshold: [0.3, 0.75]}
    positions: {fusion.match_threshold: [0.1, 0.5]}
  axes: {precision: [int8]}
  corners: true                # every other axis and tuned list: first and last value only
