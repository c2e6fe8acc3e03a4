"""The SMC model: what the robot learned from its teleoperated trials, and its
file (HDF5, no pickle).

A model holds, per episode of the task, its duration-normalized length K_p,
its salient channels and the characteristic signals of every category; and,
for the classifier episode (a pre-grasp episode by default), the fitted
classifiers of every method on the chosen signal set. `observation` is the
one function that turns an episode's raw samples into what the classifiers
see: the supervisor calls it online, the evaluation offline.

File layout (`FORMAT`, `FORMAT_VERSION` as root attributes):
    /channels/{names,units}                  the bus the model was learned on
    /episodes/{states,lengths}               the episode layout and K_p
    /episodes/<state>/salient                salient channel names
    /episodes/<state>/factors                (U, D) of each training trial
    /episodes/<state>/characteristic/<cat>   (n_channels, K_p), all channels
    attrs classifier_episode, signal_set, smoothed, categories
    /classifier_channels                     channels the classifiers use
    /classifiers/<method>  attrs: params (JSON); datasets: fitted arrays
    /events/<state>         the learned event ending the episode (events.py):
                            attrs next_state, threshold, delay_s, duration_s,
                            duration_std_s, delay_std_s, separation,
                            baseline_samples; dataset channels (empty: timed)
    /motor_program          attrs approach_speed_mps, n_trials; datasets
                            states, durations; groups command/<state>,
                            offset/<state> (samples, 6)
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from isac_drake.smc import pipeline
from isac_drake.smc.classifiers import METHODS
from isac_drake.smc.events import SensoryEvent, learn_events
from isac_drake.smc.motor_program import MotorProgram, learn_motor_program
from isac_drake.smc.roll_estimate import RollEstimator

FORMAT = "isac_drake.smc_model"
FORMAT_VERSION = 2  # 2: learned sensory events and the motor program
DEFAULT_EPISODE = "stop"  # the hand rests against the pole, before the grasp
DEFAULT_SIGNAL_SET = "ft6+xyz"
MIN_TRIALS_PER_CATEGORY = 2


class ModelFileError(ValueError):
    """A model file that cannot be used; the message names the file and why."""

    def __init__(self, path, problem: str):
        self.path, self.problem = Path(path), problem
        super().__init__(f"SMC model {path}: {problem}")


class ChannelMismatchError(ValueError):
    """The model was learned on other channels than the data has."""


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
    _roll_estimator: RollEstimator | None = field(default=None, repr=False, compare=False)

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

    def observation(self, signals: np.ndarray) -> np.ndarray:
        """An episode's raw bus samples (k, n_bus_channels) -> the classifier
        input (1, n_classifier_channels, K_p): resampled, smoothed, centred
        and energy-normalized per channel."""
        cols = [self.channel_names.index(c) for c in self.classifier_channels]
        x = pipeline.episode_features(np.asarray(signals)[:, cols],
                                      self.lengths[self.classifier_episode], self.smoothed)
        return standardize(x[None])

    def classify(self, signals: np.ndarray, method: str = "lag0"):
        """(category, {category: score}) for one episode's raw samples."""
        return self.classify_observation(self.observation(signals), method)

    def classify_observation(self, observation: np.ndarray, method: str = "lag0"):
        """`classify` of an `observation()` already made."""
        model = self.classifiers[method]
        scores = model.decision_function(observation)[0]
        best = int(np.argmax(scores))
        return int(model.classes_[best]), {int(c): float(s) for c, s in zip(model.classes_, scores)}

    def estimate_roll(self, observation: np.ndarray) -> tuple[float, float]:
        """(roll [deg], correlation) of an `observation()` interpolated between
        the characteristic signals of the learned categories."""
        return self.roll_estimator()(observation)

    def roll_estimator(self) -> RollEstimator:
        """The (cached) estimator on lag0's characteristic signals."""
        if self._roll_estimator is None:
            lag0 = self.classifiers["lag0"]
            self._roll_estimator = RollEstimator(lag0.classes_, lag0.characteristic_)
        return self._roll_estimator


def standardize(X: np.ndarray) -> np.ndarray:
    """Per channel: remove the mean over time, unit energy (Eq. 4 on the
    centred signal; see pipeline.energy_normalize for why centred)."""
    return pipeline.energy_normalize(X, axis=-1, center=True)


