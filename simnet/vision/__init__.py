"""The image path (the ``simnet[vision]`` extra): real frames, crops, pose, re-ID embedders.

Everything heavy (OpenCV, torch, mediapipe) is imported lazily, inside the functions that
need it, through :mod:`simnet.vision.deps`; importing this package and its light modules
costs nothing without the extra installed.

Modules
-------
deps        lazy imports with one clear error when the extra is missing
frames      MOTChallenge image folders and videos read with OpenCV
crops       box margins, clipping, batched crops and their inverse transforms
boxes       gt.txt / det.txt rows as crop requests (frame, row, id, box)
pose        shoulders and hips from BlazePose (mediapipe 0.10.14) in the S2T layout
embedders   re-ID embedders behind one interface: ``color-hist``, ``torch``, user weights
training    training the project's CNN on ground-truth crops (``simnet embedder train``)
cache       the per-detection feature file (Parquet keyed by frame and row)
extract     ``simnet features extract``: boxes through pose and embedder once, cached
render      synthetic camera views and annotated videos of runs (``simnet render``)
rendered    the image path on synthetic worlds: features measured on rendered frames
study       the re-ID study on PETS09-S2L1 (the paper's Fig. 3)
"""
