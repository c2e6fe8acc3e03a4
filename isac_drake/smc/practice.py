"""Practice: the misalignment estimate learned again from the teaching
trials and the robot's own reaches at known leans.

The operator's teaching differs from what the autonomy does: he approaches
at his own speed (drawn from 15-30 mm/s) and stops on a felt force change
after a reaction delay; the autonomy plays the motor program's mean speed
and stops on a learned event. Reaches the autonomy made on its own at a
jig's known leans, which nothing corrected (e.g. the lean world's sweeps),
carry the episodes it will meet, labelled as the teaching is (S1 at the
pre-grasp pose relative to the jig's lean, `reflex.labels`). `with_practice`
adds them to the estimate's training set and to the acceptance windows'
outcomes; the classifiers, the events and the motor program stay the
teaching's. Every episode is resampled to the model's own length, so the
supervisor's online features are those the estimate learned from.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from isac_drake.smc.model import LearningError, SmcModel
from isac_drake.smc.reflex.estimator import ESTIMATE_CHANNELS, fit_misalignment
from isac_drake.smc.reflex.labels import measured_misalignment, symmetry_of
from isac_drake.smc.reflex.window import WindowError, fit_windows
from isac_drake.smc.signals.features import prepare


def usable_practice(trials) -> list:
    """The practice trials an estimate can learn from: a reach was made (the
    pole found, the servo not lost). Raises LearningError for a trial the
    reflex acted on (its episodes are not its first error's)."""
    trials = [t for t in trials if t.pole_found and not t.servo_lost]
    acted = [t.trial_id for t in trials if t.draws.get("reflex", False)]
    if acted:
        raise LearningError(f"{len(acted)} practice trial(s) were corrected by the reflex (e.g. "
                            f"{acted[0]}): practise with the reflex off")
    return trials


def with_practice(model: SmcModel, teaching, practice) -> SmcModel:
    """`model` (learned from `teaching`) with its misalignment estimate and
    acceptance windows learned from `teaching` and `practice` together."""
    practice = usable_practice(practice)
    if not practice:
        return model
    episode = model.classifier_episode
    K = model.lengths[episode]
    X, ordered = [], []
    for group in (list(teaching), practice):
        data = prepare(group, episode, K_p=K, channels=ESTIMATE_CHANNELS)
        by_id = {t.trial_id: t for t in group}
        X.append(data.X)
        ordered += [by_id[i] for i in data.trial_ids]
    angles = np.array([measured_misalignment(t) for t in ordered])
    held = np.array([bool(t.outcome.success) for t in ordered])
    estimator = fit_misalignment(np.concatenate(X), angles, symmetry_deg=symmetry_of(ordered))
    try:
        windows, problem = fit_windows(angles, held, estimator.cv_residuals_deg), ""
    except WindowError as e:
        windows, problem = None, str(e)
    return dataclasses.replace(model, misalignment=estimator, windows=windows,
                               reflex_problem=problem, teaching_outcomes=held,
                               outcome_trials=len(practice))
