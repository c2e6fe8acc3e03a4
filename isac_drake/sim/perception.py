"""Where the pole is, as the robot's head would tell it.

ISAC's head camera is not modelled yet: fixation takes the pole's pose from
the scene and adds estimation noise. Anything with `estimate(rng)` returning
a `PoleEstimate` can replace it (e.g. a camera-based estimator).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class PoleEstimate:
    position: np.ndarray  # a point on the pole's (vertical) axis, world frame [m]


class PoleEstimator(Protocol):
    def estimate(self, rng: np.random.Generator) -> PoleEstimate: ...


@dataclass(frozen=True)
class ScenePoleEstimator:
    """The true pole position plus isotropic gaussian error (std_m per axis)."""

    true_position: tuple[float, float, float]
    std_m: float

    def estimate(self, rng: np.random.Generator) -> PoleEstimate:
        return PoleEstimate(np.asarray(self.true_position, float) + rng.normal(0.0, self.std_m, 3))