def learn(trials, episode: str = DEFAULT_EPISODE, signal_set: str = DEFAULT_SIGNAL_SET,
          methods=None, salience_threshold: float = 0.5, lengths: dict | None = None) -> SmcModel:
    """Acquires the SMC parameters from teleoperated trials. `lengths` sets
    K_p of some episodes (state -> samples); the others default to the
    median episode length across the trials."""
    trials = list(trials)
    requested = dict(lengths or {})
    if not trials:
        raise ValueError("no trials to learn from")
    counts = {}
    for t in trials:
        counts[t.category] = counts.get(t.category, 0) + 1
    few = {c: n for c, n in counts.items() if n < MIN_TRIALS_PER_CATEGORY}
    if len(counts) < 2 or few:
        raise ValueError(
            f"too few trials to learn from: {dict(sorted(counts.items()))} per category; "
            f"record at least {MIN_TRIALS_PER_CATEGORY} trials in each of at least 2 "
            "categories (isac-smc teleop --trials-per-category N)")
    states = pipeline.check_sequences(trials)
    if episode not in states:
        raise ValueError(f"episode {episode!r} is not one of {', '.join(states)}")
    names = trials[0].channel_names
    lengths, salient, characteristic = {}, {}, {}
    data_for = {}
    unknown = set(requested) - set(states)
    if unknown:
        raise ValueError(f"lengths given for unknown episode(s) {', '.join(sorted(unknown))}")
    factors = {}
    for state in states:
        data = pipeline.prepare(trials, state, K_p=requested.get(state))
        factors[state] = np.column_stack([data.up, data.down])
        scores = pipeline.salience_scores(data.X, data.y)
        lengths[state] = data.K_p
        salient[state] = pipeline.select_salient(scores, names, salience_threshold)
        characteristic[state] = {int(c): chi for c, chi in
                                 pipeline.characteristic_signals(data.X, data.y).items()}
        data_for[state] = data
    channels = tuple(pipeline.signal_set(signal_set, names, salient=salient[episode]))
    if not channels:
        raise ValueError(f"signal set {signal_set!r} selects no channel for episode {episode!r}")
    data = data_for[episode]
    cols = [names.index(c) for c in channels]
    X = standardize(data.X[:, cols])
    methods = dict(methods or METHODS)
    methods.setdefault("lag0", METHODS["lag0"])  # the roll estimate interpolates its templates
    fitted = {key: cls().fit(X, data.y) for key, cls in methods.items()}
    return SmcModel(
        channel_names=tuple(names), channel_units=trials[0].channel_units,
        episode_states=tuple(states), lengths=lengths, salient=salient,
        characteristic=characteristic, classifier_episode=episode, signal_set=signal_set,
        classifier_channels=channels, classifiers=fitted, smoothed=data.smoothed,
        factors=factors, events=learn_events(trials), **_program_or_problem(trials))


def _program_or_problem(trials) -> dict:
    """The motor program, or why the trials cannot give one (a model without
    one still classifies; only autonomous runs need it)."""
    try:
        return {"program": learn_motor_program(trials)}
    except ValueError as e:
        return {"program": None, "program_problem": str(e)}


def require_autonomy(model: SmcModel, path="the SMC model") -> None:
    """Raises ValueError if `model` cannot drive an autonomous run."""
    if model.program is None:
        raise ValueError(f"{path} has no motor program ({model.program_problem or 'unknown'}); "
                         "learn it from teleoperated trials recorded by this isac_drake, "
                         "with at least one successful grasp")


def _strings(values) -> np.ndarray:
    return np.array([str(v) for v in values], dtype=h5py.string_dtype())


