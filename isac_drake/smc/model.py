"""The SMC model: what the robot learned from its teleoperated trials.

A model holds, per episode of the task, its duration-normalized length K_p,
its salient channels and the characteristic signals of every category; and,
for the classifier episode (a pre-grasp episode by default), the fitted
classifiers of every method on the chosen signal set; and the learned
sensory events and motor program the autonomous controller plays.
`observation` is the one function that turns an episode's raw samples into
what the classifiers see: the supervisor calls it online, the evaluation
offline. The model's file is `isac_drake.smc.model_file`.

Pure numpy/scipy + scikit-learn: no pydrake.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from isac_drake.errors import IsacError
from isac_drake.smc.classifiers.local_templates import LocalTemplates, teaching_groups
from isac_drake.smc.classifiers.methods import METHODS
from isac_drake.smc.events import SensoryEvent, learn_events
from isac_drake.smc.motor_program import MotorProgram, learn_motor_program
from isac_drake.smc.reflex.estimator import (
    AXES, ESTIMATE_CHANNELS, MisalignmentEstimator, fit_misalignment)
from isac_drake.smc.reflex.labels import measured_misalignment, symmetry_of
from isac_drake.smc.reflex.verdict import Verdict, decide, noise_floor, observable
from isac_drake.smc.reflex.window import AcceptanceWindows, WindowError, fit_windows
from isac_drake.smc.signals.characteristic import characteristic_signals
from isac_drake.smc.signals.episodes import check_sequences
from isac_drake.smc.signals.features import episode_features, prepare
from isac_drake.smc.signals.frames import relative_to_target
from isac_drake.smc.signals.normalization import standardize
from isac_drake.smc.signals.salience import salience_scores, select_salient
from isac_drake.smc.signals.signal_sets import signal_set as signal_set_channels

__all__ = [
    "DEFAULT_EPISODE", "DEFAULT_SIGNAL_SET", "MIN_TRIALS_PER_CATEGORY",
    "ChannelMismatchError", "LearningError", "NoMotorProgramError",
    "SmcModel", "learn", "require_autonomy", "with_outcomes",
]

DEFAULT_EPISODE = "stop"  # the hand rests against the pole, before the grasp
DEFAULT_SIGNAL_SET = "ft6+xyz"
MIN_TRIALS_PER_CATEGORY = 2
LEARNING_VERSION = 3
"""Raised whenever `learn` makes something else of the same trials (2: the
learned events' fallback to a feature most trials show; 3: the misalignment
labels from S1 and the jig, reflex/labels.py), so that a resumed
study learns again (studies/learning_cache.py)."""


class ChannelMismatchError(IsacError, ValueError):
    """The model was learned on other channels than the data has."""


class LearningError(IsacError, ValueError):
    """Trials that cannot teach a model (too few, or asked for an episode,
    a length or a signal set they do not have); the message says what to do."""


class NoMotorProgramError(IsacError, ValueError):
    """A model that cannot drive an autonomous run: it has no motor program."""


@dataclass
class SmcModel:
    channel_names: tuple[str, ...]
    channel_units: tuple[str, ...]
    episode_states: tuple[str, ...]
    lengths: dict[str, int]
    salient: dict[str, tuple[str, ...]]
    characteristic: dict[str, dict[int, np.ndarray]]
    classifier_episode: str
    signal_set: str
    classifier_channels: tuple[str, ...]
    classifiers: dict = field(default_factory=dict)
    smoothed: bool = True
    factors: dict[str, np.ndarray] = field(default_factory=dict)  # per episode: (U, D) per trial
    events: dict[str, SensoryEvent] = field(default_factory=dict)  # state -> how it ends
    program: MotorProgram | None = None
    program_problem: str = ""  # why there is no motor program
    # (file name, problem) of the dataset's trial files left out by --skip-invalid
    skipped_trials: tuple[tuple[str, str], ...] = ()
    # lag0 per teaching position, blended at the fixation target (None: one pole)
    local: LocalTemplates | None = None
    # the misalignment estimate learned from the trials' actual roll, pitch
    # and yaw, and the acceptance windows from their outcomes (smc/reflex/)
    misalignment: MisalignmentEstimator | None = None
    windows: AcceptanceWindows | None = None
    reflex_problem: str = ""  # why the model has no estimate or no windows
    teaching_outcomes: np.ndarray | None = None  # held, per trial of misalignment.angles_deg
    outcome_trials: int = 0  # trials besides the teaching ones the windows learned from
    taught_on: str = ""  # the object taught on ("pole, 20 mm radius"; "": not recorded)

    @property
    def categories(self) -> tuple[int, ...]:
        return tuple(sorted(self.characteristic[self.classifier_episode]))

    def check_channels(self, channel_names) -> None:
        """Raises ChannelMismatchError naming the differing channels."""
        have, want = tuple(channel_names), self.channel_names
        if have == want:
            return
        missing = [c for c in want if c not in have]
        extra = [c for c in have if c not in want]
        parts = []
        if missing:
            parts.append(f"missing {', '.join(missing)}")
        if extra:
            parts.append(f"unexpected {', '.join(extra)}")
        if not parts:
            parts.append("same channels in another order")
        raise ChannelMismatchError(
            "the data's channels differ from the SMC model's: " + "; ".join(parts))

    def features(self, signals: np.ndarray, target=(0.0, 0.0, 0.0)) -> np.ndarray:
        """An episode's raw bus samples (k, n_bus_channels) -> its classifier
        channels (1, n_classifier_channels, K_p) in their units: S1's position
        relative to the fixation `target` [x y z] (as `prepare` does),
        resampled and smoothed."""
        cols = [self.channel_names.index(c) for c in self.classifier_channels]
        relative = relative_to_target(signals, self.channel_names, target)
        return episode_features(relative[:, cols],
                                self.lengths[self.classifier_episode], self.smoothed)[None]

    def observation(self, signals: np.ndarray, target=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The classifier input (1, n_classifier_channels, K_p): `features`,
        centred and energy-normalized per channel."""
        return standardize(self.features(signals, target))

    def classify(self, signals: np.ndarray, method: str = "lag0", target=None):
        """(category, {category: score}) for one episode's raw samples; S1
        relative to the fixation `target` [x y z] (None: the world origin),
        where lag0 also blends the templates of the teaching positions
        nearest to it (when the model has them)."""
        observation = self.observation(signals, (0.0, 0.0, 0.0) if target is None else target)
        return self.classify_observation(observation, method, target=target)

    def classify_observation(self, observation: np.ndarray, method: str = "lag0", *,
                             target=None):
        """`classify` of an `observation()` already made."""
        if method == "lag0" and self.local is not None and target is not None:
            classes, scores = self.local.decision_function(observation, target)
            scores = scores[0]
        else:
            model = self.classifiers[method]
            classes, scores = model.classes_, model.decision_function(observation)[0]
        best = int(np.argmax(scores))
        return int(classes[best]), {int(c): float(s) for c, s in zip(classes, scores)}

    def estimate_features(self, signals: np.ndarray, target=(0.0, 0.0, 0.0)) -> np.ndarray:
        """An episode's raw bus samples (k, n_bus_channels) -> the
        misalignment estimator's channels (1, len(ESTIMATE_CHANNELS), K_p),
        S1 relative to the fixation `target`, resampled and smoothed."""
        cols = [self.channel_names.index(c) for c in ESTIMATE_CHANNELS]
        relative = relative_to_target(signals, self.channel_names, target)
        return episode_features(relative[:, cols],
                                self.lengths[self.classifier_episode], self.smoothed)[None]

    def estimate(self, estimate_features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(roll, pitch, yaw) [deg] of an episode's `estimate_features()` and
        the half-widths of their 90 % intervals."""
        if self.misalignment is None:
            raise NoMotorProgramError(f"the SMC model has no misalignment estimate "
                                      f"({self.reflex_problem or 'unknown'})")
        return self.misalignment(estimate_features)

    def observable_axes(self) -> tuple[bool, ...]:
        """Per axis of AXES: judged and corrected by the verdict (`observable`)."""
        if self.misalignment is None or self.windows is None:
            return (False,) * len(AXES)
        return observable(self.misalignment, self.windows)

    def verdict(self, estimates_deg, half_widths_deg, applied_deg, *, judged=None,
                floor_deg=None) -> Verdict:
        """`reflex.verdict.decide` with this model's windows (see there);
        `judged` and `floor_deg` default to `observable_axes()` and
        `noise_floor()`, which a caller deciding often computes once."""
        if self.windows is None:
            raise NoMotorProgramError(f"the SMC model has no acceptance window "
                                      f"({self.reflex_problem or 'unknown'})")
        return decide(estimates_deg, half_widths_deg, applied_deg, windows=self.windows,
                      judged=self.observable_axes() if judged is None else judged,
                      floor_deg=self.noise_floor() if floor_deg is None else floor_deg,
                      period_deg=(0.0, 0.0, self.misalignment.symmetry_deg))

    def noise_floor(self) -> np.ndarray:
        """(3,) the smallest correction worth a re-approach (`reflex.verdict.noise_floor`)."""
        return noise_floor(self.misalignment, self.windows)



def learn(trials, episode: str = DEFAULT_EPISODE, signal_set: str = DEFAULT_SIGNAL_SET,
          *, methods=None, salience_threshold: float = 0.5,
          lengths: dict | None = None, reflex: bool = True) -> SmcModel:
    """Acquires the SMC parameters from teleoperated trials. `lengths` sets
    K_p of some episodes (state -> samples); the others default to the
    median episode length across the trials. reflex=False leaves out the
    misalignment estimate and its windows (a model that only classifies:
    the estimate's cross-validated fits are most of learning's time)."""
    trials = list(trials)
    requested = dict(lengths or {})
    if not trials:
        raise LearningError("no trials to learn from")
    counts = {}
    for t in trials:
        counts[t.category] = counts.get(t.category, 0) + 1
    few = {c: n for c, n in counts.items() if n < MIN_TRIALS_PER_CATEGORY}
    if len(counts) < 2 or few:
        raise LearningError(
            f"too few trials to learn from: {dict(sorted(counts.items()))} per category; "
            f"record at least {MIN_TRIALS_PER_CATEGORY} trials in each of at least 2 "
            "categories (isac-smc teleop --trials-per-category N)")
    taught_on = taught_object(trials)
    states = check_sequences(trials)
    if episode not in states:
        raise LearningError(f"episode {episode!r} is not one of {', '.join(states)}")
    names = trials[0].channel_names
    lengths, salient, characteristic = {}, {}, {}
    data_for = {}
    unknown = set(requested) - set(states)
    if unknown:
        raise LearningError(f"lengths given for unknown episode(s) {', '.join(sorted(unknown))}")
    factors = {}
    for state in states:
        data = prepare(trials, state, K_p=requested.get(state))
        factors[state] = np.column_stack([data.up, data.down])
        scores = salience_scores(data.X, data.y)
        lengths[state] = data.K_p
        salient[state] = select_salient(scores, names, salience_threshold)
        characteristic[state] = {int(c): chi for c, chi in
                                 characteristic_signals(data.X, data.y, center=True).items()}
        data_for[state] = data
    channels = tuple(signal_set_channels(signal_set, names, salient=salient[episode]))
    if not channels:
        raise LearningError(f"signal set {signal_set!r} selects no channel for episode {episode!r}")
    data = data_for[episode]
    cols = [names.index(c) for c in channels]
    X = standardize(data.X[:, cols])
    methods = dict(methods or METHODS)
    methods.setdefault("lag0", METHODS["lag0"])  # the supervisor records its scores
    fitted = {key: cls().fit(X, data.y) for key, cls in methods.items()}
    by_id = {t.trial_id: t for t in trials}
    ordered = [by_id[i] for i in data.trial_ids]
    estimator, windows, problem = (_reflex(data, ordered, names) if reflex else
                                   (None, None, "learned without the reflex (reflex=False)"))
    groups = teaching_groups(trials, MIN_TRIALS_PER_CATEGORY)
    ids = {tid: r for r, tid in enumerate(data.trial_ids)}
    local = (LocalTemplates(
        positions=np.array(list(groups), dtype=float),
        classifiers=[METHODS["lag0"]().fit(X[rows], data.y[rows])
                     for rows in ([ids[t.trial_id] for t in ts] for ts in groups.values())])
        if groups else None)
    return SmcModel(
        channel_names=tuple(names), channel_units=trials[0].channel_units,
        episode_states=tuple(states), lengths=lengths, salient=salient,
        characteristic=characteristic, classifier_episode=episode, signal_set=signal_set,
        classifier_channels=channels, classifiers=fitted, smoothed=data.smoothed,
        factors=factors, events=_learned_events(trials), local=local, misalignment=estimator,
        windows=windows, reflex_problem=problem,
        teaching_outcomes=np.array([bool(t.outcome.success) for t in ordered]),
        taught_on=taught_on, **_program_or_problem(trials))


def taught_object(trials) -> str:
    """The one object the trials were taught on ("" when none records it);
    a LearningError for trials of two objects."""
    counts: dict[str, int] = {}
    for t in trials:
        if t.pole is not None:
            counts[t.pole.object_label] = counts.get(t.pole.object_label, 0) + 1
    if len(counts) > 1:
        raise LearningError("the trials were taught on different objects ("
                            + "; ".join(f"{n} on the {label}" for label, n in counts.items())
                            + "): learn from one object's trials")
    return next(iter(counts), "")


def check_object(model: SmcModel, label: str, what: str) -> None:
    """Refuses (an IsacError) a model taught on another object than `label`
    (a model that recorded none is taken as it is)."""
    if model.taught_on and model.taught_on != label:
        raise IsacError(f"{what} was taught on the {model.taught_on}; this scenario's object "
                        f"is the {label}: teach on it, or use the object it was taught on")


def actual_errors(trial) -> tuple[float, float, float]:
    """The (roll, pitch, yaw) a trial's first reach really had [deg], the
    simulator's truth that evaluation compares estimates with (never a label:
    `learn` labels by reflex.labels.measured_misalignment): the operator's
    draws (teleoperated), the actual ones (autonomous); a trial that
    recorded neither: its category and no pitch or yaw."""
    op = trial.draws
    out = []
    for axis, fallback in zip(AXES, (float(trial.category), 0.0, 0.0)):
        key = next((k for k in (f"actual_{axis}_deg", f"{axis}_deg") if k in op), None)
        out.append(float(op[key]) if key is not None else fallback)
    return tuple(out)


def with_outcomes(model: SmcModel, trials) -> SmcModel:
    """`model` with its acceptance windows learned again from its teaching
    outcomes plus those of `trials`: reaches that nothing corrected
    (autonomous trials without the reflex, e.g. a sweep of one axis), whose
    misalignments decided their outcomes (as the set-up measures them:
    reflex.labels). Trials the visual servo lost (no
    grasp, whatever their error) are left out. Raises LearningError for a
    trial the reflex acted on, or for a model without the teaching outcomes."""
    trials = [t for t in trials if not t.servo_lost]
    acted = [t.trial_id for t in trials if t.draws.get("reflex", False)]
    if acted:
        raise LearningError(f"{len(acted)} outcome trial(s) were corrected by the reflex (e.g. "
                            f"{acted[0]}): their outcomes are not those of their first error; "
                            "record them with --no-reflex")
    est = model.misalignment
    if est is None or model.teaching_outcomes is None:
        raise LearningError("the model keeps no teaching outcomes to add to; learn it again")
    extra = np.array([measured_misalignment(t) for t in trials]).reshape(-1, 3)
    held = np.concatenate([model.teaching_outcomes, [bool(t.outcome.success) for t in trials]])
    try:
        windows = fit_windows(np.vstack([est.angles_deg, extra]), held, est.cv_residuals_deg)
        problem = ""
    except WindowError as e:
        windows, problem = None, str(e)
    return dataclasses.replace(model, windows=windows, reflex_problem=problem,
                               outcome_trials=len(trials))


def _reflex(data, ordered, names) -> tuple:
    """(misalignment estimator, acceptance windows, why not): the estimate's
    verdict needs its channels and outcomes that show a window."""
    missing = [c for c in ESTIMATE_CHANNELS if c not in names]
    if missing:
        return None, None, (f"the trials lack the misalignment estimate's channels "
                            f"{', '.join(missing)}")
    if len(ordered) < 5:
        return None, None, f"{len(ordered)} trials: the misalignment estimate needs 5"
    angles = np.array([measured_misalignment(t) for t in ordered])
    estimator = fit_misalignment(data.X[:, [names.index(c) for c in ESTIMATE_CHANNELS]], angles,
                                 symmetry_deg=symmetry_of(ordered))
    try:
        return estimator, fit_windows(angles, [t.outcome.success for t in ordered],
                                      estimator.cv_residuals_deg), ""
    except WindowError as e:
        return estimator, None, str(e)


def _learned_events(trials) -> dict:
    """The sensory events of the reaches that went as intended (the grasps
    that held, as the motor program's): taught over many rolls, a rolled
    hand meets the posts early in its approach, so the "no cause yet" first
    half of `learn_events` holds only for those; all trials when fewer than
    two held."""
    held = [t for t in trials if t.outcome.success]
    return learn_events(held if len(held) >= MIN_TRIALS_PER_CATEGORY else trials)


def _program_or_problem(trials) -> dict:
    """The motor program, or why the trials cannot give one (a model without
    one still classifies; only autonomous runs need it)."""
    try:
        return {"program": learn_motor_program(trials)}
    except ValueError as e:
        return {"program": None, "program_problem": str(e)}


def require_autonomy(model: SmcModel, path="the SMC model") -> None:
    """Raises NoMotorProgramError if `model` cannot drive an autonomous run."""
    if model.program is None:
        raise NoMotorProgramError(
            f"{path} has no motor program ({model.program_problem or 'unknown'}); "
            "learn it from teleoperated trials recorded by this isac_drake, "
            "with at least one successful grasp")
    if model.program.pregrasp is None:
        raise NoMotorProgramError(
            f"{path}'s motor program has no reach (no servo episode in its trials): the "
            "autonomy reaches from fixation to the pre-grasp pose as the operator did")
