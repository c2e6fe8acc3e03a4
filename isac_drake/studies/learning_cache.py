"""How a study learns the model its autonomy runs on (`learn_for_autonomy`),
and why a resumed study does not learn and evaluate again what has not changed:
the model and the evaluation are reused when their inputs are the same as
when they were made (the teleoperated dataset's manifest, the scenario,
the evaluation's settings, the trial and model file format versions, the
learning's version, the package version), and made again when any
differs."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from isac_drake import __version__
from isac_drake.data.atomic import write_json_atomic
from isac_drake.data.trial_file import FORMAT_VERSION as TRIAL_FORMAT
from isac_drake.errors import IsacError
from isac_drake.sim.scenario import load_scenario, scenario_to_yaml
from isac_drake.smc.model import LEARNING_VERSION, learn, require_autonomy
from isac_drake.smc.model_file import FORMAT_VERSION as MODEL_FORMAT, load_model, save_model
from isac_drake.studies.config import StudyError

CACHE_FILE = "learned.json"
FORMAT = "isac_drake.study_learning"


def inputs_fingerprint(teleop: Path, *, evaluation: dict) -> str:
    """What the model and the evaluation were made from, as one hash."""
    h = hashlib.sha256()
    h.update((Path(teleop) / "manifest.json").read_bytes())
    h.update(scenario_to_yaml(load_scenario()).encode())
    h.update(json.dumps({"evaluation": evaluation, "trial_format": TRIAL_FORMAT,
                         "model_format": MODEL_FORMAT, "learning": LEARNING_VERSION,
                         "version": __version__},
                        sort_keys=True, default=str).encode())
    return h.hexdigest()


def reused(out: Path, fingerprint: str):
    """(model, model path, evaluation results) made from the same inputs,
    or None (none made yet, inputs changed, or a file missing)."""
    out = Path(out)
    try:
        cache = json.loads((out / CACHE_FILE).read_text())
    except (OSError, ValueError):
        return None
    model_path = out / "smc_model.h5"
    if (cache.get("format") != FORMAT or cache.get("fingerprint") != fingerprint
            or not model_path.exists() or not (out / "evaluation" / "report.md").exists()):
        return None
    return load_model(model_path), model_path, cache["evaluation"]


def remember(out: Path, fingerprint: str, evaluation: dict) -> None:
    """Records what the model and the evaluation were made from."""
    write_json_atomic(Path(out) / CACHE_FILE, {
        "format": FORMAT, "fingerprint": fingerprint,
        "evaluation": {"tables": evaluation["tables"], "paper": evaluation["paper"]}})


def learn_for_autonomy(trials, folder: Path, *, what: str):
    """(model, path): the SMC model of `trials` (taught into folder/teleop),
    able to drive the autonomy, saved as folder/smc_model.h5; StudyError
    naming `what` trials when it cannot be (too few, no grasp that held)."""
    try:
        model = learn(trials)
        require_autonomy(model)
    except IsacError as e:
        raise StudyError(f"cannot learn from the {what} trials in {Path(folder) / 'teleop'}: {e}")
    return model, save_model(model, Path(folder) / "smc_model.h5")
