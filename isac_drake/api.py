"""The public Python API: what `import isac_drake as isac` gives.

    import isac_drake as isac

    teaching = isac.run_teleop("demo/teleop", layout="fixed", trials_per_roll=3)
    model = isac.learn(teaching, out="demo/smc.h5")
    runs = isac.run_autonomous(model, "demo/autonomous", trials=3, poles="fixed")

Each function is a thin layer over the library, as the `isac-smc` command
line is: the same scenarios, plans, seeds and files, so a dataset made here
and one made by the command line are interchangeable. A mistake in the
input raises an `isac_drake.errors.IsacError` whose message says what to
change.

Every import of the library happens inside the function that needs it:
`import isac_drake` stays cheap, and the functions that load data or learn
(`load_trial`, `load_dataset`, `learn`, `load_model`) run without Drake.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from isac_drake.data.dataset import Dataset
    from isac_drake.data.lerobot_export import LeRobotExport
    from isac_drake.data.trial import Trial
    from isac_drake.sim.scenario import Scenario
    from isac_drake.smc.model import SmcModel

PathLike = str | os.PathLike

__all__ = ["load_scenario", "simulate_trial", "run_teleop", "learn", "load_model",
           "run_autonomous", "load_trial", "load_dataset", "export_lerobot"]


def load_scenario(path: PathLike | None = None, *,
                  kind: Literal["teleop", "autonomous"] = "teleop") -> Scenario:
    """The scenario of a trial (a dataclass of every setting; docs/scenario.md).

    kind: "teleop" (the built-in diagrams/teleop_trial.yaml) or "autonomous"
    (diagrams/autonomous_reflex.yaml layered over it). path: a YAML file of
    yours layered over the built-in one(s) of `kind`; it names only the keys
    it changes. Raises ScenarioError (an IsacError) naming a bad key or value.
    """
    from isac_drake.sim.scenario import (
        AUTONOMOUS_SCENARIO, TELEOP_SCENARIO, load_scenario as load)

    files = {"teleop": TELEOP_SCENARIO, "autonomous": AUTONOMOUS_SCENARIO}
    _check_choice(kind, tuple(files), "kind")
    return load(path, default=files[kind])


def simulate_trial(scenario: Scenario | None = None, *, roll_deg: int = 0, seed: int = 0,
                   trial_id: str | None = None) -> Trial:
    """Simulates one teleoperated reach-and-grasp trial and returns it.

    scenario: None for the built-in one. roll_deg: the wrist roll the
    operator commands (the trial's category). Same scenario and seed give
    the same trial, bit for bit. trial_id names the file `Trial` would be
    saved under (default ``roll+00_seed0``). Nothing is written to disk.
    """
    from isac_drake.sim.trial_diagrams import run_trial

    scenario = load_scenario() if scenario is None else scenario
    return run_trial(scenario, int(roll_deg), int(seed), trial_id=trial_id)


def _scenario_text(scenario: Scenario | PathLike | None, kind: str) -> str:
    """The YAML text a batch runs: of a Scenario, a file's or the built-in one."""
    from isac_drake.sim.scenario import Scenario, scenario_to_yaml

    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, kind=kind)
    return scenario_to_yaml(scenario)


def _check_choice(value, allowed: tuple, name: str) -> None:
    """An IsacError naming `name` if `value` is not one of `allowed`."""
    from isac_drake.errors import IsacError

    if value not in allowed:
        raise IsacError(f"{name} must be one of {', '.join(map(repr, allowed))}, not {value!r}")


def _plan(plan, *args, **kwargs):
    """`plan(*args, **kwargs)`, its ValueError (a count below 1, no roll) an
    IsacError: the numbers are the caller's."""
    from isac_drake.errors import IsacError

    try:
        return plan(*args, **kwargs)
    except ValueError as e:
        raise IsacError(str(e)) from None


