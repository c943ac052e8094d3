"""Output track ids that stay stable when a multi-hypothesis tracker changes its mind.

A multi-hypothesis tracker (the RBPF) reports, each frame, the tracks of its currently most
likely hypothesis. Its tracks carry internal *labels* (one per birth, shared by every
hypothesis that made the same birth), but when the most likely hypothesis changes, a person
may carry a different label there. :class:`StableIds` turns labels into output ids:

1. a label already mapped to an output id keeps it (unless another track claimed that id
   first this frame);
2. a track whose label has no id yet inherits, by Hungarian matching on box IoU
   (``>= iou_threshold``), the id of a track reported in the previous frame that is missing
   now — the same person seen through the new hypothesis;
3. otherwise it gets a fresh id (1, 2, …).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from trackers.geometry import iou_matrix


class StableIds:
    """Maps per-frame track labels to stable, 1-based output ids.

    Parameters
    ----------
    iou_threshold : float
        Minimum IoU for an unmapped track to inherit a vanished id.
    """

    def __init__(self, iou_threshold: float = 0.5) -> None:
        self.iou_threshold = float(iou_threshold)
        self.reset()

    def reset(self) -> None:
        """Forget every mapping; ids restart at 1."""
        self._label_to_id: dict[int, int] = {}
        self._prev_ids = np.zeros(0, np.int64)
        self._prev_boxes = np.zeros((0, 4))
        self._next_id = 1

    def assign(self, labels: np.ndarray, boxes: np.ndarray) -> np.ndarray:
        """Output ids of this frame's reported tracks.

        Parameters
        ----------
        labels : ndarray, shape (k,), int64
            Internal labels, unique within the frame.
        boxes : ndarray, shape (k, 4)
            Reported ltwh boxes.

        Returns
        -------
        ndarray, shape (k,), int64
            Output ids, unique within the frame.
        """
        labs = np.asarray(labels, np.int64).tolist()
        known = self._label_to_id
        claimed: set[int] = set()
        out: list[int] = []
        todo = []
        for i, lab in enumerate(labs):
            oid = known.get(lab, -1)
            if oid < 0 or oid in claimed:
                todo.append(i)
                oid = -1
            else:
                claimed.add(oid)
            out.append(oid)
        ids = np.array(out, np.int64)
        if todo:
            self._inherit(ids, np.array(todo, np.int64), boxes, claimed)
            for i in todo:
                if ids[i] < 0:
                    ids[i] = self._next_id
                    self._next_id += 1
            out = ids.tolist()
        known.update(zip(labs, out, strict=True))
        self._prev_ids, self._prev_boxes = ids.copy(), np.array(boxes, np.float64)
        return ids

    def forget(self, labels: np.ndarray) -> None:
        """Drop the mappings of labels that no hypothesis holds any more."""
        for lab in np.asarray(labels, np.int64).tolist():
            self._label_to_id.pop(lab, None)

    def retain(self, labels: np.ndarray) -> None:
        """Drop the mappings of every label not in ``labels`` (those some hypothesis holds)."""
        keep = set(np.asarray(labels, np.int64).tolist())
        for lab in [lab for lab in self._label_to_id if lab not in keep]:
            del self._label_to_id[lab]

    def mapping(self) -> dict[int, int]:
        """A copy of the current label → output id map."""
        return dict(self._label_to_id)

    def known_labels(self) -> np.ndarray:
        """Labels currently mapped to an output id."""
        return np.fromiter(self._label_to_id, np.int64, len(self._label_to_id))

    def _inherit(
        self, ids: np.ndarray, todo: np.ndarray, boxes: np.ndarray, claimed: set[int]
    ) -> None:
        free = np.array([oid not in claimed for oid in self._prev_ids.tolist()], dtype=bool)
        if not free.any():
            return
        cand_ids, cand_boxes = self._prev_ids[free], self._prev_boxes[free]
        iou = iou_matrix(np.asarray(boxes)[todo], cand_boxes)
        rows, cols = linear_sum_assignment(-iou)
        for r, c in zip(rows, cols, strict=True):
            if iou[r, c] >= self.iou_threshold:
                ids[todo[r]] = cand_ids[c]
