# bandwidth — accuracy against bandwidth: how much multi-camera identity does each byte buy?
#
# The walkway3 scenario (three non-overlapping cameras along one walkway) swept over what a
# node sends: the sharing policy, the number of orientation / random bins L, the feature
# precision on the wire and the gallery period T (frames between batches), shortened to 120 s:
# 3 policies x 3 bin counts x 3 precisions x 3 periods x 5 seeds = 405 runs (about 1 hour on
# 2 cores; use a Dask cluster: --address tcp://host:8786). The mean policy ignores `bins`,
# so its three bin settings are repeats (kept so the grid stays a product).
#
#     simnet sweep scenarios/sweeps/bandwidth.yaml --export
#     simnet plot sweeps/bandwidth --figure pareto     # per-policy frontiers, online and final
#
# The full study (every policy, thresholds tuned on separate seeds, walkway3, campus and
# plaza_overlap, bytes to reach 95 % of centralized) is `simnet study bandwidth`
# (scenarios/studies/bandwidth.yaml, docs/study.md). This sweep keeps the file's threshold.
name: bandwidth
base: ../walkway3.yaml
set:
  duration: 120
grid:
  fusion.policy: [mean, random, orientation]
  fusion.bins: [2, 4, 8]
  fusion.precision: [fp32, fp16, int8]
  fusion.period_frames: [50, 100, 200]
seeds: 5
