"""The supervisory SMC classifier: recognizes a bad reach before the grasp.

It collects the bus samples of the pre-grasp episode (the SMC model's
classifier episode) and, when that episode ends, classifies them with the
very functions offline evaluation uses (`SmcModel.observation`,
`classify_observation`, `estimate_roll`), then outputs its verdict and a
wrist-roll correction for the command source.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.framework import LeafSystem

from isac_drake.data.motor import MotorState
from isac_drake.smc.model import SmcModel
from isac_drake.data.trial import Decision

ALIGNED = 0  # the category of a hand aligned with the pole
# The decision log's columns (then one score per category).
_TIME, _END, _CAT, _ROLL, _LOW, _CORR, _LATENCY = range(7)
_N_FIELDS = 7
_COUNT, _CORRECTION, _LOW_CONF, _CATEGORY = range(4)


class SmcSupervisor(LeafSystem):
    """Classifies every pre-grasp episode and commands a wrist correction.

    Input ports:
        sensor_bus: the station's bus (channels: the model's).
        motor_state: [MotorState] of the command source.
    Output ports:
        category: [c] the latest verdict's category (NaN before the first).
        scores: [one per category, in model.categories] its scores.
        correction_command: [decisions so far, roll correction (rad),
            low confidence (0/1), category]; the source acts on a new count.

    State (discrete): the episode's samples so far, the motor state at the
    previous sample, the outputs above and the log of every decision.

    A verdict whose best score is below `min_score` is low-confidence: it
    is reported and commands no correction. A misaligned verdict commands
    minus the roll estimated between the characteristic signals
    (`correction="estimate"`) or minus the category (`"category"`).
    """

    def __init__(self, model: SmcModel, channel_names, period: float, method: str = "lag0",
                 min_score: float = 0.5, correction: str = "category",
                 max_decisions: int = 8):
        super().__init__()
        model.check_channels(channel_names)
        if method not in model.classifiers:
            raise ValueError(f"the SMC model has no {method!r} classifier; it has "
                             f"{', '.join(model.classifiers)}")
        if correction not in ("category", "estimate"):
            raise ValueError(f"correction must be 'category' or 'estimate', not {correction!r}")
        self.model, self.method = model, method
        model.roll_estimator()  # built now, not within the first decision's latency
        self._min_score, self._correction = float(min_score), correction
        self._period = period
        self._episode = float(MotorState[model.classifier_episode.upper()])
        self._categories = model.categories
        self._n = len(channel_names)
        # Room for 3x the longest training episode: a longer one keeps its start.
        longest = max((int(np.ceil(model.lengths[model.classifier_episode] * d / u))
                       for u, d in model.factors.get(model.classifier_episode, [])), default=0)
        self._capacity = max(3 * longest, 3 * model.lengths[model.classifier_episode], 50)
        self._max_decisions = max_decisions

        self._bus = self.DeclareVectorInputPort("sensor_bus", self._n)
        self._motor = self.DeclareVectorInputPort("motor_state", 1)
        self._buffer = self.DeclareDiscreteState(self._capacity * self._n)
        self._count = self.DeclareDiscreteState(np.zeros(1))
        self._previous = self.DeclareDiscreteState(np.array([-1.0]))
        self._verdict = self.DeclareDiscreteState(np.array([0.0, 0.0, 0.0, np.nan]))
        self._scores = self.DeclareDiscreteState(np.full(len(self._categories), np.nan))
        self._log = self.DeclareDiscreteState(
            np.zeros(max_decisions * (_N_FIELDS + len(self._categories))))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("category", 1, self._calc_category,
                                     prerequisites_of_calc={
                                         self.discrete_state_ticket(self._verdict)})
        self.DeclareStateOutputPort("scores", self._scores)
        self.DeclareStateOutputPort("correction_command", self._verdict)

    def _calc_category(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._verdict).GetAtIndex(_CATEGORY))

    def _update(self, context, discrete_state):
        # At this tick the inputs hold the sample and the motor state of the
        # previous tick: the pairing the recorder stores.
        state = self._motor.Eval(context)[0]
        previous = context.get_discrete_state(self._previous).GetAtIndex(0)
        count = int(context.get_discrete_state(self._count).GetAtIndex(0))
        if state == self._episode:
            if count < self._capacity:
                buffer = discrete_state.get_mutable_vector(self._buffer).get_mutable_value()
                buffer[count * self._n:(count + 1) * self._n] = self._bus.Eval(context)
                discrete_state.get_mutable_vector(self._count).SetAtIndex(0, count + 1)
        elif previous == self._episode and count > 0:
            self._decide(context, discrete_state, count)
            discrete_state.get_mutable_vector(self._count).SetAtIndex(0, 0)
        if state != previous:
            discrete_state.get_mutable_vector(self._previous).SetAtIndex(0, state)

    def _decide(self, context, discrete_state, count):
        t = context.get_time()
        samples = context.get_discrete_state(self._buffer).get_value()[:count * self._n]
        start = time.perf_counter()
        observation = self.model.observation(samples.reshape(count, self._n))
        category, scores = self.model.classify_observation(observation, self.method)
        roll, _ = self.model.estimate_roll(observation)
        latency_ms = 1e3 * (time.perf_counter() - start)
        low = max(scores.values()) < self._min_score
        correction_deg = 0.0
        if category != ALIGNED and not low:
            correction_deg = -(roll if self._correction == "estimate" else float(category))

        verdict = discrete_state.get_mutable_vector(self._verdict)
        n = int(verdict.GetAtIndex(_COUNT))
        verdict.set_value([n + 1, np.radians(correction_deg), float(low), float(category)])
        ordered = [scores[c] for c in self._categories]
        discrete_state.get_mutable_vector(self._scores).set_value(ordered)
        if n < self._max_decisions:
            width = _N_FIELDS + len(self._categories)
            row = np.zeros(width)
            row[[_TIME, _END, _CAT, _ROLL, _LOW, _CORR, _LATENCY]] = (
                t, t - self._period, category, roll, float(low), correction_deg, latency_ms)
            row[_N_FIELDS:] = ordered
            log = discrete_state.get_mutable_vector(self._log).get_mutable_value()
            log[n * width:(n + 1) * width] = row

    def decisions(self, context) -> tuple[Decision, ...]:
        """The decisions logged in this system's `context`, in order."""
        n = min(int(context.get_discrete_state(self._verdict).GetAtIndex(_COUNT)),
                self._max_decisions)
        width = _N_FIELDS + len(self._categories)
        log = context.get_discrete_state(self._log).get_value()
        rows = [log[i * width:(i + 1) * width] for i in range(n)]
        return tuple(Decision(
            time=float(r[_TIME]), episode_end=float(r[_END]), category=int(r[_CAT]),
            categories=tuple(int(c) for c in self._categories),
            scores=tuple(float(v) for v in r[_N_FIELDS:]), roll_estimate_deg=float(r[_ROLL]),
            low_confidence=bool(r[_LOW]), correction_deg=float(r[_CORR]),
            latency_ms=float(r[_LATENCY])) for r in rows)