def save_model(model: SmcModel, path) -> Path:
    """Writes the model atomically (temp file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["classifier_episode"] = model.classifier_episode
            f.attrs["signal_set"] = model.signal_set
            f.attrs["smoothed"] = model.smoothed
            f["channels/names"] = _strings(model.channel_names)
            f["channels/units"] = _strings(model.channel_units)
            f["episodes/states"] = _strings(model.episode_states)
            f["episodes/lengths"] = np.array([model.lengths[s] for s in model.episode_states])
            for state in model.episode_states:
                g = f.create_group(f"episodes/{state}")
                g["salient"] = _strings(model.salient[state])
                if state in model.factors:
                    g["factors"] = model.factors[state]
                for c, chi in model.characteristic[state].items():
                    g[f"characteristic/{c}"] = chi
            f["classifier_channels"] = _strings(model.classifier_channels)
            for key, est in model.classifiers.items():
                g = f.create_group(f"classifiers/{key}")
                g.attrs["params"] = json.dumps(est.get_params())
                for name, value in est.to_arrays().items():
                    g[name] = np.asarray(value)
            _write_events(f, model.events)
            if model.program is not None:
                _write_program(f, model.program)
            f.attrs["program_problem"] = model.program_problem
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


_EVENT_ATTRS = ("threshold", "delay_s", "duration_s", "duration_std_s", "delay_std_s",
                "separation")


def _write_events(f, events: dict[str, SensoryEvent]) -> None:
    for state, ev in events.items():
        g = f.create_group(f"events/{state}")
        g.attrs["next_state"] = ev.next_state
        g.attrs["baseline_samples"] = ev.baseline_samples
        for name in _EVENT_ATTRS:
            g.attrs[name] = float(getattr(ev, name))
        g["channels"] = _strings(ev.channels)


def _read_events(f) -> dict[str, SensoryEvent]:
    return {state: SensoryEvent(
        state=state, next_state=str(g.attrs["next_state"]), channels=_text(g["channels"]),
        baseline_samples=int(g.attrs["baseline_samples"]),
        **{name: float(g.attrs[name]) for name in _EVENT_ATTRS})
        for state, g in f["events"].items()}


def _write_program(f, program: MotorProgram) -> None:
    g = f.create_group("motor_program")
    g.attrs["approach_speed_mps"] = program.approach_speed_mps
    g.attrs["n_trials"] = program.n_trials
    g["states"] = _strings(program.states)
    g["durations"] = np.array([program.durations[s] for s in program.states])
    for s in program.states:
        g[f"command/{s}"] = program.command[s]
        g[f"offset/{s}"] = program.offset[s]


def _read_program(f) -> MotorProgram:
    g = f["motor_program"]
    states = _text(g["states"])
    return MotorProgram(
        states=states, durations=dict(zip(states, (float(d) for d in g["durations"][()]))),
        command={s: g[f"command/{s}"][()] for s in states},
        offset={s: g[f"offset/{s}"][()] for s in states},
        approach_speed_mps=float(g.attrs["approach_speed_mps"]),
        n_trials=int(g.attrs["n_trials"]))


def _text(values) -> tuple[str, ...]:
    return tuple(v.decode() if isinstance(v, bytes) else str(v) for v in values[()])


def load_model(path) -> SmcModel:
    """Reads and validates a model file; ModelFileError names what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(path, "no such file")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise ModelFileError(path, "not an HDF5 file, or truncated/corrupt") from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise ModelFileError(path, "not an isac_drake SMC model (no 'format' attribute "
                                       f"{FORMAT!r}); is it a trial or another file?")
        version = int(f.attrs.get("format_version", -1))
        if version != FORMAT_VERSION:
            raise ModelFileError(path, f"format version {version}; this isac_drake reads "
                                       f"version {FORMAT_VERSION}: learn the model again "
                                       "(isac-smc learn DATA --out MODEL)")
        try:
            states = _text(f["episodes/states"])
            lengths = dict(zip(states, (int(k) for k in f["episodes/lengths"][()])))
            model = SmcModel(
                channel_names=_text(f["channels/names"]), channel_units=_text(f["channels/units"]),
                episode_states=states, lengths=lengths,
                salient={s: _text(f[f"episodes/{s}/salient"]) for s in states},
                characteristic={s: {int(c): f[f"episodes/{s}/characteristic/{c}"][()]
                                    for c in f[f"episodes/{s}/characteristic"]} for s in states},
                classifier_episode=str(f.attrs["classifier_episode"]),
                signal_set=str(f.attrs["signal_set"]),
                classifier_channels=_text(f["classifier_channels"]),
                smoothed=bool(f.attrs["smoothed"]),
                factors={s: f[f"episodes/{s}/factors"][()] for s in states
                         if "factors" in f[f"episodes/{s}"]},
                events=_read_events(f),
                program=_read_program(f) if "motor_program" in f else None,
                program_problem=str(f.attrs.get("program_problem", "")))
            for key in f["classifiers"]:
                if key not in METHODS:
                    raise ModelFileError(path, f"unknown classifier {key!r}")
                g = f[f"classifiers/{key}"]
                arrays = {name: g[name][()] for name in g}
                model.classifiers[key] = METHODS[key].from_arrays(json.loads(g.attrs["params"]),
                                                                  arrays)
        except KeyError as e:
            raise ModelFileError(path, f"missing field {e}") from None
        except (OSError, ValueError, TypeError) as e:
            if isinstance(e, ModelFileError):
                raise
            raise ModelFileError(path, f"unreadable ({e})") from None
    return model
