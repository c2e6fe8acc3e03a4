"""Characteristic signals that follow the pole: one lag-0 classifier per
teaching position, blended at the fixation target.

The SMC taught at one position does not carry over unchanged to another:
the arm meets the pole in another configuration, with another compliance,
and the wrist F/T of the same reach outcome changes shape. As the group's
Robonaut work blended motor programs taught at 9 locations ("Verbs and
Adverbs"), the model keeps the lag-0 templates of each teaching position
and scores an observation against those of the nearest positions, weighted
by inverse distance to where fixation put the pole. Measured on the
open-world dataset (each position left out in turn): see the experiment's
report. Pure numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NEAREST = 3  # teaching positions blended
MIN_DISTANCE_M = 0.005  # a target on a teaching position: that one counts most, not alone


@dataclass
class LocalTemplates:
    """positions (P, 2) [m]; classifiers: P fitted lag-0 classifiers over the
    model's classifier channels and K_p, in the order of positions."""

    positions: np.ndarray
    classifiers: list

    def weights(self, target_xy) -> tuple[np.ndarray, np.ndarray]:
        """(indices, weights) of the nearest teaching positions to target_xy."""
        d = np.hypot(*(self.positions - np.asarray(target_xy, float)[:2]).T)
        near = np.argsort(d, kind="stable")[:NEAREST]
        w = 1.0 / np.maximum(d[near], MIN_DISTANCE_M)
        return near, w / w.sum()

    def decision_function(self, observation: np.ndarray, target_xy) -> tuple[np.ndarray, np.ndarray]:
        """(classes, scores (n, C)) of the blended classifiers."""
        near, w = self.weights(target_xy)
        classes = self.classifiers[near[0]].classes_
        scores = sum(wi * self._aligned(self.classifiers[i], observation, classes)
                     for i, wi in zip(near, w))
        return classes, scores

    @staticmethod
    def _aligned(classifier, observation, classes) -> np.ndarray:
        s = classifier.decision_function(observation)
        order = [list(classifier.classes_).index(c) for c in classes]
        return s[:, order]


def teaching_groups(trials, min_per_category: int) -> dict[tuple[float, float], list]:
    """The trials by the pole position they were taught at, keeping the
    positions with every category at least min_per_category times (an
    empty dict for trials at fewer than 2 positions, or without poles)."""
    groups: dict[tuple[float, float], list] = {}
    for t in trials:
        if t.pole is None:
            return {}
        key = (round(t.pole.true_xy[0], 6), round(t.pole.true_xy[1], 6))
        groups.setdefault(key, []).append(t)
    categories = {t.category for t in trials}
    full = {k: ts for k, ts in groups.items()
            if all(sum(t.category == c for t in ts) >= min_per_category for c in categories)}
    return full if len(full) >= 2 else {}
