"""The functions a batch runs in its workers: one trial from the scenario's
YAML text and its spec, returned as a Trial (the parent saves it).

They are top-level functions (or partials of them), so any Executor can
pickle them by reference; the scenario travels as text and the SMC model as
its file's bytes, so the same text and spec give the same trial in any
process, on any machine (a Dask worker elsewhere cannot read our files).
"""

from __future__ import annotations

import functools
import hashlib
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from isac_drake.data.trial import Trial
from isac_drake.runs.planning import TrialSpec
from isac_drake.sim.objects import standing_for_trial
from isac_drake.sim.scenario import (
    scenario_at, scenario_from_yaml, scenario_leaning, scenario_to_yaml)
from isac_drake.sim.trial_diagrams import run_autonomous_trial, run_trial
from isac_drake.smc.model_file import ModelFileError, load_model

SCENARIO_ORIGIN = "<batch scenario text>"


def simulate_trial(scenario_text: str, spec: TrialSpec, visualize: str = "none") -> Trial:
    """One teleoperated trial: the `trial_fn` of a teleoperated `run_batch`."""
    scenario = _scenario(scenario_text, spec)
    return run_trial(scenario, spec.category, spec.seed, trial_id=spec.trial_id,
                     visualize=visualize)


def _scenario(scenario_text: str, spec: TrialSpec):
    """The batch's scenario, with the pole where the spec puts it."""
    scenario = scenario_from_yaml(scenario_text, origin=SCENARIO_ORIGIN)
    return scenario if spec.pole_xy is None else scenario_at(scenario, spec.pole_xy)


@functools.lru_cache(maxsize=256)
def recorded_scenario_text(scenario_text: str, pole_xy: tuple[float, float] | None,
                           lean_deg: tuple[float, float] | None = None, *,
                           seed: int | None = None) -> str:
    """The scenario text a trial records when the batch's scenario is
    `scenario_text`, its pole stands at pole_xy (None: the scenario's),
    leans by lean_deg (None: the scenario's) and stands as the trial `seed`
    draws it (object.turn_drawn; None: as the scenario says): what a resumed
    batch compares each trial file with."""
    scenario = scenario_from_yaml(scenario_text, origin=SCENARIO_ORIGIN)
    if pole_xy is not None:
        scenario = scenario_at(scenario, pole_xy)
    if lean_deg is not None:
        scenario = scenario_leaning(scenario, lean_deg)
    if seed is not None:
        scenario = standing_for_trial(scenario, seed)
    return scenario_to_yaml(scenario)


@dataclass(frozen=True)
class ModelBytes:
    """An SMC model file's content, sent to the workers with every trial.
    Equal (and hashed) by its SHA-256 alone, the key of the workers' cache."""

    sha256: str
    name: str = field(compare=False)  # the file's name, for messages
    data: bytes = field(compare=False, repr=False)

    @classmethod
    def read(cls, path) -> "ModelBytes":
        """The model file at `path`, read once (ModelFileError if it cannot be)."""
        path = Path(path)
        try:
            data = path.read_bytes()
        except OSError as e:
            raise ModelFileError(path, e.strerror or str(e)) from None
        return cls(hashlib.sha256(data).hexdigest(), path.name, data)


@functools.lru_cache(maxsize=4)
def _model(model: ModelBytes):
    """The loaded model, once per worker process (load_model reads a file:
    a private temporary copy, gone once loaded)."""
    with tempfile.TemporaryDirectory(prefix="isac_model_") as tmp:
        path = Path(tmp) / model.name
        path.write_bytes(model.data)
        return load_model(path)


def simulate_autonomous(scenario_text: str, spec: TrialSpec, visualize: str = "none", *,
                        model: ModelBytes, reflex: bool) -> Trial:
    """One autonomous trial (a `run_batch` trial_fn once the keyword arguments
    are bound: `autonomous_trial_fn`)."""
    scenario = _scenario(scenario_text, spec)
    reach = spec.reach if spec.reach is not None else spec.category
    return run_autonomous_trial(scenario, _model(model), reach, seed=spec.seed,
                                trial_id=spec.trial_id, visualize=visualize, reflex=reflex)


def autonomous_trial_fn(model_path, reflex: bool):
    """The `run_batch` trial_fn of autonomous trials of the model file at
    `model_path` (read here, once: the workers get its bytes)."""
    return functools.partial(simulate_autonomous, model=ModelBytes.read(model_path),
                             reflex=bool(reflex))
