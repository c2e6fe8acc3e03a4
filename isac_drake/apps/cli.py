"""`isac-smc`, the command line: thin, it parses, calls and prints.

    isac-smc teleop --trials-per-category 5 --out isac_dataset --jobs 8

Every subcommand is one `_add_<name>` function that declares its arguments
and one `cmd_<name>(args) -> int` that does the work; add both and register
the first in `build_parser`. Exit codes: 0 done, 1 some trials failed or
are unusable, 2 a user mistake (one line ``isac-smc: error: ...`` on
stderr), 130 interrupted by Ctrl-C.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import sys
import tempfile
from pathlib import Path

from isac_drake import __version__
from isac_drake.data.dataset import DatasetError

PROG = "isac-smc"
SUMMARY_FORMAT = "isac_drake.teleop_summary"
SUMMARY_FORMAT_VERSION = 1

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UsageError(Exception):
    """A user mistake: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """argparse that raises UsageError instead of printing usage and exiting."""

    def error(self, message: str):
        raise UsageError(f"{message} (see '{self.prog} --help')")


def _one_line(message: object) -> str:
    lines = [ln.strip() for ln in str(message).splitlines() if ln.strip()]
    return "; ".join(lines) or "unknown error"


def _error(message: object) -> None:
    print(f"{PROG}: error: {_one_line(message)}", file=sys.stderr)