def _finished(result, what: str) -> None:
    """An IsacError if a batch did not bring every planned trial home."""
    from isac_drake.errors import IsacError

    if any(f.error.startswith("BrokenProcessPool") for f in result.failures):
        raise IsacError(
            "the worker processes stopped: with jobs > 1 each worker is a new Python that "
            "imports your script again, so call isac_drake under "
            "`if __name__ == \"__main__\":` (or pass jobs=1)")
    problems = [f"{f.trial_id}: {f.error}" for f in result.failures]
    problems += [str(e) for e in result.corrupt]
    if problems:
        raise IsacError(f"{len(problems)} of {result.planned} {what} trials are not in "
                        f"{result.out_dir} ({'; '.join(problems[:3])}); the others are "
                        "saved, and the same call runs the missing ones again")


def run_teleop(out: PathLike, *, trials_per_roll: int | None = None,
               rolls: Sequence[int] | None = None,
               layout: Literal["grid", "fixed"] | None = None,
               scenario: Scenario | PathLike | None = None, seed: int = 0, jobs: int = 1,
               progress: bool = False) -> Dataset:
    """Records a batch of teleoperated trials into the dataset folder `out`
    and returns the whole folder as a Dataset (as `isac-smc teleop`).

    layout: "fixed" teaches at the scenario's one pole (the paper's set-up:
    rolls 0, +10, -10 deg, 5 trials each by default), "grid" at every
    teaching position of its grid (rolls -20..+20 deg in 7 steps, 2 each);
    None: the scenario's teaching.layout. trials_per_roll and rolls override
    those defaults. Trials already in `out` are kept, so a call repeated
    after an interruption resumes. jobs: worker processes. Raises an
    IsacError if a trial fails (the others stay saved).
    """
    from isac_drake.data.dataset import load_dataset as load
    from isac_drake.runs.planning import plan_teaching
    from isac_drake.runs.runner import run_batch
    from isac_drake.runs.trial_functions import simulate_trial as trial_fn
    from isac_drake.sim.scenario import scenario_from_yaml

    _check_choice(layout, (None, "grid", "fixed"), "layout")
    text = _scenario_text(scenario, "teleop")
    planned = scenario_from_yaml(text)
    if layout is not None:
        planned.teaching.layout = layout  # what is planned; the trials record `text`
    specs, _ = _plan(plan_teaching, planned, trials_per_roll=trials_per_roll, rolls=rolls,
                     seed=seed)
    result = run_batch(specs, text, out, trial_fn=trial_fn, jobs=jobs, progress=progress)
    _finished(result, "teleoperated")
    return load(out)


def learn(data: Dataset | Sequence[Trial] | PathLike, *, out: PathLike | None = None,
          episode: str = "stop", signal_set: str = "ft6+xyz") -> SmcModel:
    """Learns an SMC model from teleoperated trials (as `isac-smc learn`).

    data: a dataset folder, a Dataset or a list of Trials. Trials whose pole
    the camera did not find have no reach and are left out. out: also write
    the model file (HDF5) there. The model holds the paper's characteristic
    signals and classifiers for `episode`, the learned sensory events, the
    motor program, the misalignment estimate and its acceptance windows.
    Raises an IsacError for autonomous trials or too few trials per roll.
    """
    from isac_drake.data.dataset import load_dataset as load
    from isac_drake.errors import IsacError
    from isac_drake.smc.model import learn as learn_model
    from isac_drake.smc.model_file import save_model

    trials = load(data) if isinstance(data, (str, os.PathLike)) else data
    trials = [t for t in trials if t.pole_found]
    autonomous = [t.trial_id for t in trials if t.autonomous]
    if autonomous:
        raise IsacError(f"{len(autonomous)} of {len(trials)} trials are autonomous (e.g. "
                        f"{autonomous[0]}): an SMC model learns from a person's reaches")
    model = learn_model(trials, episode=episode, signal_set=signal_set)
    if out is not None:
        save_model(model, out)
    return model


