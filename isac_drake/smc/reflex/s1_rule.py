"""The simplest rule that uses what the robot already knows: undo the hand's
own orientation (S1) relative to the pole taken as upright.

At the paper's upright pole, where the autonomy commands its own wrist
roll, S1 reports that roll (to 0.2 deg in the study's trials) before any
contact; this rule corrects by minus it and is the comparison a learned
reflex must beat there (autonomy.method !DecideByS1Rule). At a leaning pole
aimed at upright, S1 reads about 0 whatever the lean, and the rule does
nothing: what the robot cannot see, S1 cannot tell.

The same functions serve the supervisor online and any offline check.
Pure numpy + scipy.
"""

from __future__ import annotations

import numpy as np

from isac_drake.smc.reflex.labels import ORIENTATION, relative_misalignment

S1_RULE = "s1_rule"
TOLERANCE_DEG = 1.0
"""An axis is corrected when S1 reads more than this: 4.5 of S1's 0.22-deg
residual standard deviation against the actual roll (measured on the
lean world's teaching), so an aligned hand is left alone."""
END_SAMPLES = 10  # S1 over the episode's last samples (0.1 s at the bus's 100 Hz)


def s1_misalignment(samples, channel_names) -> np.ndarray:
    """(3,) [deg] the hand's roll, pitch, yaw relative to an upright pole, from
    the mean of S1's orientation over an episode's last END_SAMPLES raw bus
    samples (k, n_channels)."""
    from scipy.spatial.transform import Rotation

    X = np.atleast_2d(np.asarray(samples, dtype=float))
    if not len(X):
        raise ValueError("an episode without samples has no S1 orientation")
    names = list(channel_names)
    missing = [c for c in ORIENTATION if c not in names]
    if missing:
        raise ValueError(f"the bus lacks S1's {', '.join(missing)}")
    rpy = X[-END_SAMPLES:, [names.index(c) for c in ORIENTATION]]
    mean = Rotation.from_euler("xyz", rpy).mean().as_euler("xyz")
    return relative_misalignment(mean, (0.0, 0.0))


def s1_correction(misalignment_deg, tolerance_deg: float = TOLERANCE_DEG) -> np.ndarray:
    """(3,) [deg] the rule's correction: minus S1's reading on every axis
    that reads more than `tolerance_deg`, 0 elsewhere."""
    m = np.asarray(misalignment_deg, dtype=float)
    return np.where(np.abs(m) > tolerance_deg, -m, 0.0)