def _int_at_least(low: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be at least {low}, got {value}")
        return value

    parse.__name__ = f"integer >= {low}"
    return parse


def _output_folder(path, option: str) -> Path:
    """The folder an option names; a UsageError if it is a file."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UsageError(f"{option} {path} is a file, not a folder")
    return path


def default_jobs() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


# --------------------------------------------------------------- teleop ----


def _add_teleop(sub) -> None:
    from isac_drake.runs.batch import VISUALIZERS

    p = sub.add_parser(
        "teleop",
        help="record teleoperated grasp trials into a dataset folder",
        description=(
            "Record N teleoperated reach-and-grasp trials per commanded wrist "
            "roll (0, +10, -10 deg) into a dataset folder, then print the "
            "per-category outcome table of the whole folder. Trials already "
            "in the folder are kept: re-running the same command resumes an "
            "interrupted batch, and a larger N adds trials."
        ),
    )
    p.add_argument("--trials-per-category", "-n", type=_int_at_least(1), default=5,
                   metavar="N", help="trials per category (default: %(default)s)")
    p.add_argument("--out", "-o", default="isac_dataset", metavar="DIR",
                   help="dataset folder (default: %(default)s)")
    p.add_argument("--seed", type=_int_at_least(0), default=0, metavar="S",
                   help="batch seed; each trial's seed derives from it (default: %(default)s)")
    p.add_argument("--jobs", "-j", type=_int_at_least(1), default=default_jobs(),
                   metavar="J", help="parallel worker processes (default: %(default)s)")
    p.add_argument("--scenario", metavar="FILE",
                   help="scenario YAML (default: the built-in diagrams/teleop_trial.yaml)")
    p.add_argument("--visualize", choices=VISUALIZERS, default="none",
                   help="show trials in Meshcat or Meldis; runs one trial at a time "
                        "(default: %(default)s)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the per-category summary as JSON")
    p.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar")
    p.set_defaults(func=cmd_teleop)


def _scenario_text(path: str | None, default: str = "teleop_trial.yaml") -> str:
    """The canonical YAML text of the scenario file (None: the built-in one)."""
    scenario = importlib.import_module("isac_drake.sim.scenario")
    if path is not None and not Path(path).is_file():
        raise UsageError(f"scenario file {path} does not exist")
    try:
        return scenario.scenario_to_yaml(scenario.load_scenario(path, default=default))
    except (ValueError, OSError) as e:  # ScenarioError is a ValueError
        where = "the built-in scenario" if path is None else f"scenario file {path}"
        raise UsageError(e if path is not None and str(path) in str(e) else f"{where}: {e}")


def _json_ready(value):
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json_atomic(path: str | os.PathLike, data) -> Path:
    """Write `data` as JSON to `path` via a temp file and os.replace."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(_json_ready(data), indent=1, allow_nan=False) + "\n"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def cmd_teleop(args) -> int:
    from isac_drake.runs.batch import BatchInterrupted, format_table, plan_batch, run_batch, summarize
    from isac_drake.data.dataset import load_dataset
    from isac_drake.data.trial import CATEGORIES

    out = _output_folder(args.out, "--out")
    if args.json is not None and Path(args.json).is_dir():
        raise UsageError(f"--json {args.json} is a folder, not a file")
    scenario_text = _scenario_text(args.scenario)
    specs = plan_batch(args.trials_per_category, args.seed)
    if args.visualize != "none" and args.jobs > 1:
        print(f"{PROG}: --visualize {args.visualize}: trials run one at a time",
              file=sys.stderr)
    try:
        result = run_batch(specs, scenario_text, out, jobs=args.jobs,
                           progress=args.progress, visualize=args.visualize)
    except BatchInterrupted as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return EXIT_INTERRUPTED

    for f in result.failures:
        print(f"{PROG}: trial {f.trial_id} failed: {_one_line(f.error)}", file=sys.stderr)
    for e in result.corrupt:
        print(f"{PROG}: {_one_line(e)} (left as it is; delete it to record the "
              "trial again)", file=sys.stderr)
    print(f"{result.n_complete} of {result.planned} planned trials are in {out} "
          f"({len(result.saved)} new, {len(result.skipped)} already there)")
    try:
        dataset = load_dataset(out, on_error="skip")
    except DatasetError as e:
        if result.failures or result.corrupt:
            _error(e)
            return EXIT_FAILED
        raise
    for problem in dataset.problems:
        if problem.path.stem not in {e.path.stem for e in result.corrupt}:
            print(f"{PROG}: skipped {_one_line(problem)}", file=sys.stderr)
    summary = summarize(dataset, categories=CATEGORIES)
    print()
    print(format_table(summary))
    if args.json is not None:
        write_json_atomic(args.json, {
            "format": SUMMARY_FORMAT,
            "format_version": SUMMARY_FORMAT_VERSION,
            "dataset": str(out),
            "n_trials": len(dataset),
            **summary,
        })
    if result.failures or result.corrupt:
        if result.failures:
            print(f"{PROG}: {len(result.failures)} trial(s) failed; run the same "
                  "command again to retry them", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


# ------------------------------------------------------ learn, evaluate ----


def _load_trials(folder: str):
    from isac_drake.data.dataset import load_dataset

    dataset = load_dataset(folder, on_error="skip")
    for problem in dataset.problems:
        print(f"{PROG}: skipped {_one_line(problem)}", file=sys.stderr)
    return list(dataset)


def _add_learn(sub) -> None:
    p = sub.add_parser("learn", help="learn an SMC model from a teleoperated dataset",
                       description="Acquire the SMC parameters (episodes, salient signals, "
                                   "characteristic signals, fitted classifiers) from a dataset "
                                   "folder and write them to an SMC model file (HDF5).")
    p.add_argument("data", metavar="DATA", help="dataset folder (isac-smc teleop --out)")
    p.add_argument("--out", "-o", required=True, metavar="MODEL", help="model file to write")
    p.add_argument("--episode", default="stop",
                   help="the pre-grasp episode the classifiers use (default: %(default)s)")
    p.add_argument("--signal-set", default="ft6+xyz",
                   help="channels the classifiers use: ft6, ft6+z, ft6+xyz, salient, all "
                        "(default: %(default)s)")
    p.add_argument("--length", action="append", default=[], metavar="STATE=K",
                   type=_state_length,
                   help="duration-normalized samples K_p of an episode, e.g. stop=40; "
                        "repeatable (default: the median episode length)")
    p.set_defaults(func=cmd_learn)


def _state_length(text: str):
    state, sep, k = text.partition("=")
    if not sep or not k.isdigit() or int(k) < 2:
        raise argparse.ArgumentTypeError(f"expected STATE=K with K >= 2, got {text!r}")
    return state, int(k)


def cmd_learn(args) -> int:
    from isac_drake.smc.model import learn, save_model

    trials = _load_trials(args.data)
    try:
        model = learn(trials, episode=args.episode, signal_set=args.signal_set,
                      lengths=dict(args.length))
    except (ValueError, KeyError) as e:
        raise UsageError(f"cannot learn from {args.data}: {_one_line(e)}")
    path = save_model(model, args.out)
    print(f"SMC model of {len(trials)} trials written to {path}")
    print(f"classifier episode '{model.classifier_episode}' (K_p = "
          f"{model.lengths[model.classifier_episode]}), channels: "
          f"{', '.join(model.classifier_channels)}")
    print(f"salient there: {', '.join(model.salient[model.classifier_episode]) or '(none)'}")
    print("learned motor events:")
    for event in model.events.values():
        print(f"  {event.describe()}")
    if model.program is None:
        print(f"{PROG}: no motor program, so no autonomous runs with this model: "
              f"{model.program_problem}", file=sys.stderr)
    else:
        print(f"motor program from {model.program.n_trials} successful trials")
    return EXIT_OK


def _add_evaluate(sub) -> None:
    p = sub.add_parser("evaluate", help="the paper's Tables 2-6 and Figures 6-7 on a dataset",
                       description="Evaluate the five category estimators by the paper's "
                                   "protocol and write DIR/results.json, DIR/report.md and "
                                   "PNG figures.")
    p.add_argument("data", metavar="DATA", help="dataset folder")
    p.add_argument("--model", metavar="MODEL",
                   help="SMC model file for the layout (default: learn one from DATA)")
    p.add_argument("--report", "-r", required=True, metavar="DIR", help="output folder")
    p.add_argument("--splits", type=_int_at_least(1), default=50,
                   help="random splits for the tables (default: %(default)s)")
    p.add_argument("--train", type=_int_at_least(1), default=10,
                   help="training trials per category, R (default: %(default)s)")
    p.set_defaults(func=cmd_evaluate)


def cmd_evaluate(args) -> int:
    from isac_drake.studies.evaluation_report import EvaluationConfig, evaluate
    from isac_drake.smc.model import ChannelMismatchError, ModelFileError, load_model

    out = _output_folder(args.report, "--report")
    trials = _load_trials(args.data)
    try:
        model = load_model(args.model) if args.model else None
        config = EvaluationConfig(n_splits=args.splits, n_train=args.train)
        results = evaluate(trials, out, config, model=model,
                           progress=lambda m: print(m, file=sys.stderr, flush=True))
    except (ModelFileError, ChannelMismatchError, ValueError, KeyError) as e:
        raise UsageError(_one_line(e))
    print(f"report: {out / 'report.md'} ({results['seconds']} s)")
    for method, row in results["tables"].items():
        cells = ", ".join(f"{s} {100 * c['mean']:.1f} %" for s, c in row.items())
        print(f"  {method:15s} {cells}")
    return EXIT_OK


# ----------------------------------------------------------- autonomous ----


def _rolls(text: str) -> tuple[int, ...]:
    try:
        rolls = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected whole degrees separated by commas, e.g. -10,0,10; got {text!r}") from None
    if not rolls:
        raise argparse.ArgumentTypeError("no roll given")
    if any(abs(r) > 45 for r in rolls):
        raise argparse.ArgumentTypeError(f"rolls must lie within +/-45 deg, got {text!r}")
    return tuple(sorted(set(rolls)))


def _add_autonomous(sub) -> None:
    from isac_drake.runs.batch import VISUALIZERS

    p = sub.add_parser(
        "autonomous", help="run the learned task autonomously, with or without the reflex",
        description="Run N autonomous reach-and-grasp trials from an SMC model: the motor "
                    "program and learned events drive the robot, each trial starts its reach "
                    "with a wrist roll drawn from --rolls, and the supervisory classifier "
                    "corrects a misaligned reach before the grasp (unless --no-reflex). Grasp "
                    "outcomes come from the simulated contact physics.")
    p.add_argument("--model", "-m", required=True, metavar="MODEL",
                   help="SMC model file (isac-smc learn)")
    p.add_argument("--trials", "-n", type=_int_at_least(1), default=30, metavar="N",
                   help="number of trials (default: %(default)s)")
    p.add_argument("--rolls", type=_rolls, default=(-10, 0, 10), metavar="R1,R2,...",
                   help="initial wrist rolls [deg] to draw from, e.g. --rolls=-15,-5,5,15 "
                        "(default: -10,0,10)")
    p.add_argument("--no-reflex", dest="reflex", action="store_false",
                   help="record the supervisor's verdicts but do not act on them")
    p.add_argument("--seed", type=_int_at_least(0), default=0, metavar="S",
                   help="batch seed (default: %(default)s)")
    p.add_argument("--jobs", "-j", type=_int_at_least(1), default=default_jobs(), metavar="J",
                   help="parallel worker processes (default: %(default)s)")
    p.add_argument("--out", "-o", metavar="DIR",
                   help="also keep the trials in this dataset folder")
    p.add_argument("--scenario", metavar="FILE",
                   help="scenario YAML (default: the built-in diagrams/autonomous_reflex.yaml)")
    p.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    p.add_argument("--visualize", choices=VISUALIZERS, default="none",
                   help="show trials in Meshcat or Meldis (one at a time)")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    p.set_defaults(func=cmd_autonomous)


def _autonomy_model(path: str):
    """The model at `path`, checked for an autonomous run on this station."""
    from isac_drake.smc.model import ChannelMismatchError, ModelFileError, load_model, require_autonomy
    from isac_drake.sim.station import BUS_CHANNELS

    try:
        model = load_model(path)
        model.check_channels([c.name for c in BUS_CHANNELS])
        require_autonomy(model, f"SMC model {path}")
    except ModelFileError as e:
        raise UsageError(e)
    except ChannelMismatchError as e:
        raise UsageError(f"SMC model {path} does not fit this station's sensor bus ({e}); "
                         "learn it again from a dataset recorded by this isac_drake")
    except ValueError as e:
        raise UsageError(e)
    return model


def run_autonomous(model_path, model, specs, scenario_text: str, reflex: bool, out, jobs: int,
                   progress: bool, visualize: str = "none"):
    """Runs the specs into `out` (a temp folder if None); returns (summary, trials,
    failures)."""
    from isac_drake.runs.autonomous import summarize_autonomous, trial_fn
    from isac_drake.runs.batch import run_batch
    from isac_drake.data.dataset import load_trial, trial_path

    with tempfile.TemporaryDirectory(prefix="isac_autonomous_") as tmp:
        folder = Path(out) if out is not None else Path(tmp)
        result = run_batch(specs, scenario_text, folder, jobs=jobs, progress=progress,
                           visualize=visualize, trial_fn=trial_fn(model_path, reflex))
        trials = [load_trial(trial_path(folder, s.trial_id)) for s in specs
                  if s.trial_id in set(result.saved) | set(result.skipped)]
    return summarize_autonomous(trials, model.categories, reflex), trials, result


def cmd_autonomous(args) -> int:
    from isac_drake.runs.autonomous import format_autonomous_table, plan_autonomous
    from isac_drake.runs.batch import BatchInterrupted
    from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO

    if args.out is not None:
        _output_folder(args.out, "--out")
    if args.json is not None and Path(args.json).is_dir():
        raise UsageError(f"--json {args.json} is a folder, not a file")
    model = _autonomy_model(args.model)
    scenario_text = _scenario_text(args.scenario, AUTONOMOUS_SCENARIO)
    specs = plan_autonomous(args.trials, args.rolls, args.seed)
    try:
        summary, _, result = run_autonomous(args.model, model, specs, scenario_text, args.reflex,
                                            args.out, args.jobs, args.progress, args.visualize)
    except BatchInterrupted as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return EXIT_INTERRUPTED
    for f in result.failures:
        print(f"{PROG}: trial {f.trial_id} failed: {_one_line(f.error)}", file=sys.stderr)
    print(format_autonomous_table(summary))
    if args.json is not None:
        write_json_atomic(args.json, {**summary, "model": str(args.model), "seed": args.seed,
                                      "rolls": list(args.rolls)})
    return EXIT_FAILED if result.failures else EXIT_OK


# ----------------------------------------------------------- experiment ----


def _add_experiment(sub) -> None:
    p = sub.add_parser(
        "experiment", help="the whole study on built-in defaults, into one report",
        description="Teleoperated dataset, SMC learning, the paper's evaluation (Tables 2-6, "
                    "Figures 6-7), autonomous runs with and without the reflex over seen "
                    "(-10, 0, +10) and unseen (+/-5, +/-15 deg) rolls: DIR/report.md with "
                    "figures and DIR/results.json. Re-running resumes the recorded trials.")
    p.add_argument("--out", "-o", default="isac_experiment", metavar="DIR",
                   help="output folder (default: %(default)s)")
    p.add_argument("--quick", action="store_true",
                   help="a small version (a few trials per stage) for smoke tests")
    p.add_argument("--seed", type=_int_at_least(0), default=0, metavar="S",
                   help="study seed (default: %(default)s)")
    p.add_argument("--jobs", "-j", type=_int_at_least(1), default=default_jobs(), metavar="J",
                   help="parallel worker processes (default: %(default)s)")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bars")
    p.set_defaults(func=cmd_experiment)


def cmd_experiment(args) -> int:
    from isac_drake.runs.batch import BatchInterrupted
    from isac_drake.studies.reflex_study import StudyConfig, StudyError, quick_config, run_study

    out = _output_folder(args.out, "--out")
    config = (quick_config(args.jobs, args.seed) if args.quick
              else StudyConfig(seed=args.seed, jobs=args.jobs))
    try:
        results = run_study(out, config, progress=args.progress,
                            say=lambda m: print(m, file=sys.stderr, flush=True))
    except BatchInterrupted as e:
        print(f"{PROG}: {e}; run the same command again to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    except StudyError as e:
        _error(e)
        return EXIT_FAILED
    tg = results["targets"]
    print(f"report: {out / 'report.md'} ({results['seconds']['total']:.0f} s)")
    print(f"grasp success over rolls -10/0/+10: {100 * tg['reflex_success_seen_rolls']:.0f} % "
          f"with the reflex, {100 * tg['no_reflex_success_seen_rolls']:.0f} % without")
    for f in results["failures"]:
        print(f"{PROG}: trial failed: {_one_line(f)}", file=sys.stderr)
    return EXIT_FAILED if results["failures"] else EXIT_OK


# ---------------------------------------------------------- interactive ----


def _add_interactive(sub) -> None:
    p = sub.add_parser(
        "interactive", help="teleoperate ISAC yourself from the Meshcat page",
        description="Start the station with Meshcat (localhost; the URL is printed). The page "
                    "is the console: W/S A/D R/F jog the hand in x/y/z, E/Q roll the wrist, "
                    "1-6 command servo, approach, stop, grasp, hold (the pull test) and release, "
                    "Space starts and stops recording a trial, Escape quits; a gamepad jogs "
                    "too. Each recorded trial is saved into the dataset folder, labelled with "
                    "--category; its outcome comes from the physics.")
    p.add_argument("--category", type=int, choices=(0, 10, -10), default=0,
                   help="the wrist roll [deg] the servo button reaches with, and the label "
                        "(default: %(default)s)")
    p.add_argument("--out", "-o", default="isac_dataset", metavar="DIR",
                   help="dataset folder for the recorded trials (default: %(default)s)")
    p.add_argument("--port", type=_int_at_least(1), metavar="P",
                   help="Meshcat port (default: the first free one from 7000)")
    p.add_argument("--scenario", metavar="FILE",
                   help="scenario YAML (default: the built-in diagrams/teleop_trial.yaml)")
    p.set_defaults(func=cmd_interactive)


def cmd_interactive(args) -> int:
    from isac_drake.apps.interactive import run_session
    from isac_drake.sim.scenario import scenario_from_yaml

    out = _output_folder(args.out, "--out")
    scenario = scenario_from_yaml(_scenario_text(args.scenario))
    meshcat = start_meshcat(args.port)
    print(f"Meshcat console: {meshcat.web_url()}", flush=True)
    print("keys: W/S A/D R/F jog x/y/z, E/Q roll, 1 servo, 2 approach, 3 stop, 4 grasp, "
          "5 hold, 6 release, Space record, Escape quit", flush=True)
    saved = run_session(scenario, args.category, out, meshcat,
                        say=lambda m: print(m, flush=True))
    print(f"{len(saved)} trial(s) saved in {out}")
    return EXIT_OK


# ---------------------------------------------------------- plot, replay ----


def _add_plot(sub) -> None:
    p = sub.add_parser("plot", help="plot a recorded trial or a dataset",
                       description="Plot every channel of a trial file grouped by sensor, with "
                                   "the motor-state episodes shaded and the events marked; for a "
                                   "dataset folder, the mean and spread per category over "
                                   "duration-normalized episodes.")
    p.add_argument("source", metavar="TRIAL_FILE|DATASET", help="a trial .h5 file or a dataset folder")
    p.add_argument("--out", "-o", metavar="PNG",
                   help="image to write (default: next to the trial, or DATASET/dataset.png)")
    p.set_defaults(func=cmd_plot)


def _load_one_trial(path: str):
    from isac_drake.data.dataset import load_trial

    if not Path(path).exists():
        raise UsageError(f"trial file {path} does not exist")
    if Path(path).is_dir():
        raise UsageError(f"{path} is a folder; give one trial file (<trial_id>.h5)")
    return load_trial(path)  # TrialFileError (a DatasetError) names the file and the problem


def cmd_plot(args) -> int:
    from isac_drake.apps.plots import default_png, plot_dataset, plot_trial

    source = Path(args.source)
    if not source.exists():
        raise UsageError(f"{source} does not exist")
    out = Path(args.out) if args.out else default_png(source)
    if out.is_dir():
        raise UsageError(f"--out {out} is a folder; give an image file name")
    out.parent.mkdir(parents=True, exist_ok=True)
    if source.is_dir():
        trials = _load_trials(str(source))
        if not trials:
            raise UsageError(f"{source} holds no readable trial")
        try:
            drawn = plot_dataset(trials, out)
        except ValueError as e:
            raise UsageError(f"cannot plot {source} as one dataset: {_one_line(e)}")
        print(f"wrote {out}: {', '.join(f'{c:+d} deg: {n}' for c, n in drawn['categories'].items())}"
              " trials")
    else:
        trial = _load_one_trial(str(source))
        drawn = plot_trial(trial, out)
        print(f"wrote {out}: {len(drawn['groups'])} sensor groups, {len(drawn['episodes'])} episodes")
    return EXIT_OK


def _add_replay(sub) -> None:
    p = sub.add_parser("replay", help="replay a recorded trial from its joint positions",
                       description="Draw a recorded trial again from its stored joint positions "
                                   "(no physics): live in Meshcat (the default) or Meldis, or "
                                   "into a self-contained HTML page that plays it in any browser.")
    p.add_argument("trial", metavar="TRIAL_FILE")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--meshcat", action="store_true", help="in Meshcat (the URL is printed)")
    where.add_argument("--meldis", action="store_true",
                       help="over LCM to Meldis (start python -m pydrake.visualization.meldis first)")
    where.add_argument("--html", metavar="OUT.html", help="write a page that plays the trial")
    p.add_argument("--speed", type=_positive_float, default=1.0, metavar="X",
                   help="times real time (default: %(default)s)")
    p.add_argument("--port", type=_int_at_least(1), metavar="P",
                   help="Meshcat port (default: the first free one from 7000)")
    p.set_defaults(func=cmd_replay)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0 or not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def start_meshcat(port: int | None):
    """A localhost Meshcat server; a taken port is a UsageError naming --port."""
    from pydrake.geometry import Meshcat, MeshcatParams

    params = MeshcatParams()
    params.host = "localhost"
    if port is not None:
        params.port = port
    try:
        return Meshcat(params)
    except RuntimeError as e:
        if port is not None:
            raise UsageError(f"cannot serve Meshcat on port {port} ({_one_line(e)}): is it in use? "
                             "choose another with --port")
        raise UsageError(f"cannot start Meshcat: {_one_line(e)}")


def cmd_replay(args) -> int:
    from isac_drake.apps.replay import TrialReplay

    trial = _load_one_trial(args.trial)
    if args.html:
        out = Path(args.html)
        if out.is_dir():
            raise UsageError(f"--html {out} is a folder; give a file name")
        replay = TrialReplay(trial, "html", meshcat=start_meshcat(args.port))
        page = replay.html()
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.name}.tmp")
        tmp.write_text(page, encoding="utf-8")
        tmp.replace(out)
        print(f"wrote {out} ({len(page) // 1024} KiB): open it in a browser to play "
              f"{trial.trial_id}")
        return EXIT_OK
    if args.meldis:
        from pydrake.lcm import DrakeLcm

        replay = TrialReplay(trial, "meldis", lcm=DrakeLcm())
        print(f"replaying {trial.trial_id} over LCM for Meldis at {args.speed:g}x", flush=True)
    else:
        meshcat = start_meshcat(args.port)
        replay = TrialReplay(trial, "meshcat", meshcat=meshcat)
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
        print(f"replaying {trial.trial_id} at {args.speed:g}x", flush=True)
    n = replay.play(args.speed)
    print(f"{n} frames, {trial.joint_times[-1]:.2f} s of trial")
    return EXIT_OK


# ----------------------------------------------------------------- main ----


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="ISAC humanoid in Drake: sensory-motor coordination "
                    "learned from teleoperation.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND",
                                required=True)
    _add_teleop(sub)
    _add_learn(sub)
    _add_evaluate(sub)
    _add_autonomous(sub)
    _add_experiment(sub)
    _add_interactive(sub)
    _add_plot(sub)
    _add_replay(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except UsageError as e:
        _error(e)
        return EXIT_USAGE
    except SystemExit as e:  # --help, --version
        return e.code if isinstance(e.code, int) else EXIT_OK
    try:
        return args.func(args)
    except (UsageError, DatasetError) as e:
        _error(e)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
