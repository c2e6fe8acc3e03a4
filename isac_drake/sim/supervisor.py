"""The supervisory SMC classifier: recognizes a bad reach before the grasp.

It collects the bus samples of the pre-grasp episode (the SMC model's
classifier episode) and, when that episode ends, judges them with the very
functions offline evaluation uses (`SmcModel.estimate_features`, `estimate`,
`verdict`; or a classifier's `observation`, `classify_observation`), then
outputs its verdict and a wrist correction for the command source.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from isac_drake.data.motor import MotorState
from isac_drake.data.trial import Decision
from isac_drake.smc.model import SmcModel
from isac_drake.smc.reflex.estimator import AXES
from isac_drake.smc.reflex.s1_rule import S1_RULE, s1_correction, s1_misalignment
from isac_drake.smc.reflex.verdict import ALIGNED as ALIGNED_VERDICT
from isac_drake.smc.reflex.verdict import MISALIGNED, NOT_JUDGED, UNCERTAIN
from isac_drake.smc.signals.normalization import standardize

ALIGNED = 0  # the category of a hand aligned with the pole
ESTIMATE = "estimate"  # the method that decides from the misalignment estimate
CorrectionCommand = namedview("CorrectionCommand", [
    "count",  # decisions so far: a command source acts on a new count
    "correction_rad",  # the wrist-roll correction (0: none)
    "low_confidence",  # 0/1
    "category",  # the verdict's (NaN before the first)
    "pitch_correction_rad", "yaw_correction_rad",  # the other axes' (0: none)
])
_Episode = namedview("SupervisorEpisode", [
    "samples",  # of the classifier episode collected so far
    "previous_state",  # the motor state at the previous sample (-1: none yet)
])


class SmcSupervisor(LeafSystem):
    """Classifies every pre-grasp episode and commands a wrist correction.

    Input ports:
        sensor_bus: the station's bus (channels: the model's).
        motor_state: [MotorState] of the command source.
        fixation_target: [x y z radius status] of the command source: S1's
            position is classified relative to it, as in training.
    Output ports (the latest verdict; NaN before the first):
        category: [c] its category (the estimate's: the taught roll nearest
            its fused roll estimate, 0 when the roll is left alone).
        scores: [one per category, in model.categories] its scores (lag0's
            beside the estimate's verdict).
        correction_command: [decisions so far, roll correction (rad),
            low confidence (0/1: the estimate's "uncertain"), category,
            pitch and yaw corrections (rad)] (CorrectionCommand).

    State: the episode's samples so far (discrete: buffer, and episode, an
    _Episode) and the log of every decision (abstract: a tuple of
    data.trial.Decision, written by the periodic unrestricted update, as a
    discrete update cannot write abstract state). The outputs show the
    decisions reached before now: a verdict reached at a tick reaches the
    other systems at the next one, as a discrete update's would.

    method "estimate" (the default): the model's misalignment estimate of
    every axis with its 90 % interval, fused over the trial's approaches so
    far, against the acceptance windows learned from the teaching outcomes
    (`SmcModel.verdict`, smc/reflex/verdict.py): aligned (left alone),
    misaligned (corrected by minus the fused estimate) or uncertain
    (corrected if the estimate itself is outside the window, or if a
    correction is expected to hold more often by at least
    `verdict.MIN_GAIN`), on the
    axes in `axes` that the model finds observable. `acting`: the command
    source acts on the corrections (False with --no-reflex: earlier
    corrections were not made, so none is subtracted in the fusion).
    lag0's scores are recorded beside it.

    method "s1_rule": minus the hand's own orientation (S1) relative to the
    pole taken as upright, on every axis reading more than 1 deg
    (smc/reflex/s1_rule.py): no learning, the comparison at a pole whose
    misalignment the robot commanded itself.

    method one of the paper's classifiers: a verdict whose best score is
    below `min_score` is low-confidence. With `correction="estimate"` every
    verdict but a confident "aligned" commands minus the roll estimate;
    with `"category"` a confident misaligned verdict commands minus its
    category and a low-confidence one nothing. templates: "pooled" (one lag0
    template per category) or "blended" (the model's templates of the
    teaching positions nearest the fixation target, when it has them).
    A scenario's autonomy.method gives method, correction and templates
    (sim/supervisor_method.supervisor_arguments).
    """

    def __init__(self, model: SmcModel, channel_names, period: float, *, method: str = ESTIMATE,
                 min_score: float = 0.5, correction: str = "category", templates: str = "pooled",
                 axes=AXES, acting: bool = True):
        super().__init__()
        model.check_channels(channel_names)
        if method not in (ESTIMATE, S1_RULE) and method not in model.classifiers:
            raise ValueError(f"the SMC model has no {method!r} classifier; it has "
                             f"{', '.join(model.classifiers)}")
        if correction not in ("category", "estimate"):
            raise ValueError(f"correction must be 'category' or 'estimate', not {correction!r}")
        unknown = [a for a in axes if a not in AXES]
        if unknown:
            raise ValueError(f"axes must be among {', '.join(AXES)}, not {', '.join(unknown)}")
        if method == ESTIMATE:
            model.verdict(np.zeros((1, 3)), np.ones((1, 3)), np.zeros((1, 3)))  # it has windows
        elif correction == "estimate" and model.misalignment is None:
            raise ValueError(f"correction 'estimate' needs the model's misalignment estimate "
                             f"({model.reflex_problem or 'none'}); use correction 'category'")
        self.model, self.method = model, method
        self._channel_names = tuple(channel_names)
        # What the verdict needs of the model, made once (not within each decision's latency).
        self._observable = model.observable_axes()
        self._judged = tuple(o and a in axes for o, a in zip(self._observable, AXES))
        self._axes = tuple(axes)
        self._floor = model.noise_floor() if method == ESTIMATE else None
        if method == S1_RULE:  # its rotations' first use, paid here, not in a decision
            s1_misalignment(np.zeros((2, len(channel_names))), channel_names)
        self._acting = bool(acting)
        if templates not in ("pooled", "blended"):
            raise ValueError(f"templates must be 'pooled' or 'blended', not {templates!r}")
        self._min_score, self._correction = float(min_score), correction
        self._blended = templates == "blended"
        self._period = period
        self._episode_state = float(MotorState[model.classifier_episode.upper()])
        self._categories = tuple(int(c) for c in model.categories)
        self._n = len(channel_names)
        # Room for 3x the longest training episode: a longer one keeps its start.
        longest = max((int(np.ceil(model.lengths[model.classifier_episode] * d / u))
                       for u, d in model.factors.get(model.classifier_episode, [])), default=0)
        self._capacity = max(3 * longest, 3 * model.lengths[model.classifier_episode], 50)

        self._bus = self.DeclareVectorInputPort("sensor_bus", self._n)
        self._motor = self.DeclareVectorInputPort("motor_state", 1)
        self._target = self.DeclareVectorInputPort("fixation_target", 5)
        self._buffer = self.DeclareDiscreteState(self._capacity * self._n)
        self._episode = self.DeclareDiscreteState(np.array([0.0, -1.0]))
        self._log = self.DeclareAbstractState(AbstractValue.Make(()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        # The same update on demand (ExecuteForcedEvents): a recorded trial
        # can be fed through the supervisor without a Simulator.
        self.DeclareForcedUnrestrictedUpdateEvent(self._update)
        shown = {self.time_ticket(), self.abstract_state_ticket(self._log)}
        self.DeclareVectorOutputPort("category", 1, self._calc_category,
                                     prerequisites_of_calc=shown)
        self.DeclareVectorOutputPort("scores", len(self._categories), self._calc_scores,
                                     prerequisites_of_calc=shown)
        self.DeclareVectorOutputPort("correction_command", len(CorrectionCommand.get_fields()),
                                     self._calc_command, prerequisites_of_calc=shown)

    # -- the outputs: the latest decision reached before now ------------------
    def _shown(self, context) -> tuple[Decision, ...]:
        t = context.get_time()
        return tuple(d for d in self.decisions(context) if d.time < t)

    def _calc_category(self, context, output):
        shown = self._shown(context)
        output.SetAtIndex(0, float(shown[-1].category) if shown else np.nan)

    def _calc_scores(self, context, output):
        shown = self._shown(context)
        output.SetFromVector(np.array(shown[-1].scores) if shown
                             else np.full(len(self._categories), np.nan))

    def _calc_command(self, context, output):
        shown = self._shown(context)
        command = CorrectionCommand(np.array([0.0, 0.0, 0.0, np.nan, 0.0, 0.0]))
        if shown:
            d = shown[-1]
            command.count = len(shown)
            command.correction_rad = np.radians(d.correction_deg)
            command.low_confidence = float(d.low_confidence)
            command.category = float(d.category)
            command.pitch_correction_rad = np.radians(d.pitch_correction_deg)
            command.yaw_correction_rad = np.radians(d.yaw_correction_deg)
        output.SetFromVector(command[:])

    # -- the update, once per period --------------------------------------------
    def _update(self, context, state):
        # At this tick the inputs hold the sample and the motor state of the
        # previous tick: the pairing the recorder stores.
        discrete = state.get_mutable_discrete_state()
        episode = _Episode(discrete.get_mutable_value(self._episode))
        motor = self._motor.Eval(context)[0]
        count, previous = int(episode.samples), episode.previous_state
        if motor == self._episode_state:
            if count < self._capacity:
                buffer = discrete.get_mutable_value(self._buffer)
                buffer[count * self._n:(count + 1) * self._n] = self._bus.Eval(context)
                episode.samples = count + 1
        elif previous == self._episode_state and count > 0:
            decision = self._decide(context, count)
            state.get_mutable_abstract_state(self._log).set_value(
                self.decisions(context) + (decision,))
            episode.samples = 0
        if motor != previous:
            episode.previous_state = motor
        return EventStatus.Succeeded()

    def _decide(self, context, count: int) -> Decision:
        t = context.get_time()
        samples = context.get_discrete_state(self._buffer).get_value()[:count * self._n]
        samples = samples.reshape(count, self._n)
        start, start_cpu = time.perf_counter(), time.thread_time()
        target = self._target.Eval(context)[:3]
        observation = standardize(self.model.features(samples, target))
        classifier = self.method if self.method in self.model.classifiers else "lag0"
        category, scores = self.model.classify_observation(
            observation, classifier, target=target if self._blended else None)
        if self.model.misalignment is not None:
            estimate, half = self.model.estimate(self.model.estimate_features(samples, target))
            recorded = {"estimate_deg": tuple(map(float, estimate)),
                        "half_width_deg": tuple(map(float, half))}
        else:  # a classifier's verdict from a model too small for the estimate
            estimate, recorded = np.zeros(3), {}
        if self.method == ESTIMATE:
            fields = self._judge(context, estimate, half)
        else:
            fields = (self._s1_rule(samples) if self.method == S1_RULE
                      else self._classify(category, scores, estimate[0]))
            if recorded:
                fields.update(fused_deg=recorded["estimate_deg"],
                              fused_half_width_deg=recorded["half_width_deg"])
        latency_ms = 1e3 * (time.perf_counter() - start)
        cpu_ms = 1e3 * (time.thread_time() - start_cpu)
        return Decision(
            time=float(t), episode_end=float(t - self._period),
            categories=self._categories, scores=tuple(float(scores[c]) for c in self._categories),
            roll_estimate_deg=float(estimate[0]), latency_ms=float(latency_ms),
            cpu_ms=float(cpu_ms), **recorded,
            **{"category": int(category), **fields})

    def _judge(self, context, estimate, half) -> dict:
        """The estimate's verdict, fused with this trial's earlier approaches."""
        earlier = self.decisions(context)
        E = [d.estimate_deg for d in earlier] + [estimate]
        H = [d.half_width_deg for d in earlier] + [half]
        # The corrections made before each approach (none when nothing acts on them).
        made = np.array([[d.correction_deg, d.pitch_correction_deg, d.yaw_correction_deg]
                         for d in earlier]).reshape(-1, 3) * float(self._acting)
        applied = np.vstack([np.zeros((1, 3)), np.cumsum(made, axis=0)])
        v = self.model.verdict(E, H, applied, judged=self._observable, floor_deg=self._floor)
        judged = self._judged
        correction = np.where(judged, v.correction_deg, 0.0)
        axes = tuple(a if j else NOT_JUDGED for a, j in zip(v.axes, judged))
        # The worst of the axes judged here (autonomy.axes may judge fewer than the model).
        label = next((x for x in (MISALIGNED, UNCERTAIN, ALIGNED_VERDICT) if x in axes),
                     NOT_JUDGED)  # nothing observable to judge: the grasp goes on
        # The category nearest the fused roll (0 when the roll is left alone).
        roll = float(v.fused_deg[0])
        category = ALIGNED if correction[0] == 0.0 else min(
            self._categories, key=lambda c: (abs(c - roll), abs(c)))
        return {"category": int(category), "verdict": label, "low_confidence": label == UNCERTAIN,
                "axis_verdicts": axes,
                "correction_deg": float(correction[0]),
                "pitch_correction_deg": float(correction[1]),
                "yaw_correction_deg": float(correction[2]),
                "fused_deg": tuple(map(float, v.fused_deg)),
                "fused_half_width_deg": tuple(map(float, v.half_width_deg))}

    def _s1_rule(self, samples) -> dict:
        """The S1 rule's verdict (smc/reflex/s1_rule.py): minus S1's own
        orientation, relative to the pole taken as upright."""
        s1 = s1_misalignment(samples, self._channel_names)
        correction = s1_correction(s1)
        correction[~np.isin(AXES, self._axes)] = 0.0
        moved = bool(np.any(correction != 0.0))
        category = ALIGNED if correction[0] == 0.0 else min(
            self._categories, key=lambda c: (abs(c - s1[0]), abs(c)))
        return {"category": int(category),
                "verdict": MISALIGNED if moved else ALIGNED_VERDICT, "low_confidence": False,
                "correction_deg": float(correction[0]),
                "pitch_correction_deg": float(correction[1]),
                "yaw_correction_deg": float(correction[2])}

    def _classify(self, category: int, scores: dict, roll: float) -> dict:
        """A classifier's verdict (method lag0, ..., mlp)."""
        low = max(scores.values()) < self._min_score
        correction_deg = 0.0
        if self._correction == "estimate":
            # Only a confident "aligned" lets the grasp go on: a low-confidence
            # verdict is no evidence of alignment, so the estimate corrects it
            # too, and the re-approach is checked again.
            if category != ALIGNED or low:
                correction_deg = -roll
        elif category != ALIGNED and not low:
            correction_deg = -float(category)
        verdict = "low confidence" if low else (
            "aligned" if category == ALIGNED else "misaligned")
        return {"verdict": verdict, "low_confidence": bool(low),
                "correction_deg": float(correction_deg)}

    def decisions(self, context) -> tuple[Decision, ...]:
        """The decisions logged in this system's `context`, in order."""
        return context.get_abstract_state(self._log).get_value()
