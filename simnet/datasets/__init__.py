"""Recorded data as simulator input: MOTChallenge (MOT15/16/17) folders, multi-camera folders,
DukeMTMC ``trainval.mat``, generic CSV, virtual cameras cut from one view, IoU identity
assignment of replayed detections, motion-based orientation, precomputed feature files.

Paths are resolved under a data root (:mod:`simnet.datasets.root`); everything is loaded into
:class:`~simnet.datasets.tables.Sequence` objects (one per camera) by
:func:`simnet.datasets.loader.load_dataset`.
"""
