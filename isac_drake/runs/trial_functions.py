"""The functions a batch runs in its workers: one trial from the scenario's
YAML text and its spec, returned as a Trial (the parent saves it).

They are top-level functions (or partials of them), so any Executor can
pickle them by reference; the scenario travels as text, so the same text and
spec give the same trial in any process.
"""

from __future__ import annotations

import functools
from pathlib import Path

from isac_drake.data.trial import Trial
from isac_drake.runs.planning import TrialSpec
from isac_drake.sim.scenario import scenario_from_yaml
from isac_drake.sim.trial_diagrams import run_autonomous_trial, run_trial
from isac_drake.smc.model_file import load_model

SCENARIO_ORIGIN = "<batch scenario text>"


def simulate_trial(scenario_text: str, spec: TrialSpec, visualize: str = "none") -> Trial:
    """One teleoperated trial: the default `trial_fn` of `run_batch`."""
    scenario = scenario_from_yaml(scenario_text, origin=SCENARIO_ORIGIN)
    return run_trial(scenario, spec.category, spec.seed, trial_id=spec.trial_id,
                     visualize=visualize)


@functools.lru_cache(maxsize=4)
def _model(path: str, mtime_ns: int):
    return load_model(path)


def simulate_autonomous(scenario_text: str, spec: TrialSpec, visualize: str = "none", *,
                        model_path: str, reflex: bool) -> Trial:
    """One autonomous trial (a `run_batch` trial_fn once the first two
    keyword arguments are bound: `autonomous_trial_fn`). The model file is read once
    per worker process (cached by path and modification time)."""
    model = _model(str(model_path), Path(model_path).stat().st_mtime_ns)
    scenario = scenario_from_yaml(scenario_text, origin=SCENARIO_ORIGIN)
    return run_autonomous_trial(scenario, model, spec.category, seed=spec.seed,
                                trial_id=spec.trial_id, visualize=visualize, reflex=reflex)


def autonomous_trial_fn(model_path, reflex: bool):
    """The `run_batch` trial_fn of autonomous trials from the model file."""
    return functools.partial(simulate_autonomous, model_path=str(model_path), reflex=bool(reflex))