def export_lerobot(data: Dataset | Sequence[Trial] | PathLike, out: PathLike) -> LeRobotExport:
    """Writes trials as a LeRobot dataset (format v3.0) into the new folder
    `out` (as `isac-smc export --format lerobot`; docs/lerobot.md) and
    returns what it wrote (folder, episodes, frames, fps, task). data: a
    dataset folder, a Dataset or a list of Trials, one episode each. Needs
    pyarrow (pip install 'isac_drake[export]'); raises an ExportError (an
    IsacError) having written nothing when `out` exists or the trials
    cannot share one table."""
    from isac_drake.data.dataset import load_dataset as load
    from isac_drake.data.lerobot_export import export_lerobot as export

    trials = load(data) if isinstance(data, (str, os.PathLike)) else data
    return export(trials, out)


def load_model(path: PathLike) -> SmcModel:
    """The SMC model of a model file (`learn(out=...)`, `isac-smc learn`);
    a ModelFileError (an IsacError) names the file and what is wrong."""
    from isac_drake.smc.model_file import load_model as load

    return load(path)


def run_autonomous(model: SmcModel | PathLike, out: PathLike, *, trials: int = 30,
                   reflex: bool = True, rolls: Sequence[int] | None = None,
                   poles: Literal["region", "fixed"] = "region",
                   scenario: Scenario | PathLike | None = None, seed: int = 0, jobs: int = 1,
                   progress: bool = False) -> Dataset:
    """Runs the learned task on its own into the dataset folder `out` and
    returns the whole folder as a Dataset (as `isac-smc autonomous`).

    model: an SmcModel or its file. Each of the `trials` reaches has an
    error drawn from the scenario's autonomy.reach_error (rolls: its roll
    drawn from these values instead). The supervisor judges every pre-grasp
    episode; with `reflex` it corrects the wrist, without it only records
    its verdicts. poles: "region" draws each pole from the scenario's pole
    region, "fixed" keeps its pole.position (a model taught at one pole).
    scenario: None for the built-in autonomous one, or a Scenario or a file
    layered over it. Raises an IsacError if the model cannot drive this
    station or a trial fails (the others stay saved).
    """
    from isac_drake.data.dataset import load_dataset as load
    from isac_drake.runs.autonomous import autonomy_model, run_autonomous as run
    from isac_drake.runs.planning import plan_reaches
    from isac_drake.sim.scenario import scenario_from_yaml
    from isac_drake.smc.model_file import save_model

    _check_choice(poles, ("region", "fixed"), "poles")
    text = _scenario_text(scenario, "autonomous")
    planned = scenario_from_yaml(text)
    with tempfile.TemporaryDirectory(prefix="isac_model_") as tmp:
        if not isinstance(model, (str, os.PathLike)):
            model = save_model(model, Path(tmp) / "smc_model.h5")
        checked = autonomy_model(model, planned)
        specs = _plan(plan_reaches, trials, seed, rolls=rolls,
                      region=None if poles == "fixed" else planned.object.region)
        _, _, result = run(specs, text, model_path=model, categories=checked.categories,
                           reflex=reflex, out=out, jobs=jobs, progress=progress)
    _finished(result, "autonomous")
    return load(out)


def load_trial(path: PathLike) -> Trial:
    """One trial file (HDF5; docs/trial-file.md), validated: a TrialFileError
    (an IsacError) names the file and the field that is wrong."""
    from isac_drake.data.trial_file import load_trial as load

    return load(path)


def load_dataset(folder: PathLike, *,
                 on_error: Literal["warn", "skip", "raise"] = "warn") -> Dataset:
    """Every valid trial file of a dataset folder, sorted by trial id. A bad
    file is left out with a warning ("skip": without one; "raise": raises
    its TrialFileError) and listed in `Dataset.problems`; a folder without
    a valid trial raises a DatasetError (an IsacError)."""
    from isac_drake.data.dataset import load_dataset as load

    return load(folder, on_error=on_error)
