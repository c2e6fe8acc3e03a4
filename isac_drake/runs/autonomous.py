"""A batch of autonomous trials from an SMC model file: run, load, summarize."""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from concurrent.futures import Executor
from pathlib import Path

from isac_drake.data.trial_file import load_trial, trial_path
from isac_drake.runs.planning import TrialSpec
from isac_drake.runs.runner import run_batch
from isac_drake.runs.summary import summarize_autonomous
from isac_drake.runs.trial_functions import autonomous_trial_fn
from isac_drake.errors import IsacError
from isac_drake.smc.model_file import ModelFileError, load_model


def run_autonomous(specs: Sequence[TrialSpec], scenario_text: str, *, model_path,
                   categories: Sequence[int], reflex: bool, out=None, jobs: int = 1,
                   progress: bool = True, visualize: str = "none",
                   executor: Executor | None = None, axis: str = "roll"):
    """Runs the specs into `out` (a temporary folder if None) with the model
    at `model_path` (its learned `categories` judge the verdicts); returns
    (summary, trials, BatchResult); `axis`: the reach-error axis the
    summary groups the fixed values of (a sweep's)."""
    with tempfile.TemporaryDirectory(prefix="isac_autonomous_") as tmp:
        folder = Path(out) if out is not None else Path(tmp)
        result = run_batch(specs, scenario_text, folder, jobs=jobs, progress=progress,
                           visualize=visualize, executor=executor,
                           trial_fn=autonomous_trial_fn(model_path, reflex))
        kept = set(result.saved) | set(result.skipped)
        trials = [load_trial(trial_path(folder, s.trial_id)) for s in specs if s.trial_id in kept]
    taught = _taught_roll(model_path)
    return (summarize_autonomous(trials, categories, reflex, axis=axis, taught_deg=taught),
            trials, result)


def _taught_roll(model_path) -> float | None:
    """The model's taught roll range (+/-, its categories'), for the estimate's
    error over it."""
    try:
        return float(max(abs(c) for c in load_model(model_path).categories))
    except (ModelFileError, ValueError):
        return None


def autonomy_model(path, scenario):
    """The SMC model at `path`, checked for an autonomous run of `scenario`
    (its object, its supervisor's method) on this station (an IsacError
    says why not)."""
    from isac_drake.data.trial import object_label
    from isac_drake.sim.objects import object_kind
    from isac_drake.sim.sensors.bus import BUS_NAMES
    from isac_drake.sim.supervisor_method import decides_by_estimate
    from isac_drake.smc.model import ChannelMismatchError, check_object, require_autonomy

    model = load_model(path)  # a ModelFileError (an IsacError) names the file and the problem
    kind = object_kind(scenario.object)
    check_object(model, object_label(kind.name, kind.size), f"SMC model {path}")
    try:
        model.check_channels(BUS_NAMES)
    except ChannelMismatchError as e:
        raise IsacError(f"SMC model {path} does not fit this station's sensor bus ({e}); "
                        "learn it again from a dataset recorded by this isac_drake") from None
    require_autonomy(model, f"SMC model {path}")
    if decides_by_estimate(scenario.autonomy.method) and not any(model.observable_axes()):
        why = model.reflex_problem or ("its teaching outcomes show no acceptance window along "
                                       "an axis its estimate carries")
        raise IsacError(f"SMC model {path} cannot give the estimate's verdict ({why}); set "
                        "autonomy.method to a !DecideByClassifier in a --scenario file, "
                        "or teach misaligned reaches too (isac-smc teleop --categories)")
    return model
