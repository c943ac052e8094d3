"""Synthetic camera views and annotated videos.

- :mod:`.palette`: clothing colours from identity (front and back differ), box colours
  from global ids;
- :mod:`.figure`: articulated stick-and-torso figures in world coordinates;
- :mod:`.scene`: one camera's frame drawn with OpenCV where the pinhole model
  (:mod:`simnet.sensing.camera`) projects the people;
- :mod:`.annotate`: boxes coloured by global id, labels, a header line;
- :mod:`.runs` and :mod:`.video`: ``simnet render RUN_DIR``, one annotated video per camera.
"""
