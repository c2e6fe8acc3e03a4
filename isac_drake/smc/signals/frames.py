"""The frame the SMC sees the arm in: S1's position relative to the fixation
target (the perceived pole at the grasp height), so that a classifier learns
how the hand moved toward the pole, not where the pole stood.

`prepare` (offline) and the supervisor (online) both go through
`relative_to_target`. Pure numpy.
"""

from __future__ import annotations

import numpy as np

ARM_POSITION = ("arm_x", "arm_y", "arm_z")  # S1's position channels


def relative_to_target(signals: np.ndarray, channel_names, target) -> np.ndarray:
    """signals (k, N) of the channels `channel_names` with the S1 position
    channels among them minus `target` [x y z] (a copy; others unchanged)."""
    out = np.array(signals, dtype=float, copy=True)
    names = tuple(channel_names)
    for axis, name in enumerate(ARM_POSITION):
        if name in names:
            out[:, names.index(name)] -= float(target[axis])
    return out
