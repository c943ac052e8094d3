"""Evaluation of run outputs: MOT metrics (TrackEval-exact), multi-camera identity, re-ID,
communication, figures and reports. A pure library: reads arrays and run folders, never the
engine (imports ``trackers.types`` at most)."""
